"""The functions: plan, track, run, navigate, bench and merge."""

from __future__ import annotations

import json
import math
import os
import threading
from typing import Iterable, Optional, Sequence, Union

from . import _diffbot
from ._results import BenchResult, PlanResult, RunResult, Scenario, _folder

ScenarioLike = Union[Scenario, str, "os.PathLike[str]"]


def _scenario(s: ScenarioLike) -> Scenario:
    return s if isinstance(s, Scenario) else Scenario.load(s)


def _whole(name: str, value, *, least: int = 0):
    """`value` if it is None or a whole number ≥ `least`, else InputError naming `name`
    (as a flag's parser would refuse it, rather than an OverflowError from the binding)."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < least:
        raise _diffbot.InputError(f"{name}: must be a whole number of at least {least}, got {value!r}")
    if value >= 2**64:
        raise _diffbot.InputError(f"{name}: must be below 2^64, got {value}")
    return value


def _finite(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _shard(shard):
    if shard is None:
        return None
    try:
        index, count = shard
    except (TypeError, ValueError):
        raise _diffbot.InputError(f"shard: must be (i, n), got {shard!r}") from None
    return _whole("shard", index, least=1), _whole("shard", count, least=1)


def plan(
    scenario: ScenarioLike,
    planner: Optional[str] = None,
    seed: Optional[int] = None,
    time_limit: Optional[float] = None,
    clearance_weight: Optional[float] = None,
) -> PlanResult:
    """Plans ``scenario`` as ``diffbot plan`` does: with its planner or ``planner``, its
    seed or ``seed``. Raises ``NoPathError`` when no path was found (exit code 1) and
    ``InputError`` for bad input (exit code 2)."""
    s = _scenario(scenario)
    native = _diffbot.plan(s._native, planner, _whole("seed", seed), time_limit, clearance_weight)
    return PlanResult(native, s)


def track(
    scenario: ScenarioLike,
    path: Union[PlanResult, str, "os.PathLike[str]"],
    seed: Optional[int] = None,
) -> RunResult:
    """Drives ``path`` (a PlanResult, or a path file, checked as ``diffbot track`` checks
    it) in the scenario's simulator with ``seed`` (the scenario's when None)."""
    s = _scenario(scenario)
    if not isinstance(path, PlanResult):
        path = PlanResult(_diffbot.read_path(s._native, os.fspath(path)), s)
    return RunResult(_diffbot.drive(s._native, path._native, _whole("seed", seed)), s, None)


def run(
    scenario: ScenarioLike,
    seed: Optional[int] = None,
    planner: Optional[str] = None,
    time_limit: Optional[float] = None,
    clearance_weight: Optional[float] = None,
) -> RunResult:
    """Plans, then drives (``diffbot run``) with one seed for both, as the command does."""
    s = _scenario(scenario)
    if planner is not None:
        s = s.with_planner(planner)
    planned = plan(s, None, seed, time_limit, clearance_weight)
    driven = _diffbot.drive(planned.scenario._native, planned._native, planned.seed)
    return RunResult(driven, planned.scenario, planned)


def navigate(scenario: ScenarioLike, seed: Optional[int] = None, **options) -> RunResult:
    """``run`` with the navigator replanning round what the map lacks (``--navigate``)."""
    return run(_scenario(scenario).with_navigation(), seed, **options)


def _options(
    scenarios: Sequence[Union[str, "os.PathLike[str]"]],
    planners: Optional[Sequence[str]],
    seeds: Optional[Union[range, Sequence[int], int]],
    **fields,
) -> str:
    if isinstance(scenarios, (str, os.PathLike)):
        scenarios = [scenarios]
    if not scenarios:
        raise _diffbot.InputError("bench: scenarios: at least one scenario file is needed")
    if planners is not None and (isinstance(planners, str) or not planners):
        raise _diffbot.InputError("bench: planners: a non-empty list of planner names is needed")
    spec = {"scenarios": [os.fspath(f) for f in scenarios], "planners": planners}
    if isinstance(seeds, int):
        seeds = [_whole("seeds", seeds), seeds]
    elif isinstance(seeds, range):
        if seeds.step != 1 or len(seeds) == 0:
            raise _diffbot.InputError("bench: seeds: a range of consecutive seeds is needed")
        seeds = [seeds.start, seeds.stop - 1]
    elif seeds is not None:
        seeds = list(seeds)
        if not seeds or not all(isinstance(x, int) for x in seeds) or seeds != list(range(seeds[0], seeds[-1] + 1)):
            raise _diffbot.InputError("bench: seeds: consecutive seeds, as range(a, b), are needed")
        seeds = [seeds[0], seeds[-1]]
    if seeds is not None:
        seeds = [_whole("seeds", x) for x in seeds]
    spec["seeds"] = seeds
    for name in ("jobs", "pairs", "pair_seed"):
        _whole(name, fields.get(name))
    for name in ("budget_ms", "time_limit", "clearance_weight"):
        value = fields.get(name)
        if value is not None and not _finite(value):
            raise _diffbot.InputError(f"bench: {name}: must be a finite number, got {value!r}")
    spec.update(fields)
    return json.dumps(spec)


def bench(
    scenarios: Sequence[Union[str, "os.PathLike[str]"]],
    planners: Optional[Sequence[str]] = None,
    seeds: Optional[Union[range, Sequence[int], int]] = None,
    *,
    budget_ms: float = 50.0,
    jobs: Optional[int] = None,
    time_limit: Optional[float] = None,
    clearance_weight: Optional[float] = None,
    pairs: Optional[int] = None,
    pair_seed: int = 1,
    shard: Optional[tuple[int, int]] = None,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
) -> Union[BenchResult, bytes]:
    """The planner benchmark (``diffbot bench``): every planner on every scenario file
    and seed (``range(1, 101)`` by default). Returns a BenchResult, written into ``out``
    when given. With ``shard=(i, n)`` it runs shard i (1-based) of n only
    (``--shard i/n``) and returns the shard file's bytes (written into ``out`` as
    bench-shard-i-of-n.json when given); ``merge`` joins the n of them."""
    spec = _options(
        scenarios,
        planners,
        seeds,
        budget_ms=budget_ms,
        jobs=jobs,
        time_limit=time_limit,
        clearance_weight=clearance_weight,
        pairs=pairs,
        pair_seed=pair_seed,
    )
    return _whole_or_shard(_diffbot.bench_files, _diffbot.bench_shard, spec, _shard(shard), out)


def episodes(
    scenarios: Sequence[Union[str, "os.PathLike[str]"]],
    count: int = 500,
    walkers: int = 0,
    *,
    jobs: Optional[int] = None,
    sim: Optional[str] = None,
    shard: Optional[tuple[int, int]] = None,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
) -> Union[BenchResult, bytes]:
    """The navigation benchmark (``diffbot episodes``): ``count`` seeded episodes per
    scenario with obstacles the map lacks and ``walkers`` people crossing. Returns its
    files (``episodes.csv``, ``episodes.md``, ``episodes-timing.csv``), written into
    ``out`` when given; with ``shard=(i, n)`` the shard file's bytes (``--shard i/n``)."""
    spec = _episodes_spec(scenarios, count, walkers, jobs, sim)
    return _whole_or_shard(_diffbot.episodes_files, _diffbot.episodes_shard, spec, _shard(shard), out)


def _interruptible(call, *args):
    """`call(*args, cancel=...)` on a thread of its own, so that Ctrl-C (KeyboardInterrupt)
    reaches this thread at once; it then sets the run's cancel flag, waits the little the
    runs under way take to end, and raises KeyboardInterrupt. Nothing is written."""
    cancel = _diffbot.Cancel()
    outcome: dict = {}

    def work():
        try:
            outcome["value"] = call(*args, cancel=cancel)
        except BaseException as e:  # handed to the caller's thread
            outcome["error"] = e

    worker = threading.Thread(target=work, name="diffbot", daemon=True)
    worker.start()
    try:
        while worker.is_alive():
            worker.join(0.1)
    except KeyboardInterrupt:
        cancel.set()
        worker.join()
        raise
    if "error" in outcome:
        raise outcome["error"]
    return outcome["value"]


def _whole_or_shard(whole, one_shard, spec: str, shard, out) -> Union[BenchResult, bytes]:
    """The whole run's files (written into `out`), or one shard's bytes (written there as
    its shard file)."""
    if shard is not None:
        index, count = shard
        name, data = _interruptible(one_shard, spec, index, count)
        if out is not None:
            _folder(out)
            _diffbot.write_files([(os.path.join(os.fspath(out), name), data)], [])
        return data
    files, inputs = _interruptible(whole, spec)
    result = BenchResult(files, inputs)
    if out is not None:
        result.write(out)
    return result


def _episodes_spec(scenarios, count, walkers, jobs, sim) -> str:
    if isinstance(scenarios, (str, os.PathLike)):
        scenarios = [scenarios]
    files = [os.fspath(f) for f in scenarios]
    if not files:
        raise _diffbot.InputError("episodes: scenarios: at least one scenario file is needed")
    counts = {"count": _whole("count", count), "walkers": _whole("walkers", walkers), "jobs": _whole("jobs", jobs)}
    return json.dumps({"scenarios": files, **counts, "sim": sim})


def merge(
    shards: Iterable[Union[str, "os.PathLike[str]", tuple[str, bytes]]],
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
) -> BenchResult:
    """Merges the shard files of one benchmark or one episodes run (paths, or
    (name, bytes) pairs) into the unsharded files (``diffbot merge``), written into
    ``out`` when given."""
    if isinstance(shards, (str, bytes, os.PathLike)):
        raise _diffbot.InputError("merge: shards: a list of shard files is needed, not one name")
    loaded = []
    for s in shards:
        if isinstance(s, tuple):
            loaded.append((os.fspath(s[0]), bytes(s[1])))
            continue
        try:
            with open(s, "rb") as f:
                loaded.append((os.fspath(s), f.read(1 << 30)))
        except OSError as e:
            raise _diffbot.InputError(f"{os.fspath(s)}: {e.strerror or e}") from None
    if not loaded:
        raise _diffbot.InputError("merge: no shard files given")
    try:
        kind = json.loads(loaded[0][1]).get("format")
    except (ValueError, AttributeError):
        kind = None
    join = _diffbot.episodes_merge if kind == "diffbot-episodes-shard" else _diffbot.bench_merge
    files, inputs = join(loaded)
    inputs = list(inputs) + [name for name, _ in loaded if os.path.exists(name)]
    result = BenchResult(files, inputs)
    if out is not None:
        result.write(out)
    return result
