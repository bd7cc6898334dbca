"""Sharded benchmarks on a local Ray cluster: the merged files are the unsharded ones, a
shard whose worker dies is retried, one that keeps failing is named and nothing is
written.

Ray listens on sockets, so these tests run only where the network is this machine's
loopback and nothing else (a namespace made with `unshare -n`, as CI runs them); with
DIFFBOT_PYTHON_REQUIRED=1 they fail rather than skip elsewhere.
"""

from __future__ import annotations

import os
import socket
from pathlib import Path

import pytest

import diffbot
from conftest import timeless

SCENARIOS = ["scenarios/seed-1.toml", "scenarios/seed-2.toml"]
PLANNERS = ["rrt", "lattice", "rrt-seed"]
SEEDS = range(1, 7)


def _confined() -> bool:
    # The interfaces of this process's own network namespace (sysfs may show another's).
    return [name for _, name in socket.if_nameindex()] == ["lo"]


@pytest.fixture(scope="module")
def ray_cluster():
    if not _confined():
        message = "Ray may only start where loopback is the only network (run under unshare -n)"
        if os.environ.get("DIFFBOT_PYTHON_REQUIRED"):
            pytest.fail(message)
        pytest.skip(message)
    ray = pytest.importorskip("ray") if not os.environ.get("DIFFBOT_PYTHON_REQUIRED") else __import__("ray")
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    ray.init(
        num_cpus=2,
        include_dashboard=False,
        _node_ip_address="127.0.0.1",
        log_to_driver=False,
    )
    yield ray
    ray.shutdown()


@pytest.fixture(autouse=True)
def _at_root(root, monkeypatch):
    monkeypatch.chdir(root)


def _same(a: Path, b: dict) -> None:
    names = sorted(p.name for p in a.iterdir())
    assert names == sorted(b)
    for name in names:
        assert timeless(name, (a / name).read_bytes()) == timeless(name, b[name]), name


def test_a_sharded_bench_is_the_unsharded_one(ray_cluster, tmp_path):
    import diffbot.sweep

    whole = diffbot.bench(SCENARIOS, PLANNERS, SEEDS)
    said = []
    merged = diffbot.sweep.bench(SCENARIOS, PLANNERS, SEEDS, out=tmp_path / "ray", shards=3, progress=said.append)
    _same(tmp_path / "ray", whole.files)
    assert merged.runs.rows == len(SCENARIOS) * len(PLANNERS) * len(SEEDS)
    assert len(said) == 3 and all("shard" in s for s in said)


def test_a_killed_worker_s_shard_is_retried(ray_cluster, tmp_path):
    import diffbot.sweep

    fault = tmp_path / "fault"
    fault.mkdir()
    whole = diffbot.bench(SCENARIOS, PLANNERS, SEEDS)
    diffbot.sweep.bench(SCENARIOS, PLANNERS, SEEDS, out=tmp_path / "ray", shards=2, _fault=str(fault))
    assert (fault / "shard-1-attempted").exists(), "the first attempt did not die"
    _same(tmp_path / "ray", whole.files)


def test_a_shard_that_keeps_failing_is_named_and_nothing_is_written(ray_cluster, tmp_path):
    import diffbot.sweep

    fault = tmp_path / "fault"
    fault.mkdir()
    with pytest.raises(diffbot.sweep.ShardFailed, match="shard 1/2"):
        diffbot.sweep.bench(SCENARIOS, PLANNERS, SEEDS, out=tmp_path / "ray", shards=2, retries=0, _fault=str(fault))
    assert not (tmp_path / "ray").exists()


def test_bad_input_is_refused_before_any_task(ray_cluster, tmp_path):
    import diffbot.sweep

    with pytest.raises(diffbot.InputError, match="no-such.toml"):
        diffbot.sweep.bench(["no-such.toml"], PLANNERS, SEEDS, out=tmp_path / "ray")
    with pytest.raises(diffbot.InputError, match="planners"):
        diffbot.sweep.bench(SCENARIOS, ["a-star"], SEEDS, out=tmp_path / "ray")
    assert not (tmp_path / "ray").exists()


def test_sharded_episodes_are_the_unsharded_ones(ray_cluster, tmp_path):
    import diffbot.sweep

    whole = diffbot.episodes(["scenarios/seed-1.toml"], count=4, walkers=1)
    merged = diffbot.sweep.episodes(["scenarios/seed-1.toml"], count=4, walkers=1, shards=3, out=tmp_path / "ray", progress=None)
    for name in ["episodes.csv", "episodes.md"]:
        assert (tmp_path / "ray" / name).read_bytes() == whole.files[name], name
    assert merged.runs.rows == 4


def test_the_sweep_runs_from_the_shell(ray_cluster, tmp_path, root):
    import subprocess
    import sys

    # A second driver joins this test's cluster through RAY_ADDRESS (loopback only).
    env = {**os.environ, "RAY_ADDRESS": ray_cluster.get_runtime_context().gcs_address}
    done = subprocess.run(
        [sys.executable, "-m", "diffbot.sweep", "bench", "scenarios/seed-1.toml", "--planners", "rrt,lattice",
         "--seeds", "1..3", "--shards", "2", "--out", str(tmp_path / "cli")],
        cwd=root, env=env, capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert "| seed-1 | rrt |" in done.stdout
    assert (tmp_path / "cli" / "bench-runs.csv").exists()
