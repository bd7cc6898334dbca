"""Shared fixtures: the repository, the command line to compare with, and a way to tell
two benchmarks' files apart only where they are not wall times."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `diffbot` binary the package is compared with: DIFFBOT_BIN, else the one
    cargo built in this checkout. A comparison test without it fails: it must not pass
    by skipping."""
    named = os.environ.get("DIFFBOT_BIN")
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    for candidate in [named] if named else [target / "debug/diffbot", target / "release/diffbot"]:
        if candidate and Path(candidate).is_file():
            return Path(candidate)
    pytest.fail("no diffbot binary: build it (cargo build -p cli) or set DIFFBOT_BIN")


def run_cli(cli: Path, *args, cwd=ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([str(cli), *map(str, args)], cwd=cwd, capture_output=True, text=True)


def timeless(name: str, data: bytes) -> list[str]:
    """A benchmark file's lines with its wall times (and the date, host and memory)
    taken out, so two runs of the same benchmark compare equal."""
    if not name.endswith((".csv", ".md", ".log")):
        return [data.hex()]
    text = data.decode()
    if name.endswith(".csv"):
        lines = text.splitlines()
        header = lines[0].split(",")
        keep = [i for i, h in enumerate(header) if not h.endswith("_ms")]
        return [",".join(l.split(",")[i] for i in keep) for l in lines]
    if name.endswith(".md"):
        return [l for l in text.splitlines() if " ms" not in l and "memory" not in l and "runs in" not in l]
    if name.endswith(".log"):
        out, props = [], []
        for line in text.splitlines():
            if line.startswith(("Starting at", "Running on")) or "seconds spent" in line:
                continue
            if line.endswith(" REAL") or line.endswith(" BOOLEAN") or line.endswith(" INTEGER"):
                props.append(line)
            if line.endswith("properties for each run"):
                props = []
            if ";" in line and props:
                cells = [c.strip() for c in line.split(";")]
                line = "; ".join(c for c, p in zip(cells, props) if "time" not in p)
            out.append(line)
        return out
    return [data.hex()]
