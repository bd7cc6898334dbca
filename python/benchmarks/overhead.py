"""What a plan costs from Python over the Rust call inside it.

For each of N pairs drawn in a map scenario (Nav2's protocol, `Scenario.pairs`), each
planner plans R times; every call is timed from Python (`plan`, and `plan` then the path's
numpy columns) and from inside the native module (`planning_time_s`: `mission::plan`
alone). Prints the medians and their ratios, all from this one run.

    python python/benchmarks/overhead.py [--scenario S] [--pairs 50] [--repeat 5]

Build the package in release (`pip install .`) before timing.
"""

from __future__ import annotations

import argparse
import statistics
import time

import diffbot


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--scenario", default="scenarios/maps/turtlebot3-world.toml")
    p.add_argument("--pairs", type=int, default=50)
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--planners", default="lattice,rrt")
    a = p.parse_args()
    s = diffbot.Scenario.load(a.scenario)
    problems = [s.with_poses(start, goal) for start, goal in s.pairs(a.pairs, seed=1)]
    print(f"{a.scenario}: {len(problems)} pairs x {a.repeat}")
    print("| planner | Rust call (median) | Python call | ratio | Python call + path arrays | ratio |")
    print("|---|---|---|---|---|---|")
    for planner in a.planners.split(","):
        rust, call, arrays = [], [], []
        for _ in range(a.repeat):
            for problem in problems:
                t0 = time.perf_counter()
                try:
                    r = diffbot.plan(problem, planner=planner)
                except diffbot.NoPathError:
                    continue
                t1 = time.perf_counter()
                r.path.x
                t2 = time.perf_counter()
                rust.append(r.planning_time_s)
                call.append(t1 - t0)
                arrays.append(t2 - t0)
        m = [statistics.median(v) * 1e3 for v in (rust, call, arrays)]
        print(
            f"| {planner} | {m[0]:.3f} ms | {m[1]:.3f} ms | {m[1] / m[0]:.3f} | "
            f"{m[2]:.3f} ms | {m[2] / m[0]:.3f} |"
        )


if __name__ == "__main__":
    main()
