"""The package against the command line: the same samples, the same bytes, the same
messages, for the same inputs and seed."""

from __future__ import annotations

import threading
import time

import numpy as np
import pandas as pd
import pytest

import diffbot
from conftest import run_cli, timeless

SEED1 = "scenarios/seed-1.toml"
TB3 = "scenarios/maps/turtlebot3-world.toml"


@pytest.fixture(autouse=True)
def _at_root(root, monkeypatch):
    monkeypatch.chdir(root)


@pytest.mark.parametrize("scenario,planner,seed", [(SEED1, "rrt", 2), (SEED1, "lattice", 1), (TB3, "lattice", 3), (TB3, "rrt", 4)])
def test_plan_is_the_cli_plan(cli, tmp_path, scenario, planner, seed):
    p = tmp_path / "p.csv"
    done = run_cli(cli, "plan", scenario, "-o", p, "--seed", seed, "--planner", planner,
                   "--tree", tmp_path / "t.csv", "--report", tmp_path / "r.json")
    assert done.returncode == 0, done.stderr
    result = diffbot.plan(diffbot.Scenario.load(scenario), planner=planner, seed=seed)
    assert result.path_csv() == p.read_text()
    # The arrays are the file's numbers, exactly, as pandas reads them.
    df = pd.read_csv(p)
    for column in ["t", "x", "y", "theta", "v", "omega"]:
        assert result.path[column].dtype == np.float64
        np.testing.assert_array_equal(result.path[column], df[column].to_numpy())
    # Written by the package: the same three files, byte for byte.
    result.write(tmp_path / "p2.csv", tree=tmp_path / "t2.csv", report=tmp_path / "r2.json")
    for a, b in [("p.csv", "p2.csv"), ("t.csv", "t2.csv"), ("r.json", "r2.json")]:
        assert (tmp_path / a).read_bytes() == (tmp_path / b).read_bytes(), a
    assert result.report["path_length"] == pytest.approx(result.length, abs=1e-12)
    assert result.tree.rows == result.report["tree_nodes"]


def test_run_writes_the_cli_run_files(cli, tmp_path):
    done = run_cli(cli, "run", SEED1, "--out", tmp_path / "cli", "--seed", 2)
    assert done.returncode == 0, done.stderr
    run = diffbot.run(SEED1, seed=2)
    assert run.succeeded and run.reached and not run.collided
    run.write(tmp_path / "py")
    written = sorted(f.name for f in (tmp_path / "py").iterdir())
    assert written == ["seed-1.path.csv", "seed-1.plan.json", "seed-1.summary.json", "seed-1.track.csv", "seed-1.tree.csv"]
    for name in written:
        assert (tmp_path / "cli" / name).read_bytes() == (tmp_path / "py" / name).read_bytes(), name
    log = pd.read_csv(tmp_path / "cli/seed-1.track.csv")
    pd.testing.assert_frame_equal(run.to_dataframe()[log.columns], log, check_dtype=False)
    assert run.summary["reached"] is True


def test_track_reads_and_checks_a_path_file(cli, tmp_path):
    path = tmp_path / "p.csv"
    assert run_cli(cli, "plan", SEED1, "-o", path, "--seed", 3).returncode == 0
    done = run_cli(cli, "track", SEED1, path, "-o", tmp_path / "t.csv", "--summary", tmp_path / "s.json", "--seed", 5)
    assert done.returncode == 0, done.stderr
    run = diffbot.track(SEED1, path, seed=5)
    run.write(track=tmp_path / "t2.csv", summary=tmp_path / "s2.json")
    assert (tmp_path / "t.csv").read_bytes() == (tmp_path / "t2.csv").read_bytes()
    assert (tmp_path / "s.json").read_bytes() == (tmp_path / "s2.json").read_bytes()
    # A path file of another scenario is refused with the command line's message.
    other = tmp_path / "other.csv"
    assert run_cli(cli, "plan", "scenarios/seed-2.toml", "-o", other).returncode == 0
    cli_says = run_cli(cli, "track", SEED1, other, "-o", tmp_path / "x.csv", "--summary", tmp_path / "x.json")
    assert cli_says.returncode == 2
    with pytest.raises(diffbot.InputError) as e:
        diffbot.track(SEED1, other)
    assert cli_says.stderr.strip() == f"diffbot: error: {e.value}"


BAD = {
    "not toml": "name = \n",
    "unknown field": "name = 'x'\ncolour = 3\n[room]\nwidth = 4\nheight = 4\n[start]\nx = 1\ny = 1\n[goal]\nx = 3\ny = 3\n",
    "out of range": "name = 'x'\n[room]\nwidth = -4\nheight = 4\n[start]\nx = 1\ny = 1\n[goal]\nx = 3\ny = 3\n",
    "start inside": "name = 'x'\n[room]\nwidth = 4\nheight = 4\n[start]\nx = 0.1\ny = 1\n[goal]\nx = 3\ny = 3\n",
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_scenarios_raise_the_cli_message(cli, tmp_path, case):
    f = tmp_path / "bad.toml"
    f.write_text(BAD[case])
    done = run_cli(cli, "plan", f, "-o", tmp_path / "p.csv")
    assert done.returncode == 2
    for load in (lambda: diffbot.Scenario.load(f), lambda: diffbot.Scenario.from_toml(BAD[case], path=f)):
        with pytest.raises(diffbot.InputError) as e:
            load()
        assert done.stderr.strip() == f"diffbot: error: {e.value}"
    assert not (tmp_path / "p.csv").exists()


def test_no_path_is_its_own_exception(cli, tmp_path):
    walled = {
        "name": "walled in",
        "room": {"width": 6.0, "height": 4.0},
        "start": {"x": 1.0, "y": 2.0, "theta": 0.0},
        "goal": {"x": 5.0, "y": 2.0, "theta": 0.0},
        "obstacles": [{"kind": "box", "center": [3.0, 2.0], "size": [0.4, 4.0]}],
    }
    s = diffbot.Scenario.from_dict(walled, path=tmp_path / "walled.toml")
    for planner in ["rrt", "lattice"]:
        with pytest.raises(diffbot.NoPathError):
            diffbot.plan(s, planner=planner, time_limit=0.5)


def test_from_dict_is_the_toml_file(root):
    text = (root / SEED1).read_text()
    import tomllib

    a = diffbot.plan(diffbot.Scenario.from_dict(tomllib.loads(text), path=root / SEED1), seed=4)
    b = diffbot.plan(diffbot.Scenario.load(SEED1), seed=4)
    assert a.path_csv() == b.path_csv()


def test_scenario_accessors_and_copies():
    s = diffbot.Scenario.load(TB3)
    assert s.world.is_map and s.robot.inflation > s.robot.footprint_radius
    cells, cols, rows, resolution, origin = s.world.grid()
    grid = np.frombuffer(cells, dtype=np.uint8).reshape(rows, cols)
    assert set(np.unique(grid)) <= {0, 100, 255} and resolution > 0
    start, goal = s.pairs(3, seed=2)[0]
    moved = s.with_poses(start, goal)
    assert (moved.start, moved.goal) == (start, goal) and s.start != start
    other = "rrt-star" if s.planner != "rrt-star" else "rrt"
    assert s.with_planner(other).planner == other and s.planner != other
    with pytest.raises(diffbot.InputError, match="planner"):
        s.with_planner("a-star")
    with pytest.raises(diffbot.InputError, match="clearance_weight"):
        s.with_clearance_weight(60)
    with pytest.raises(diffbot.InputError):
        s.with_poses(diffbot.Pose(-5, -5), goal)


def test_the_gil_is_released_while_rust_works():
    # While a benchmark runs in a thread, this thread must keep running Python.
    ticks = 0
    worker = threading.Thread(target=lambda: diffbot.bench([SEED1], ["rrt-seed"], range(1, 9), jobs=1))
    worker.start()
    started = time.monotonic()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    assert time.monotonic() - started > 0.05, "the benchmark was too short to tell"
    assert ticks > 20, f"{ticks} ticks: the GIL was held"


def test_threads_plan_in_parallel_to_the_same_answers():
    s = diffbot.Scenario.load(TB3)
    pairs = s.pairs(6, seed=5)
    alone = [diffbot.plan(s.with_poses(a, b), planner="lattice").path_csv() for a, b in pairs]
    results = [None] * len(pairs)

    def work(i):
        a, b = pairs[i]
        results[i] = diffbot.plan(s.with_poses(a, b), planner="lattice").path_csv()

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(pairs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == alone


def test_bench_shards_merge_to_the_cli_bench(cli, tmp_path):
    args = ([SEED1, "scenarios/seed-2.toml"], ["rrt", "lattice", "rrt-seed"], range(1, 5))
    done = run_cli(cli, "bench", *args[0], "--planners", "rrt,lattice,rrt-seed", "--seeds", "1..4", "--out", tmp_path / "cli")
    assert done.returncode == 0, done.stderr
    shards = [diffbot.bench(*args, shard=(i, 3), out=tmp_path / "shards") for i in (1, 2, 3)]
    assert all(isinstance(s, bytes) for s in shards)
    merged = diffbot.merge(sorted((tmp_path / "shards").iterdir()), out=tmp_path / "py")
    cli_files = sorted(f.name for f in (tmp_path / "cli").iterdir())
    assert cli_files == sorted(merged.files)
    for name in cli_files:
        assert timeless(name, (tmp_path / "cli" / name).read_bytes()) == timeless(name, (tmp_path / "py" / name).read_bytes()), name
    # And through the command line's own merge.
    done = run_cli(cli, "merge", *sorted((tmp_path / "shards").iterdir()), "--out", tmp_path / "cli-merged")
    assert done.returncode == 0, done.stderr
    for name in cli_files:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli-merged" / name).read_bytes() or name.endswith((".md", ".log"))
    runs = merged.runs
    assert runs.rows == 2 * 3 * 4 and set(runs["planner"]) == {"rrt", "lattice", "rrt-seed"}


def test_outputs_never_replace_inputs(tmp_path):
    run = diffbot.run(SEED1, seed=1)
    with pytest.raises(diffbot.OutputError):
        run.write(track=SEED1, summary=tmp_path / "s.json")
    assert not (tmp_path / "s.json").exists()


def test_episodes_shards_merge_to_the_cli_episodes(cli, tmp_path):
    done = run_cli(cli, "episodes", SEED1, "--count", "3", "--walkers", "1", "--out", tmp_path / "cli")
    assert done.returncode == 0, done.stderr
    for i in (1, 2):
        diffbot.episodes([SEED1], count=3, walkers=1, shard=(i, 2), out=tmp_path / "shards")
    merged = diffbot.merge(sorted((tmp_path / "shards").iterdir()), out=tmp_path / "py")
    for name in ["episodes.csv", "episodes.md"]:
        assert (tmp_path / "cli" / name).read_bytes() == (tmp_path / "py" / name).read_bytes(), name
    assert merged.runs.rows == 3 and "Navigation episodes" in merged.summary


def test_a_map_scenario_from_a_dict(root, tmp_path):
    # Relative map files are found beside `path`, as a scenario file's are.
    tables = {
        "name": "arena",
        "map": {"yaml": "maps/turtlebot3_world.yaml"},
        "robot": {"preset": "turtlebot3-waffle", "inflation": 0.3},
        "start": {"x": -2.0, "y": -0.5, "theta": 0.0},
        "goal": {"x": 1.8, "y": 1.0, "theta": 1.57, "tolerance": 0.1},
    }
    s = diffbot.Scenario.from_dict(tables, path=root / "arena.toml")
    assert s.world.is_map and any(str(f).endswith("turtlebot3_world.yaml") for f in s.files)
    same = diffbot.Scenario.load(TB3)
    assert diffbot.plan(s, planner="lattice").path_csv() == diffbot.plan(same, planner="lattice").path_csv()
    with pytest.raises(diffbot.InputError, match="map"):
        diffbot.Scenario.from_dict(tables, path=tmp_path / "elsewhere.toml")


@pytest.mark.parametrize("call", [
    lambda: diffbot.plan(SEED1, seed=-1),
    lambda: diffbot.plan(SEED1, seed=2**64),
    lambda: diffbot.plan(SEED1, seed=1.5),
    lambda: diffbot.bench([SEED1], ["rrt"], range(1, 3), shard=(0, 2)),
    lambda: diffbot.bench([SEED1], ["rrt"], range(1, 3), shard=(3, 2)),
    lambda: diffbot.bench([SEED1], ["rrt"], [3, 1]),
    lambda: diffbot.bench([SEED1], ["rrt"], range(1, 3), time_limit=float("nan")),
    lambda: diffbot.bench([], ["rrt"], 1),
    lambda: diffbot.episodes([SEED1], count=0),
    lambda: diffbot.episodes([SEED1], count=-3),
    lambda: diffbot.Scenario.load(SEED1).pairs(0),
    lambda: diffbot.merge([]),
])
def test_hostile_arguments_are_input_errors(call):
    with pytest.raises(diffbot.InputError):
        call()


def test_a_tampered_shard_is_refused_not_a_panic(tmp_path):
    import json

    shard = json.loads(diffbot.bench([SEED1], ["rrt"], range(1, 3), shard=(1, 1)))
    for field, value in [("time_limit", "NaN"), ("time_limit", "-1"), ("seeds", [5, 1]), ("budget_ms", "inf")]:
        bad = dict(shard, options=dict(shard["options"], **{field: value}))
        with pytest.raises(diffbot.InputError, match="t.json"):
            diffbot.merge([("t.json", json.dumps(bad).encode())])
    episodes = json.loads(diffbot.episodes([SEED1], count=2, shard=(1, 1)))
    for value in [0, 10**12]:
        bad = dict(episodes, options=dict(episodes["options"], count=value))
        with pytest.raises(diffbot.InputError, match="e.json"):
            diffbot.merge([("e.json", json.dumps(bad).encode())])


def test_mistakes_a_new_user_makes_are_named(tmp_path):
    s, tb = diffbot.Scenario.load(SEED1), diffbot.Scenario.load(TB3)
    # A path planned for another scenario is checked as a path file would be.
    with pytest.raises(diffbot.InputError, match="not this scenario's"):
        diffbot.track(tb, diffbot.plan(s, seed=1))
    moved = s.with_poses(diffbot.Pose(2, 1), diffbot.Pose(9, 9))
    with pytest.raises(diffbot.InputError, match="not this scenario's"):
        diffbot.track(moved, diffbot.plan(s, seed=1))
    for bad in [(float("nan"), 0.0, 0.0), (0.0, 0.0, -5.0)]:
        with pytest.raises(diffbot.InputError, match="clearance"):
            s.world.clearance(*bad)
    with pytest.raises(diffbot.InputError, match="start.theta"):
        s.with_poses(diffbot.Pose(1, 1, 1e300), diffbot.Pose(9, 9))
    with pytest.raises(diffbot.InputError, match="a list"):
        diffbot.merge("bench-shard-1-of-1.json")
    with pytest.raises(diffbot.InputError, match="no-such.json"):
        diffbot.merge([tmp_path / "no-such.json"])
    with pytest.raises(diffbot.InputError, match="NaN"):
        diffbot.Scenario.from_dict({"name": "x", "room": {"width": float("nan"), "height": 4}})
    with pytest.raises(diffbot.InputError, match="budget_ms"):
        diffbot.bench([SEED1], ["rrt"], 1, budget_ms=float("nan"))
    (tmp_path / "a-file").write_text("")
    with pytest.raises(diffbot.OutputError, match="a-file"):
        diffbot.bench([SEED1], ["rrt"], 1, out=tmp_path / "a-file")


def test_ctrl_c_stops_a_long_benchmark_soon(tmp_path):
    import _thread

    # A benchmark of minutes, interrupted after half a second, as Ctrl-C would.
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        diffbot.bench([SEED1], ["rrt-seed"], range(1, 5001), jobs=1, out=tmp_path / "b")
    assert time.monotonic() - started < 10
    assert not (tmp_path / "b").exists()
