"""Reading SDK CSV files: a 10^6-row recording against the numpy-only reader, in one run.

Run: ``.venv/bin/python benchmarks/bench_csv.py [--repeats 5] [--write]`` (``--write``
replaces the ``bench:csv`` section of docs/performance.md).

The file is the one ``tests/test_sdk_csv.py`` reads: 10^6 rows at 100 Hz with the
recorder's 12 significant digits (230 MB). Measured, each as the median of ``--repeats``:

- ``read_sdk_csv`` warm (the compiled parser already loaded in the process);
- ``read_sdk_csv`` in a fresh process (interpreter start, imports and loading the compiled
  parser's cache included: what one ``baxter-tutor`` command pays);
- the baseline in the same run: the reader this one replaced (commit 9e9e700, numpy's C
  ``loadtxt`` on the whole body), and ``np.loadtxt`` / ``np.fromstring`` alone, the fastest a
  numpy-only reader can be;
- locating a bad cell three lines before the end (the error names line 999,999);
- the same rows written by us at full precision (``repr``, 17 digits, half the numbers then
  leave Clinger's fast path for ``float()``);
- the nine real recordings, when ``/work/shared/data/real-baxter`` is there.
"""

from __future__ import annotations

import io
import statistics
import subprocess
import sys
import tempfile
import time
import types
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from baxter_tutor.common.errors import TrajectoryFileError  # noqa: E402
from baxter_tutor.robot.joints import LOWER, UPPER  # noqa: E402
from baxter_tutor.robot.sdk_csv import SDK_HEADER, read_sdk_csv, read_sdk_csv_text  # noqa: E402
from benchmarks._report import (  # noqa: E402
    REPO,
    arguments,
    fresh_env,
    machine,
    measured,
    median_time,
    write_section,
)

REAL = Path("/work/shared/data/real-baxter")
BASELINE_COMMIT = "9e9e700"
N = 10**6


def million_body(digits: str) -> list[str]:
    """The test's 10^6 rows; ``digits`` is a format such as ``.12g`` or ``r`` (repr)."""
    rng = np.random.default_rng(0)
    q = rng.uniform(np.tile(LOWER, 2) + 0.01, np.tile(UPPER, 2) - 0.01, (97, 14)).tolist()

    def f(x: float) -> str:
        return repr(x) if digits == "r" else format(x, digits)

    rests = [",".join(f(x) for x in r[:7]) + ",100.0," + ",".join(f(x) for x in r[7:]) for r in q]
    times = (0.413201 + np.arange(N) * 0.01).tolist()
    return [f"{t:f},{rests[i % 97]},0.0" for i, t in enumerate(times)]


def baseline_reader() -> types.ModuleType | None:
    """The reader as it was before the compiled parser (from git), or None without git."""
    try:
        src = subprocess.run(
            ["git", "show", f"{BASELINE_COMMIT}:baxter_tutor/robot/sdk_csv.py"],
            cwd=REPO,
            capture_output=True,
            text=True,
            check=True,
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    mod = types.ModuleType("baseline_sdk_csv")
    exec(compile(src, f"{BASELINE_COMMIT}:sdk_csv.py", "exec"), mod.__dict__)  # noqa: S102
    return mod


FRESH = (
    "import sys, time\n"
    "t0 = time.perf_counter()\n"
    "from baxter_tutor.robot.sdk_csv import read_sdk_csv\n"
    "read_sdk_csv(sys.argv[1])\n"
    "print(time.perf_counter() - t0)\n"
)


def fresh_process(path: Path, repeats: int) -> tuple[float, float]:
    """Median wall time of a whole fresh process reading ``path``, and of the read inside it."""
    walls, inner = [], []
    for k in range(repeats + 1):  # the first run writes the byte code, as an install does
        t0 = time.perf_counter()
        out = subprocess.run(
            [sys.executable, "-c", FRESH, str(path)],
            cwd=REPO,
            env=fresh_env(),
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        if k:
            walls.append(time.perf_counter() - t0)
            inner.append(float(out.strip()))
    return statistics.median(walls), statistics.median(inner)


def baselines(path: Path, repeats: int) -> tuple[float | None, float, float]:
    """Median times of the previous reader, ``np.loadtxt`` and ``np.fromstring`` on ``path``."""
    old = baseline_reader()
    t_old = None
    if old is not None:
        t_old, _ = median_time(lambda: old.read_sdk_csv(path), repeats)
        print(f"baseline reader {t_old:.3f} s", flush=True)
    raw = path.read_bytes()
    text_body = raw[raw.index(b"\n") + 1 :].decode()
    del raw
    t_loadtxt, _ = median_time(
        lambda: np.loadtxt(io.StringIO(text_body), delimiter=",", comments=None), repeats
    )
    print(f"np.loadtxt {t_loadtxt:.3f} s", flush=True)
    flat = text_body.replace("\n", ",")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        t_fromstring, _ = median_time(lambda: np.fromstring(flat, sep=","), repeats)
    print(f"np.fromstring {t_fromstring:.3f} s", flush=True)
    return t_old, t_loadtxt, t_fromstring


def locate_bad_cell(body: list[str], repeats: int) -> float:
    """Median time to read a 10^6-row text whose bad cell is 3 lines from the end."""
    bad = list(body)
    bad[-3] = bad[-3].replace(",100.0,", ",1OO.0,")
    bad_text = (SDK_HEADER + "\n" + "\n".join(bad) + "\n").encode()
    del bad

    def locate() -> None:
        try:
            read_sdk_csv_text(bad_text, "bad.csv")
        except TrajectoryFileError as err:
            assert err.line == N - 1, err
        else:
            raise AssertionError("the bad cell was not found")

    t, _ = median_time(locate, repeats)
    print(f"bad cell located {t:.3f} s", flush=True)
    return t


def main() -> None:
    ap = arguments(__doc__, 5)
    args = ap.parse_args()
    r = args.repeats
    at_start = machine()
    rows: list[tuple[str, str, str]] = []

    with tempfile.TemporaryDirectory() as tmp:
        body = million_body(".12g")
        path = Path(tmp) / "million.csv"
        path.write_text(SDK_HEADER + "\n" + "\n".join(body) + "\n")
        size_mb = path.stat().st_size / 1e6
        read_sdk_csv(path)  # load the compiled parser (and compile it if this is the first run)
        ours, _ = median_time(lambda: read_sdk_csv(path), r)
        print(f"ours warm {ours:.3f} s", flush=True)
        fresh_wall, fresh_read = fresh_process(path, r)
        print(f"fresh process {fresh_wall:.3f} s (read {fresh_read:.3f} s)", flush=True)

        t_old, t_loadtxt, t_fromstring = baselines(path, max(1, r // 2))
        t_locate = locate_bad_cell(body, r)
        del body

        full = million_body("r")
        full_path = Path(tmp) / "million_repr.csv"
        full_path.write_text(SDK_HEADER + "\n" + "\n".join(full) + "\n")
        full_mb = full_path.stat().st_size / 1e6
        del full
        t_full, _ = median_time(lambda: read_sdk_csv(full_path), r)
        print(f"full precision {t_full:.3f} s", flush=True)

    base = f"{t_old:.2f} s" if t_old is not None else "n/a"
    ratio = f"ours {t_old / ours:.1f}x faster" if t_old is not None else ""
    rows += [
        (f"`read_sdk_csv`, 10^6 rows ({size_mb:.0f} MB), warm", f"{ours:.3f} s", "target < 1 s"),
        (
            "the same, in a fresh process (start, imports, parser cache load)",
            f"{fresh_wall:.3f} s",
            f"of which the import and read {fresh_read:.3f} s",
        ),
        (f"baseline: the reader of {BASELINE_COMMIT} (loadtxt)", base, ratio),
        ("`np.loadtxt` on the body alone", f"{t_loadtxt:.3f} s", f"{t_loadtxt / ours:.1f}x ours"),
        (
            "`np.fromstring(sep=',')` on the body alone",
            f"{t_fromstring:.3f} s",
            f"{t_fromstring / ours:.1f}x ours",
        ),
        ("a bad cell 3 lines from the end located (line 999,999)", f"{t_locate:.3f} s", ""),
        (
            f"10^6 rows at full precision (`repr`, {full_mb:.0f} MB)",
            f"{t_full:.3f} s",
            "17-digit numbers leave the fast path for float()",
        ),
    ]
    if REAL.is_dir():
        real = sorted(REAL.glob("*.csv"))
        t_real, _ = median_time(lambda: [read_sdk_csv(p) for p in real], r)
        rows.append((f"the {len(real)} real recordings, all", f"{t_real * 1e3:.1f} ms", ""))

    table = "| measure | median | note |\n|---|---|---|\n" + "".join(
        f"| {a} | {b} | {c} |\n" for a, b, c in rows
    )
    text = (
        f"{measured(at_start)} "
        f"Medians of {r} runs (the baselines of {max(1, r // 2)}).\n\n{table}\n"
        "Converting the numbers, not reading the bytes, is the cost: numpy's readers call a "
        "correctly rounded `strtod` per number. The reader parses large files with a "
        "compiled one-pass parser (`baxter_tutor/robot/_csv_jit.py`, numba) that builds each "
        "number from its digits and one exact multiplication or division by a power of ten "
        "(bit for bit what `float()` gives, for up to 15 significant digits), on two threads "
        "when the file is large. A fresh process pays for loading numba and the parser's "
        "cache, so files under 64 MB go through `loadtxt` unless the parser is already "
        "loaded.\n"
    )
    print(text)
    if args.write:
        write_section("csv", "Reading SDK CSV files", text)


if __name__ == "__main__":
    main()
