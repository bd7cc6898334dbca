"""A sharded benchmark on a local Ray cluster: one worker against two, the same run.

Starts Ray with 2 CPUs on loopback (run it inside `unshare -n`, as root:
`unshare -n sh -c 'ip link set lo up; python python/benchmarks/sweep_speed.py'`), then
runs the same benchmark as 1 shard (one task, one worker) and as 2 shards (two tasks at
once), alternately, `--rounds` times each; prints the medians and their ratio, and checks
that every round's files are the same bar the wall times.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
from conftest import timeless  # noqa: E402

import diffbot  # noqa: E402
import diffbot.sweep  # noqa: E402


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("scenarios", nargs="*", default=["scenarios/seed-1.toml", "scenarios/seed-2.toml", "scenarios/maps/turtlebot3-world.toml"])
    p.add_argument("--planners", default="rrt-seed,rrt,lattice")
    p.add_argument("--seeds", type=int, default=100)
    p.add_argument("--rounds", type=int, default=3)
    a = p.parse_args()
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    import ray

    ray.init(num_cpus=2, include_dashboard=False, _node_ip_address="127.0.0.1", log_to_driver=False)
    planners = a.planners.split(",")
    walls = {1: [], 2: []}
    first = None
    for _ in range(a.rounds):
        for shards in (1, 2):
            t0 = time.perf_counter()
            r = diffbot.sweep.bench(a.scenarios, planners, range(1, a.seeds + 1), shards=shards, progress=None)
            walls[shards].append(time.perf_counter() - t0)
            files = {n: timeless(n, d) for n, d in r.files.items()}
            first = first or files
            assert files == first, "a round's files differ"
    one, two = (statistics.median(walls[k]) for k in (1, 2))
    print(f"{len(r.runs['seed'])} runs; 1 worker {one:.2f} s, 2 workers {two:.2f} s (medians of {a.rounds}): {one / two:.2f}x")
    print(f"every round's files the same bar the wall times: yes ({len(first)} files)")


if __name__ == "__main__":
    main()
