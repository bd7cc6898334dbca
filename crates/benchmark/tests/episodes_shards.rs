//! Episodes in shards merge into the unsharded files, byte for byte (the replans' wall
//! times aside); shards of another request are refused, naming the file.

use std::path::PathBuf;

use benchmark::Shard;
use benchmark::episodes::{Prepared, Request, files, merge};

fn request(count: u64) -> Request {
    let seed1 = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/seed-1.toml");
    Request {
        scenarios: vec![seed1],
        count,
        walkers: 1,
        jobs: Some(2),
        sim: None,
    }
}

fn shards(r: &Request, n: usize) -> Vec<(PathBuf, Vec<u8>)> {
    let prepared = Prepared::prepare(r).unwrap();
    (1..=n)
        .map(|index| {
            let bytes = prepared
                .run_shard(Shard { index, count: n }, &|| {})
                .unwrap();
            (
                PathBuf::from(format!("episodes-shard-{index}-of-{n}.json")),
                bytes,
            )
        })
        .collect()
}

#[test]
fn episode_shards_merge_into_the_unsharded_files() {
    let r = request(5);
    let prepared = Prepared::prepare(&r).unwrap();
    let whole = prepared.files(&prepared.run(&|| {}).unwrap());
    for n in [2, 7] {
        let m = merge(&shards(&r, n)).unwrap();
        let (merged_request, results) = (m.request, m.results);
        // Threads are not part of what a shard defines.
        let defined = Request {
            jobs: None,
            ..r.clone()
        };
        assert_eq!(merged_request, defined);
        let merged = files(&merged_request, &results);
        // episodes.csv and episodes.md to the byte; the timing file has the same rows.
        assert_eq!(whole[0], merged[0], "{n} shards");
        assert_eq!(whole[1], merged[1], "{n} shards");
        let rows = |f: &(String, Vec<u8>)| f.1.iter().filter(|&&b| b == b'\n').count();
        assert_eq!(rows(&whole[2]), rows(&merged[2]));
    }
}

#[test]
fn episode_shards_of_another_request_are_refused() {
    let mut mixed = shards(&request(3), 2);
    mixed[1] = shards(&request(4), 2).remove(1);
    let e = merge(&mixed).unwrap_err().to_string();
    assert!(
        e.starts_with("episodes-shard-2-of-2.json: a shard of another"),
        "{e}"
    );
    let bench_shard = (PathBuf::from("b.json"), br#"{"format": "diffbot-bench-shard", "format_version": 1, "shard": [1, 1], "options": {}, "inputs": []}"#.to_vec());
    let e = merge(&[bench_shard]).unwrap_err().to_string();
    assert!(e.contains("not \"diffbot-episodes-shard\""), "{e}");
}
