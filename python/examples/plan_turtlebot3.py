"""Plan on the TurtleBot3 world's map with every planner, drive the lattice's path, and
plot both with matplotlib: the map, the paths, and the robot's speed over time.

    pip install .            # add matplotlib for the figure: pip install '.[plot]'
    python python/examples/plan_turtlebot3.py --out out/python-example

Run from the repository (the scenario names its map relative to itself). Without
matplotlib it prints the same numbers and writes the run's files, and says it drew nothing.
"""

from __future__ import annotations

import argparse
import os

import numpy as np

try:
    import matplotlib

    matplotlib.use("Agg")  # files, not a window: this also runs on a machine without one
    import matplotlib.pyplot as plt
except ImportError:
    plt = None

import diffbot


def draw_map(ax, world) -> None:
    cells, cols, rows, resolution, (ox, oy) = world.grid()
    grid = np.frombuffer(cells, dtype=np.uint8).reshape(rows, cols)
    shade = np.where(grid == 100, 0.15, np.where(grid == 255, 0.6, 1.0))
    extent = (ox, ox + cols * resolution, oy, oy + rows * resolution)
    ax.imshow(shade, origin="lower", extent=extent, cmap="gray", vmin=0, vmax=1)
    # Frame what was mapped, not the unknown margin round it.
    known_rows, known_cols = np.nonzero(grid != 255)
    ax.set_xlim(ox + (known_cols.min() - 5) * resolution, ox + (known_cols.max() + 5) * resolution)
    ax.set_ylim(oy + (known_rows.min() - 5) * resolution, oy + (known_rows.max() + 5) * resolution)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="scenarios/maps/turtlebot3-world.toml")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", default="out/python-example")
    args = parser.parse_args()

    s = diffbot.Scenario.load(args.scenario)
    plans = {}
    for planner in ["rrt", "rrt-star", "lattice"]:
        result = diffbot.plan(s, planner=planner, seed=args.seed)
        r = result.report
        label = f"{planner}: {result.length:.2f} m, least clearance {r['least_clearance']:.2f} m"
        plans[label] = result
        print(f"{label}, planned in {result.planning_time_s * 1e3:.1f} ms")

    run = diffbot.run(s.with_planner("lattice"), seed=args.seed)
    summary = run.summary
    print(f"driven: reached {summary['reached']}, final error {summary['final_position_error'] * 100:.1f} cm")
    run.write(args.out)
    print(f"the run's files (as diffbot run writes them) in {args.out}")
    if plt is None:
        print("matplotlib is not installed: no figure drawn (pip install '.[plot]')")
        return
    print(draw(s, plans, run, args.out))


def draw(s, plans, run, out) -> str:
    """The map with the planned and driven paths, and the speeds over time; the file."""
    fig, (ax, speed) = plt.subplots(1, 2, figsize=(12, 5.5))
    draw_map(ax, s.world)
    for label, result in plans.items():
        ax.plot(result.path.x, result.path.y, label=label)
    log = run.log
    ax.plot(log.x, log.y, "k--", lw=1, label="driven (lattice)")
    ax.plot([s.start.x], [s.start.y], "go")
    ax.plot([s.goal.x], [s.goal.y], "r*", ms=12)
    ax.set_aspect("equal")
    ax.legend(loc="lower left", fontsize=8)
    ax.set_title(s.name)
    speed.plot(log.t, log.v, label="v (m/s)")
    speed.plot(log.t, log.omega, label="omega (rad/s)")
    speed.set_xlabel("t (s)")
    speed.legend()
    summary = run.summary
    speed.set_title(
        f"reached {summary['reached']}, final error {summary['final_position_error'] * 100:.1f} cm"
    )
    os.makedirs(out, exist_ok=True)
    figure = os.path.join(out, "turtlebot3-world.png")
    fig.tight_layout()
    fig.savefig(figure, dpi=100)
    return figure


if __name__ == "__main__":
    main()
