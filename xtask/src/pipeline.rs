//! `cargo xtask plan [--seed N]` and `cargo xtask track`: each half of the pipeline over
//! every scenario in `scenarios/`, into `out/NAME/`.

use crate::run::{arg_value, diffbot, plan_one, root, scenarios, track_one};

pub fn plan_all(args: &[String]) -> anyhow::Result<bool> {
    let bin = diffbot()?;
    let seed: Option<u64> = arg_value(args, "--seed").map(|s| s.parse()).transpose()?;
    let mut ok = true;
    for (name, file) in scenarios("")? {
        let r = plan_one(
            &bin,
            &file,
            &root().join("out").join(&name),
            &name,
            seed,
            None,
        )?;
        print!("{}", r.stdout);
        eprint!("{}", r.stderr);
        ok &= r.code == 0;
    }
    Ok(ok)
}

pub fn track_all() -> anyhow::Result<bool> {
    let bin = diffbot()?;
    let mut ok = true;
    for (name, file) in scenarios("")? {
        let dir = root().join("out").join(&name);
        if !dir.join(format!("{name}.path.csv")).exists() {
            eprintln!(
                "{name}: no path file in {} (run cargo xtask plan first)",
                dir.display()
            );
            ok = false;
            continue;
        }
        let r = track_one(&bin, &file, &dir, &name)?;
        print!("{}", r.stdout);
        eprint!("{}", r.stderr);
        ok &= r.code == 0;
    }
    Ok(ok)
}
