"""diffbot from Python: plan, track, run and benchmark differential-drive robots.

The numbers are the Rust library's, computed with the GIL released; files written from
here are the command line's to the byte for the same inputs and seed.

>>> import diffbot
>>> s = diffbot.Scenario.load("scenarios/seed-1.toml")
>>> result = diffbot.plan(s, planner="lattice", seed=1)
>>> result.path.x[-1], result.report["path_length"]   # doctest: +SKIP
>>> run = diffbot.run(s, seed=1)
>>> run.log.to_pandas().plot(x="t", y="v")            # doctest: +SKIP
"""

from __future__ import annotations

from ._diffbot import (
    VERSION,
    DiffbotError,
    InputError,
    NoPathError,
    OutputError,
    Pose,
    Robot,
    World,
)
from ._results import BenchResult, PlanResult, RunResult, Scenario
from ._tables import Table
from ._api import bench, episodes, merge, navigate, plan, run, track

__version__ = VERSION

__all__ = [
    "VERSION",
    "BenchResult",
    "DiffbotError",
    "InputError",
    "NoPathError",
    "OutputError",
    "PlanResult",
    "Pose",
    "Robot",
    "RunResult",
    "Scenario",
    "Table",
    "World",
    "bench",
    "episodes",
    "merge",
    "navigate",
    "plan",
    "run",
    "track",
]
