"""Sweeps past one machine: a benchmark split into shards that run as Ray tasks.

``bench(scenarios, planners, seeds, out=DIR, shards=N)`` splits the benchmark into N
deterministic shards (the k-th run of the canonical order, cases then planners then
seeds, goes to shard k mod N), runs each as a Ray task on whatever cluster
``ray.init()`` connects to (a laptop's own, or one by address), reports progress as
shards finish, and merges them into exactly the files ``diffbot bench`` writes (byte for
byte bar the wall times). A shard whose worker dies or raises is retried
(``retries`` times) and named if it still fails; nothing is written unless every shard
came back. The same shards run anywhere: ``diffbot bench --shard I/N`` and
``diffbot merge`` (docs/sweeps.md).

From the shell: ``python -m diffbot.sweep bench SCENARIO... --shards 4 --out DIR``.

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


def _run_shard(spec: str, index: int, count: int, fault: Optional[str]) -> tuple[str, bytes]:
    # The test of retries passes `fault`: a folder where the first attempt of shard 1
    # leaves a mark and then ends its worker process, as a machine lost mid-task would.
    if fault is not None and index == 1:
        mark = os.path.join(fault, "shard-1-attempted")
        if not os.path.exists(mark):
            open(mark, "w").close()
            os._exit(17)
    return _diffbot.bench_shard(spec, index, count)


def _say(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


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
    import ray

    if not 1 <= shards <= 100_000:
        raise _diffbot.InputError(f"shards: must lie in 1..=100000, got {shards}")
    # A task takes one CPU and runs its shard on one thread, so N workers run N shards.
    options.setdefault("jobs", 1)
    spec = _api._options(scenarios, planners, seeds, **options)
    # Refuse bad input here, before any task: preparing is cheap next to the runs.
    _diffbot.bench_check(spec)
    if not ray.is_initialized():
        ray.init()
    task = ray.remote(max_retries=retries, retry_exceptions=True, num_cpus=options["jobs"])(
        _run_shard
    )
    started = time.monotonic()
    pending = {
        task.options(name=f"diffbot bench shard {i}/{shards}").remote(spec, i, shards, _fault): i
        for i in range(1, shards + 1)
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
                f"bench shard {index}/{shards} failed after {retries + 1} attempts: {e}"
            ) from e
        if progress is not None:
            progress(
                f"shard {index}/{shards} done ({len(done)}/{shards}, "
                f"{time.monotonic() - started:.1f} s)"
            )
    merged = _api.merge([done[i] for i in sorted(done)])
    if out is not None:
        merged.write(out)
    return merged


def _main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m diffbot.sweep",
        description="A diffbot benchmark as Ray tasks, merged into diffbot bench's files.",
    )
    sub = p.add_subparsers(dest="command", required=True)
    b = sub.add_parser("bench", help="the planner benchmark, sharded")
    b.add_argument("scenarios", nargs="+")
    b.add_argument("--planners", help="comma-separated (default: all)")
    b.add_argument("--seeds", help="A..B inclusive, or one seed")
    b.add_argument("--shards", type=int, default=2)
    b.add_argument("--out", default="out/bench")
    b.add_argument("--budget-ms", type=float, default=50.0)
    b.add_argument("--pairs", type=int)
    b.add_argument("--pair-seed", type=int, default=1)
    b.add_argument("--retries", type=int, default=3)
    b.add_argument("--address", help="a Ray cluster's address (default: RAY_ADDRESS, else a local one)")
    a = p.parse_args(argv)
    seeds = None
    if a.seeds:
        first, _, last = a.seeds.partition("..")
        seeds = range(int(first), int(last or first) + 1)
    import ray

    ray.init(address=a.address) if a.address else ray.init()
    try:
        result = bench(
            a.scenarios,
            a.planners.split(",") if a.planners else None,
            seeds,
            out=a.out,
            shards=a.shards,
            retries=a.retries,
            budget_ms=a.budget_ms,
            pairs=a.pairs,
            pair_seed=a.pair_seed,
        )
    except _diffbot.DiffbotError as e:
        print(f"diffbot: error: {e}", file=sys.stderr)
        return 2
    sys.stdout.write(result.summary)
    return 0


if __name__ == "__main__":
    sys.exit(_main())
