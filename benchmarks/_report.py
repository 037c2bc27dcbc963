"""What every benchmark script of this folder shares: the machine's state and its doc section.

Each script owns one section of ``docs/performance.md``, between ``<!-- bench:NAME -->`` and
``<!-- /bench:NAME -->`` under its own heading, and rewrites only that; the rest of the file
(other scripts' sections) is kept byte for byte. Every figure in a section comes from the run
that wrote it, so the machine's load is written beside it: the machine is shared.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
PERF = REPO / "docs" / "performance.md"


def load() -> float:
    """The 1-minute load average (0 where the platform has none)."""
    try:
        return os.getloadavg()[0]
    except OSError:
        return 0.0


def machine() -> str:
    """One line describing where and under what load a figure was measured."""
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return (
        f"Python {platform.python_version()}, {platform.machine()}, {cpus} cores, "
        f"1-min load average {load():.1f} from other work on the machine, "
        f"{time.strftime('%Y-%m-%d')}"
    )


def median_time(fn: Callable[[], object], repeats: int) -> tuple[float, list[float]]:
    """Median and all wall times (s) of ``repeats`` calls of ``fn``."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times


def fresh_env() -> dict[str, str]:
    """The environment of a fresh-process measurement: this checkout first on the path, and
    byte code cached as an installed package has it (``PYTHONDONTWRITEBYTECODE`` dropped, so
    a first warm-up run writes the ``.pyc`` files the measured runs then load)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPATH"] = str(REPO)
    return env


def command() -> str:
    """The command line that ran this script, as a reader would type it."""
    script = Path(sys.argv[0]).resolve()
    try:
        shown = script.relative_to(REPO)
    except ValueError:
        shown = script
    return " ".join([".venv/bin/python", str(shown), *sys.argv[1:]])


def arguments(doc: str | None, repeats: int) -> argparse.ArgumentParser:
    """The options every script has: ``--repeats`` and ``--write`` (its doc section)."""
    ap = argparse.ArgumentParser(description=(doc or "").splitlines()[0])
    ap.add_argument("--repeats", type=int, default=repeats)
    ap.add_argument("--write", action="store_true", help="update docs/performance.md")
    return ap


def measured(at_start: str) -> str:
    """The opening of a section: the command and the machine at the start and at the end."""
    return f"Measured with `{command()}` ({at_start} at the start; {machine()} at the end)."


def write_section(name: str, heading: str, body: str, doc: Path = PERF) -> None:
    """Replace the ``bench:name`` section of ``doc`` with ``body``.

    Without the markers, a section under ``## heading`` written before they existed is
    replaced up to the next ``## `` heading; with neither, the section is appended."""
    start, end = f"<!-- bench:{name} -->", f"<!-- /bench:{name} -->"
    block = f"{start}\n{body.strip()}\n{end}"
    text = doc.read_text() if doc.exists() else "# Performance\n"
    old = re.compile(rf"^## {re.escape(heading)}\n.*?(?=^## |\Z)", re.S | re.M)
    if start in text:
        text = re.sub(re.escape(start) + ".*?" + re.escape(end), lambda _: block, text, flags=re.S)
    elif old.search(text):
        text = old.sub(lambda _: f"## {heading}\n\n{block}\n\n", text, count=1)
    else:
        text = text.rstrip("\n") + f"\n\n## {heading}\n\n{block}\n"
    doc.write_text(text.rstrip("\n") + "\n")
