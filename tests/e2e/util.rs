use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root (scenarios live there).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

pub fn scenario(name: &str) -> PathBuf {
    root().join("scenarios").join(format!("{name}.toml"))
}

/// A fresh folder for one test, removed when dropped.
pub struct Dir(pub tempfile::TempDir);

impl Dir {
    pub fn new() -> Self {
        Dir(tempfile::tempdir().unwrap())
    }

    pub fn path(&self, name: &str) -> PathBuf {
        self.0.path().join(name)
    }

    /// Writes a file into the folder and returns its path.
    pub fn write(&self, name: &str, text: &str) -> PathBuf {
        let p = self.path(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    /// Names of the files in the folder, sorted.
    pub fn files(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(self.0.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

/// Runs `diffbot` with `args` in `dir`.
pub fn diffbot(dir: &Dir, args: &[&dyn AsRef<std::ffi::OsStr>]) -> Run {
    let out: Output = Command::new(env!("CARGO_BIN_EXE_diffbot"))
        .current_dir(dir.0.path())
        .args(args.iter().map(|a| a.as_ref()))
        .output()
        .unwrap();
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Asserts a run's exit code, printing its output when it differs.
#[macro_export]
macro_rules! assert_code {
    ($run:expr, $code:expr) => {{
        let r = &$run;
        assert_eq!(
            r.code, $code,
            "expected exit {}, got {}\n--- stdout\n{}\n--- stderr\n{}",
            $code, r.code, r.stdout, r.stderr
        );
    }};
}

/// A JSON file diffbot wrote into `dir`.
pub fn json(dir: &Dir, file: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.path(file)).unwrap()).unwrap()
}

/// A map_server YAML of 10 cm cells naming the image `m.pgm`.
pub const MAP_YAML: &str = "image: m.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

/// A 5 m × 1 m free map as PGM bytes, with a wall across at x = 2.5 m when `walled`.
pub fn map_pgm(walled: bool) -> Vec<u8> {
    let mut v = b"P5 50 10 255\n".to_vec();
    for _ in 0..10 {
        for c in 0..50 {
            v.push(if walled && c == 25 { 0 } else { 254 });
        }
    }
    v
}
