"""Sweeps past one machine: a benchmark (or the navigation episodes) split into shards
that run as Ray tasks.

``bench(scenarios, planners, seeds, out=DIR, shards=N)`` splits the benchmark into N
deterministic shards (the k-th run of the canonical order, cases then planners then
seeds, goes to shard k mod N), runs each as a Ray task on whatever cluster
``ray.init()`` connects to (a laptop's own, or one by address), reports progress as
shards finish, and merges them into exactly the files ``diffbot bench`` writes (byte for
byte bar the wall times). A shard whose worker dies or raises is retried
(``retries`` times) and named if it still fails; nothing is written unless every shard
came back. The same shards run anywhere: ``diffbot bench --shard I/N`` and
``diffbot merge`` (docs/sweeps.md). ``episodes(...)`` does the same for ``diffbot episodes``.

From the shell: ``python -m diffbot.sweep bench SCENARIO... --shards 4 --out DIR``
(or ``episodes SCENARIO... --count 500 --shards 4``).

Ray is imported only here (``pip install 'diffbot[ray]'``).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import Callable, Optional, Sequence

from . import _api, _diffbot
from ._results import BenchResult


class ShardFailed(_diffbot.DiffbotError):
    """A shard failed on every attempt; its name and the last error are in the message."""


# What a task returns in place of a shard file when its input was refused.
_REFUSED = "<refused>"

_SHARD = {"bench": "bench_shard", "episodes": "episodes_shard", "soak": "_soak_shard"}


def _soak_shard(spec: str, index: int, count: int) -> tuple[str, bytes]:
    """One soak shard: `cargo xtask soak` in the repository, which drives the binary."""
    import json
    import subprocess

    o = json.loads(spec)
    name = f"soak-shard-{index}-of-{count}.json"
    args = ["cargo", "xtask", "soak", str(o["n"]), "--seed", str(o["seed"]), "--jobs", "1",
            "--time-limit", str(o["time_limit"]), "--shard", f"{index}/{count}"]
    done = subprocess.run(args, cwd=o["root"], capture_output=True, text=True)
    path = os.path.join(o["root"], "out", "soak", name)
    # Exit 1 is a soak that found something (a panic, a contact): its file says what.
    if done.returncode not in (0, 1) or not os.path.exists(path):
        raise RuntimeError(f"cargo xtask soak --shard {index}/{count} exited {done.returncode}: {done.stderr[-2000:]}")
    with open(path, "rb") as f:
        return name, f.read()


def _run_shard(kind: str, spec: str, index: int, count: int, fault: Optional[str]) -> tuple[str, bytes]:
    # The test of retries passes `fault`: a folder where the first attempt of shard 1
    # leaves a mark and then ends its worker process, as a machine lost mid-task would.
    if fault is not None and index == 1:
        mark = os.path.join(fault, "shard-1-attempted")
        if not os.path.exists(mark):
            open(mark, "w").close()
            os._exit(17)
    try:
        if kind == "soak":
            return _soak_shard(spec, index, count)
        return getattr(_diffbot, _SHARD[kind])(spec, index, count)
    except _diffbot.InputError as e:
        # Bad input fails the same way on every attempt: hand it back, not retried.
        return _REFUSED, str(e).encode()


def _say(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def _shards(
    kind: str,
    spec: str,
    shards: int,
    cpus: int,
    retries: int,
    progress: Optional[Callable[[str], None]],
    fault: Optional[str],
    only: Optional[Sequence[int]] = None,
) -> list[tuple[str, bytes]]:
    """Runs the `shards` shards of `spec` (or those of them in `only`) as Ray tasks;
    their files, in shard order."""
    import ray

    _api._whole("shards", shards, least=1)
    _api._whole("retries", retries)
    if shards > 100_000:
        raise _diffbot.InputError(f"shards: must lie in 1..=100000, got {shards}")
    if only is not None and not all(isinstance(i, int) and 1 <= i <= shards for i in only):
        raise _diffbot.InputError(f"only: shard numbers in 1..={shards} are needed, got {only!r}")
    if not ray.is_initialized():
        ray.init()
    task = ray.remote(max_retries=retries, retry_exceptions=True, num_cpus=cpus)(_run_shard)
    started = time.monotonic()
    pending = {
        task.options(name=f"diffbot {kind} shard {i}/{shards}").remote(kind, spec, i, shards, fault): i
        for i in (only if only is not None else range(1, shards + 1))
    }
    done: dict[int, tuple[str, bytes]] = {}
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        index = pending.pop(ready[0])
        try:
            done[index] = ray.get(ready[0])
        except Exception as e:  # Ray wraps the task's own error; name the shard.
            for ref in pending:
                ray.cancel(ref, force=True)
            raise ShardFailed(
                f"{kind} shard {index}/{shards} failed after {retries + 1} attempts: {e}"
            ) from e
        if done[index][0] == _REFUSED:
            for ref in pending:
                ray.cancel(ref, force=True)
            raise _diffbot.InputError(f"{kind} shard {index}/{shards}: {done[index][1].decode()}")
        if progress is not None:
            progress(
                f"{kind} shard {index}/{shards} done ({len(done)}/{len(done) + len(pending)}, "
                f"{time.monotonic() - started:.1f} s)"
            )
    return [done[i] for i in sorted(done)]


def bench(
    scenarios: Sequence[str],
    planners: Optional[Sequence[str]] = None,
    seeds=None,
    *,
    out: Optional[str] = None,
    shards: int = 2,
    retries: int = 3,
    progress: Optional[Callable[[str], None]] = _say,
    _fault: Optional[str] = None,
    **options,
) -> BenchResult:
    """The benchmark of ``diffbot.bench`` (same arguments) as ``shards`` Ray tasks,
    merged; written into ``out`` when given. Calls ``ray.init()`` if Ray is not
    running yet (set RAY_ADDRESS to join a cluster)."""
    # A task takes one CPU and runs its shard on one thread, so N workers run N shards.
    options.setdefault("jobs", 1)
    spec = _api._options(scenarios, planners, seeds, **options)
    # Refuse bad input here, before any task: loading is cheap next to the runs.
    _diffbot.bench_check(spec)
    files = _shards("bench", spec, shards, options["jobs"], retries, progress, _fault)
    merged = _api.merge(files)
    if out is not None:
        merged.write(out)
    return merged


def episodes(
    scenarios: Sequence[str],
    count: int = 500,
    walkers: int = 0,
    *,
    sim: Optional[str] = None,
    out: Optional[str] = None,
    shards: int = 2,
    retries: int = 3,
    jobs: int = 1,
    progress: Optional[Callable[[str], None]] = _say,
    _fault: Optional[str] = None,
) -> BenchResult:
    """The navigation benchmark of ``diffbot.episodes`` (same arguments) as ``shards``
    Ray tasks, merged into ``episodes.csv`` and ``episodes.md`` (the unsharded bytes)
    and ``episodes-timing.csv``; written into ``out`` when given."""
    spec = _api._episodes_spec(scenarios, count, walkers, jobs, sim)
    # Refuse bad input before any task: this loads the scenarios and plans their paths.
    _diffbot.episodes_check(spec)
    files = _shards("episodes", spec, shards, jobs, retries, progress, _fault)
    merged = _api.merge(files)
    if out is not None:
        merged.write(out)
    return merged


def soak(
    n: int,
    *,
    seed: int = 1,
    time_limit: float = 10.0,
    shards: int = 2,
    retries: int = 1,
    root: Optional[str] = None,
    only: Optional[Sequence[int]] = None,
    progress: Optional[Callable[[str], None]] = _say,
) -> tuple[bool, str]:
    """The soak (``cargo xtask soak N``: N random scenarios, every planner, both
    backends) as ``shards`` Ray tasks, each running ``cargo xtask soak N --shard i/n``
    in the repository at ``root`` (here by default; on a cluster, a checkout every node
    has); the shard files are merged by ``cargo xtask soak-merge`` into
    ``out/soak/soak.md``. Returns whether every run was clean (no panic, contact or
    checker failure) and the report. ``only`` runs just those shard numbers: an even
    sample of a soak too long for the time at hand, reported as what ran."""
    import json
    import subprocess

    root = os.path.abspath(root or os.getcwd())
    spec = json.dumps({"n": n, "seed": seed, "time_limit": time_limit, "root": root})
    files = _shards("soak", spec, shards, 1, retries, progress, None, only)
    folder = os.path.join(root, "out", "soak")
    os.makedirs(folder, exist_ok=True)
    paths = []
    for name, data in files:
        paths.append(os.path.join(folder, name))
        with open(paths[-1], "wb") as f:
            f.write(data)
    partial = ["--partial"] if only is not None else []
    done = subprocess.run(["cargo", "xtask", "soak-merge", *partial, *paths], cwd=root, capture_output=True, text=True)
    if done.returncode not in (0, 1):
        raise ShardFailed(f"cargo xtask soak-merge exited {done.returncode}: {done.stderr[-2000:]}")
    return done.returncode == 0, done.stdout


def _main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m diffbot.sweep",
        description="A diffbot benchmark or episodes run as Ray tasks, merged into the files the command writes.",
    )
    p.add_argument("--address", help="a Ray cluster's address (default: RAY_ADDRESS, else a local one)")
    sub = p.add_subparsers(dest="command", required=True)
    so = sub.add_parser("soak", help="cargo xtask soak N, sharded (run in the repository)")
    so.add_argument("n", type=int)
    so.add_argument("--seed", type=int, default=1)
    so.add_argument("--time-limit", type=float, default=10.0)
    so.add_argument("--shards", type=int, default=2)
    so.add_argument("--only", help="comma-separated shard numbers: run just these")
    for name, what in [("bench", "the planner benchmark"), ("episodes", "the navigation episodes")]:
        c = sub.add_parser(name, help=f"{what}, sharded")
        c.add_argument("scenarios", nargs="+")
        c.add_argument("--shards", type=int, default=2)
        c.add_argument("--out", default=f"out/{name}")
        c.add_argument("--retries", type=int, default=3)
        if name == "bench":
            c.add_argument("--planners", help="comma-separated (default: all)")
            c.add_argument("--seeds", help="A..B inclusive, or one seed")
            c.add_argument("--budget-ms", type=float, default=50.0)
            c.add_argument("--pairs", type=int)
            c.add_argument("--pair-seed", type=int, default=1)
        else:
            c.add_argument("--count", type=int, default=500)
            c.add_argument("--walkers", type=int, default=0)
            c.add_argument("--sim", choices=["kinematic", "dynamic"])
    a = p.parse_args(argv)
    import ray

    ray.init(address=a.address) if a.address else ray.init()
    if a.command == "soak":
        only = [int(i) for i in a.only.split(",")] if a.only else None
        clean, report = soak(a.n, seed=a.seed, time_limit=a.time_limit, shards=a.shards, only=only)
        sys.stdout.write(report)
        return 0 if clean else 1
    try:
        if a.command == "bench":
            seeds = None
            if a.seeds:
                first, _, last = a.seeds.partition("..")
                seeds = range(int(first), int(last or first) + 1)
            planners = a.planners.split(",") if a.planners else None
            result = bench(
                a.scenarios, planners, seeds, out=a.out, shards=a.shards, retries=a.retries,
                budget_ms=a.budget_ms, pairs=a.pairs, pair_seed=a.pair_seed,
            )
        else:
            result = episodes(
                a.scenarios, a.count, a.walkers, sim=a.sim, out=a.out, shards=a.shards,
                retries=a.retries,
            )
    except _diffbot.DiffbotError as e:
        print(f"diffbot: error: {e}", file=sys.stderr)
        return 2
    sys.stdout.write(result.summary)
    return 0


if __name__ == "__main__":
    sys.exit(_main())
