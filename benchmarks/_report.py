"""What every benchmark script of this folder shares: the machine's state and its doc section.

Each script owns one section of ``docs/performance.md``, between ``<!-- bench:NAME -->`` and
``<!-- /bench:NAME -->`` under its own heading, and rewrites only that; the rest of the file
(other scripts' sections) is kept byte for byte. Every figure in a section comes from the run
that wrote it, so the machine's load is written beside it: the machine is shared.
"""

from __future__ import annotations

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


def command() -> str:
    """The command line that ran this script, as a reader would type it."""
    script = Path(sys.argv[0]).resolve()
    try:
        shown = script.relative_to(REPO)
    except ValueError:
        shown = script
    return " ".join([".venv/bin/python", str(shown), *sys.argv[1:]])


def write_section(name: str, heading: str, body: str, doc: Path = PERF) -> None:
    """Replace the ``bench:name`` section of ``doc`` with ``body`` (append it if absent)."""
    start, end = f"<!-- bench:{name} -->", f"<!-- /bench:{name} -->"
    block = f"{start}\n{body.strip()}\n{end}"
    text = doc.read_text() if doc.exists() else "# Performance\n"
    if start in text:
        text = re.sub(re.escape(start) + ".*?" + re.escape(end), lambda _: block, text, flags=re.S)
    else:
        text = text.rstrip("\n") + f"\n\n## {heading}\n\n{block}\n"
    doc.write_text(text)
