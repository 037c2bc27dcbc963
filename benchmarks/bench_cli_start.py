"""Command-line start-up: how soon ``segment``, ``score`` and ``play`` say something, and how
long the first ``learn`` in a fresh process takes, against a bare interpreter in the same run.

Run: ``.venv/bin/python benchmarks/bench_cli_start.py [--repeats 7] [--write]`` (``--write``
replaces the ``bench:cli-start`` section of docs/performance.md).

Each run is a fresh ``python -m baxter_tutor.cli ...`` process (what the ``baxter-tutor``
script runs) on the bundled demonstrations; "first output" is the first byte on stdout or
stderr, "exit" the whole run. The baselines are ``python -c pass`` (the interpreter alone)
and ``python -c "import numpy"`` (the floor of any command that reads a CSV). The import
profile of each command (``python -X importtime``) lists the modules that cost most.
"""

from __future__ import annotations

import os
import re
import selectors
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from baxter_tutor.data import default_demo_paths  # noqa: E402
from benchmarks._report import (  # noqa: E402
    REPO,
    arguments,
    fresh_env,
    machine,
    measured,
    write_section,
)

PY = sys.executable


def first_output(args: list[str]) -> tuple[float, float, int]:
    """Seconds to the first byte on stdout or stderr, seconds to exit, and the exit code."""
    env = dict(fresh_env(), COLUMNS="100")
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [PY, *args], cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    sel = selectors.DefaultSelector()
    assert proc.stdout is not None and proc.stderr is not None
    sel.register(proc.stdout, selectors.EVENT_READ)
    sel.register(proc.stderr, selectors.EVENT_READ)
    first = None
    open_streams = 2
    while open_streams:
        for key, _ in sel.select():
            chunk = os.read(key.fd, 65536)
            if not chunk:
                sel.unregister(key.fileobj)
                open_streams -= 1
            elif first is None:
                first = time.perf_counter() - t0
    code = proc.wait()
    total = time.perf_counter() - t0
    return (first if first is not None else total), total, code


HEAVY = ("sklearn", "scipy.stats", "pandas", "pybullet", "textual", "networkx", "matplotlib")


def import_profile(args: list[str], top: int = 4) -> tuple[str, list[str]]:
    """From one ``-X importtime`` run of the command: the ``top`` modules with the largest
    cumulative import time, and which of :data:`HEAVY` it imports."""
    err = subprocess.run(
        [PY, "-X", "importtime", *args], cwd=REPO, env=fresh_env(), capture_output=True, text=True
    ).stderr
    rows, names = [], set()
    for line in err.splitlines():
        m = re.match(r"import time:\s+(\d+) \|\s+(\d+) \|( *)(\S+)", line)
        if not m:
            continue
        names.add(m.group(4).strip())
        if len(m.group(3)) <= 2:  # top-level imports and their direct children
            rows.append((int(m.group(2)), m.group(4).strip()))
    rows.sort(reverse=True)
    largest = ", ".join(f"{name} {us / 1e3:.0f} ms" for us, name in rows[:top])
    return largest, [h for h in HEAVY if h in names]


def main() -> None:
    ap = arguments(__doc__, 7)
    args = ap.parse_args()
    at_start = machine()
    demos = [str(p) for p in default_demo_paths()]
    cli = ["-m", "baxter_tutor.cli"]
    with tempfile.TemporaryDirectory() as tmp:
        cases = [
            ("`python -c pass` (baseline: the interpreter)", ["-c", "pass"], None),
            ('`python -c "import numpy"` (baseline)', ["-c", "import numpy"], None),
            ("`baxter-tutor --version`", [*cli, "--version"], None),
            ("`baxter-tutor segment demo1.csv`", [*cli, "segment", demos[0]], 0.6),
            ("`baxter-tutor score demo1.csv`", [*cli, "score", demos[0]], 0.6),
            ("`baxter-tutor play demo1.csv`", [*cli, "play", demos[0], "--speed", "50"], 0.6),
            (
                "`baxter-tutor learn demo1..4.csv -o L.csv` (whole run)",
                [*cli, "learn", *demos, "-o", str(Path(tmp) / "L.csv"), "--force"],
                1.0,
            ),
        ]
        for _, argv, _ in cases:  # warm-up: byte code and the OS file cache, as after install
            first_output(argv)
        firsts: dict[str, list[float]] = {name: [] for name, _, _ in cases}
        totals: dict[str, list[float]] = {name: [] for name, _, _ in cases}
        for _ in range(args.repeats):  # interleaved, so load changes hit every case alike
            for name, argv, _ in cases:
                f, t, code = first_output(argv)
                assert code == 0, (name, code)
                firsts[name].append(f)
                totals[name].append(t)
        measured_imports = {name: import_profile(argv) for name, argv, t in cases if t}
        profiles = {name: v[0] for name, v in measured_imports.items()}
        heavy = {name: v[1] for name, v in measured_imports.items()}
    base = statistics.median(firsts[cases[0][0]])
    rows = []
    for name, _, target in cases:
        f, t = statistics.median(firsts[name]), statistics.median(totals[name])
        whole = "whole run" in name
        shown = t if whole else f
        if target is None:
            verdict = ""
        else:
            verdict = f"target < {target} s: {'meets' if shown < target else 'misses'}"
        rows.append(
            f"| {name} | {f:.3f} | {t:.3f} | {shown / base:.1f} | {verdict} | "
            f"{profiles.get(name, '')} |"
        )
        print(rows[-1], flush=True)
    table = (
        "| command | first output, s | exit, s | ratio to `python -c pass` | target | "
        "largest imports (`-X importtime`, one run) |\n|---|---|---|---|---|---|\n"
        + "\n".join(rows)
    )
    text = (
        f"{measured(at_start)} "
        f"Medians of {args.repeats} fresh processes per command, the commands interleaved; "
        "the ratio is of the figure the target is about (first output, or the whole run for "
        "`learn`).\n\n"
        f"{table}\n\n"
        "Every command module is imported only when its command runs (`baxter_tutor/cli/"
        "__init__.py`, `_COMMANDS`), and each imports inside its function what only it "
        "needs. Of "
        + ", ".join(f"`{h}`" for h in HEAVY)
        + ", each command loads (measured in this run): "
        + "; ".join(f"{name}: {', '.join(v) or 'none'}" for name, v in heavy.items())
        + ". The learning's classes follow scikit-learn's estimator conventions without "
        "subclassing its `BaseEstimator`, whose import alone loads scipy.stats and pandas; the "
        "subclasses that do are in `learning/estimators.py`, which no command imports "
        '("First call: imports and BaseEstimator").\n'
    )
    print(text)
    if args.write:
        write_section("cli-start", "Command-line start-up", text)


if __name__ == "__main__":
    main()
