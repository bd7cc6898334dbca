"""Runs OMPL's own `ompl_benchmark_statistics.py` (from the `ompl` wheel) on a
`diffbot bench` log, loads the SQLite database it makes, and checks it against the
benchmark's `bench-runs.csv` read with pandas.

usage: check_ompl.py BENCH.log bench-runs.csv DATABASE

Prints one JSON object per planner: runs, solved, progress samples. Exits 1 with the
reason on the first disagreement.
"""
import json
import pathlib
import sqlite3
import subprocess
import sys

import ompl
import pandas as pd


def fail(why):
    print(why, file=sys.stderr)
    sys.exit(1)


def main():
    log, runs_csv, db = sys.argv[1], sys.argv[2], sys.argv[3]
    script = pathlib.Path(ompl.__file__).parent / "ompl_benchmark_statistics.py"
    done = subprocess.run([sys.executable, str(script), "-d", db, log],
                          capture_output=True, text=True)
    if done.returncode != 0:
        fail(f"ompl_benchmark_statistics.py failed:\n{done.stdout}\n{done.stderr}")
    runs = pd.read_csv(runs_csv)
    expected_columns = {"scenario", "planner", "seed", "solved", "total_ms", "length"}
    if not expected_columns <= set(runs.columns):
        fail(f"bench-runs.csv columns {list(runs.columns)}")
    con = sqlite3.connect(db)
    (experiment, version, seed, host, date) = con.execute(
        "SELECT name, version, seed, hostname, date FROM experiments").fetchone()
    if not version.startswith("diffbot ") or not host or not date[:2] == "20":
        fail(f"header: version {version!r}, host {host!r}, date {date!r}")
    report = {}
    for planner, group in runs.groupby("planner", sort=False):
        name = "diffbot_" + planner.replace("-", "_")
        rows = con.execute(
            "SELECT runs.id, time, solved, seed, simplified_solution_length "
            "FROM runs JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id "
            "WHERE plannerConfigs.name = ? ORDER BY runs.id", (name,)).fetchall()
        if len(rows) != len(group):
            fail(f"{name}: {len(rows)} runs in the database, {len(group)} in bench-runs.csv")
        for (rid, time, solved, rseed, length), (_, r) in zip(rows, group.iterrows()):
            if abs(time - r["total_ms"] / 1e3) > 1e-9 * max(1.0, time):
                fail(f"{name} run {rid}: time {time} s, bench-runs.csv {r['total_ms']} ms")
            if bool(solved) != bool(r["solved"]) or int(rseed) != int(r["seed"]):
                fail(f"{name} run {rid}: solved/seed {solved}/{rseed} vs {r['solved']}/{r['seed']}")
            if r["solved"] and abs(length - r["length"]) > 1e-9 * length:
                fail(f"{name} run {rid}: length {length} vs {r['length']}")
        progress = con.execute(
            "SELECT COUNT(*) FROM progress JOIN runs ON progress.runid = runs.id "
            "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id "
            "WHERE plannerConfigs.name = ?", (name,)).fetchone()[0]
        if planner == "rrt-star" and progress < len(group):
            fail(f"{name}: {progress} progress samples for {len(group)} runs")
        report[planner] = {"runs": len(rows), "solved": int(group["solved"].sum()),
                           "progress samples": progress}
    scenarios = list(runs["scenario"].unique())
    print(json.dumps({"experiment": experiment, "scenarios": scenarios, "planners": report}))


main()
