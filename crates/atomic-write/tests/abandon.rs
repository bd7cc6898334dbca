//! `abandon` removes what is staged (its own test binary: it locks staging for good).
use atomic_write::Outputs;

#[test]
fn abandon_removes_every_staged_file() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let mut out = Outputs::new();
    out.declare(&a).unwrap();
    out.declare(&b).unwrap();
    out.put(&a, b"1").unwrap();
    out.put(&b, b"2").unwrap();
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    assert_eq!(atomic_write::abandon(), 2);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    std::mem::forget(out);
}
