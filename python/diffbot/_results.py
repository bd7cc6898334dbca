"""Scenarios and what planning, driving and benchmarking return."""

from __future__ import annotations

import json
import os
from functools import cached_property
from pathlib import Path
from typing import Any, Mapping, Optional

from . import _diffbot
from ._tables import Table

PathLike = "str | os.PathLike[str]"


class Scenario:
    """A checked scenario: a scenario file, its TOML text or a dict of its tables.

    Errors are ``InputError`` with the command line's message (the file and the field).
    The ``with_*`` methods return a changed copy.
    """

    def __init__(self, native: _diffbot.Scenario):
        self._native = native

    @classmethod
    def load(cls, path: str | os.PathLike[str], sim: Optional[str] = None) -> Scenario:
        """Reads a scenario file; ``sim`` ("kinematic" or "dynamic") forces the backend."""
        return cls(_diffbot.Scenario.load(os.fspath(path), sim))

    @classmethod
    def from_toml(
        cls, text: str, path: str | os.PathLike[str] = "<string>.toml", sim: Optional[str] = None
    ) -> Scenario:
        """A scenario from TOML text, as if read from ``path`` (maps are found beside it)."""
        return cls(_diffbot.Scenario.from_toml(text, os.fspath(path), sim))

    @classmethod
    def from_dict(
        cls,
        tables: Mapping[str, Any],
        path: str | os.PathLike[str] = "<dict>.toml",
        sim: Optional[str] = None,
    ) -> Scenario:
        """A scenario from a dict of its tables, as the TOML file would hold them:
        ``{"name": "hall", "map": {"yaml": "maps/x.yaml"}, "start": {...}, "goal": {...}}``.
        """
        try:
            text = json.dumps(tables, allow_nan=False)
        except ValueError:
            raise _diffbot.InputError(
                f"{os.fspath(path)}: a table holds NaN or an infinity, which no scenario field takes"
            ) from None
        except TypeError as e:
            raise _diffbot.InputError(f"{os.fspath(path)}: not a scenario's tables: {e}") from None
        return cls(_diffbot.Scenario.from_json(text, os.fspath(path), sim))

    name = property(lambda self: self._native.name, doc="Its name.")
    seed = property(lambda self: self._native.seed, doc="The seed it runs with by default.")
    start = property(lambda self: self._native.start, doc="The start Pose.")
    goal = property(lambda self: self._native.goal, doc="The goal Pose.")
    planner = property(lambda self: self._native.planner, doc="Its planner's name.")
    robot = property(lambda self: self._native.robot, doc="The Robot.")
    world = property(lambda self: self._native.world, doc="The World the planners see.")
    navigates = property(lambda self: self._native.navigates, doc="Whether runs navigate.")
    localizes = property(lambda self: self._native.localizes, doc="Whether runs localize.")
    files = property(lambda self: list(self._native.files), doc="The files it was read from.")

    def with_planner(self, planner: str) -> Scenario:
        """Planned with ``planner`` (rrt-seed, rrt, rrt-star, lattice)."""
        return Scenario(self._native.with_planner(planner))

    def with_time_limit(self, seconds: float) -> Scenario:
        return Scenario(self._native.with_time_limit(seconds))

    def with_clearance_weight(self, weight: float) -> Scenario:
        """What clearance is worth to the planners (0: shortest paths)."""
        return Scenario(self._native.with_clearance_weight(weight))

    def with_navigation(self) -> Scenario:
        """Navigated: replanning round what the map lacks (``--navigate``)."""
        return Scenario(self._native.with_navigation())

    def with_localization(self, on: bool) -> Scenario:
        return Scenario(self._native.with_localization(on))

    def with_poses(self, start: _diffbot.Pose, goal: _diffbot.Pose) -> Scenario:
        """Between another start and goal, checked as a file's are."""
        return Scenario(self._native.with_poses(start, goal))

    def pairs(self, n: int, seed: int = 1) -> list[tuple[_diffbot.Pose, _diffbot.Pose]]:
        """``n`` start/goal pairs drawn as Nav2's planner benchmark draws them."""
        from ._api import _whole

        return self._native.pairs(_whole("n", n, least=1), _whole("seed", seed))

    def __repr__(self) -> str:
        return repr(self._native)


def _stem(name: str) -> str:
    """The file stem the command line names a scenario's files by."""
    return _diffbot.file_stem(name)


class PlanResult:
    """A planned path (or one read from a path file) and what planning it took."""

    def __init__(self, native: _diffbot.Planned, scenario: Scenario):
        self._native = native
        self.scenario = scenario

    @cached_property
    def path(self) -> Table:
        """The path file's columns: t, x, y, theta, v, omega (numpy arrays)."""
        return Table(self._native.path_columns())

    @cached_property
    def tree(self) -> Optional[Table]:
        """The planner's tree (one row per node), or None for a path read from a file."""
        text = self._native.tree_csv()
        return None if text is None else Table.from_csv(text)

    @cached_property
    def report(self) -> Optional[dict]:
        """The plan report (``diffbot plan --report``): lengths, iterations, clearance."""
        text = self._native.report_json()
        return None if text is None else json.loads(text)

    @property
    def stats(self) -> Optional[dict]:
        """The same as ``report``: the planner's statistics."""
        return self.report

    seed = property(lambda self: self._native.seed, doc="The planner's seed.")
    planning_time_s = property(
        lambda self: self._native.planning_time_s, doc="Wall time of the planner call (s)."
    )
    length = property(lambda self: self._native.length, doc="Path length (m).")
    duration = property(lambda self: self._native.duration, doc="Path duration (s).")
    notes = property(lambda self: self._native.notes(), doc="What the planner could not honour.")

    def path_csv(self) -> str:
        """The path file's text, as ``diffbot plan -o`` writes it."""
        return self._native.path_csv()

    def write(self, path=None, tree=None, report=None) -> None:
        """Writes the path file, and the tree and the report when named, together."""
        files = [(path, self._native.path_csv()), (tree, self._native.tree_csv())]
        files.append((report, self._native.report_json()))
        _write(files, self.scenario)


class RunResult:
    """A drive: the track log as columns, the summary as a dict, and the plan it drove."""

    def __init__(self, native: _diffbot.Driven, scenario: Scenario, plan: Optional[PlanResult]):
        self._native = native
        self.scenario = scenario
        self.plan = plan

    @cached_property
    def log(self) -> Table:
        """The track log's columns (``diffbot track -o``): t, the true pose, odometry..."""
        return Table(self._native.track_columns())

    @cached_property
    def summary(self) -> dict:
        """The run summary (``--summary``): reached, errors, clearance, navigation."""
        return json.loads(self._native.summary_json())

    def to_dataframe(self):
        """The track log as a pandas DataFrame."""
        return self.log.to_pandas()

    succeeded = property(
        lambda self: self._native.succeeded, doc="Goal reached without contact (exit code 0)."
    )
    reached = property(lambda self: self.summary["reached"], doc="Goal reached.")
    collided = property(lambda self: self.summary["collided"], doc="Touched an obstacle.")

    def track_csv(self) -> str:
        return self._native.track_csv()

    def write(self, out=None, *, track=None, summary=None) -> None:
        """Writes the run's files together. With ``out``, a folder: what ``diffbot run``
        writes there but the figures (NAME.path.csv, .tree.csv, .plan.json, .track.csv,
        .summary.json and, when it localized, .localization.csv); else ``track`` and
        ``summary`` as ``diffbot track -o TRACK --summary SUMMARY`` does.
        """
        files = [(track, self._native.track_csv()), (summary, self._native.summary_json())]
        if out is not None:
            _folder(out)
            at = lambda ext: Path(out) / f"{_stem(self.scenario.name)}.{ext}"
            files = [(at("track.csv"), files[0][1]), (at("summary.json"), files[1][1])]
            files.append((at("localization.csv"), self._native.localization_csv()))
            if self.plan is not None:
                p = self.plan._native
                files += [(at("path.csv"), p.path_csv()), (at("tree.csv"), p.tree_csv())]
                files.append((at("plan.json"), p.report_json()))
        _write(files, self.scenario)


class BenchResult:
    """A benchmark's files by name (``bench-runs.csv``, ``bench.md``, the OMPL logs and
    figures; or ``episodes.csv``, ``episodes.md`` and ``episodes-timing.csv``), with the
    runs as columns and the summary table as text."""

    def __init__(self, files: list[tuple[str, bytes]], inputs: list[str]):
        self.files = dict(files)
        self._inputs = inputs

    @cached_property
    def runs(self) -> Table:
        """One row per run (``bench-runs.csv``) or per episode (``episodes.csv``)."""
        name = "bench-runs.csv" if "bench-runs.csv" in self.files else "episodes.csv"
        return Table.from_csv(self.files[name].decode())

    @property
    def summary(self) -> str:
        """The table (``bench.md`` or ``episodes.md``)."""
        name = "bench.md" if "bench.md" in self.files else "episodes.md"
        return self.files[name].decode()

    def write(self, out) -> None:
        """Writes every file into folder ``out``, together or not at all."""
        _folder(out)
        files = [(Path(out) / name, data) for name, data in self.files.items()]
        _diffbot.write_files([(os.fspath(f), d) for f, d in files], self._inputs)


def _folder(out) -> None:
    """Makes the output folder `out`, or says why not as an OutputError."""
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        raise _diffbot.OutputError(f"{os.fspath(out)}: cannot make the output folder: {e.strerror or e}") from None


def _write(files, scenario: Scenario) -> None:
    """Writes the named files (a None name or text is skipped) together; no output may
    replace one of the scenario's files."""
    chosen = []
    for dest, text in files:
        if dest is not None and text is not None:
            data = text.encode() if isinstance(text, str) else text
            chosen.append((os.fspath(dest), data))
    _diffbot.write_files(chosen, [os.fspath(f) for f in scenario.files])
