"""Wall time of a whole expert session: ``baxter-tutor expert < tests/golden/expert_full.in``.

The issue's target: the bundled session (learn from the 4 bundled demonstrations, ask about
every segment, record the re-demonstrations, save everything with fsync) in under 5 s on this
machine. Each run is a fresh process in a fresh sessions folder, timed from spawn to exit:

- ``expert < transcript`` with the PyBullet simulator (the default), and with ``--no-sim``;
- ``resume NAME`` of a session stopped half-way (reopen, replay the journal, finish);
- in-process figures: learning (``ExpertSession.create``) and the mean cost of one input
  (journal append + fsync, state update, atomic rewrites of the derived files).

``python benchmarks/bench_expert.py [--runs 5] [--write]``; ``--write`` replaces the "Expert
session" section of docs/performance.md.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import date
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TRANSCRIPT = REPO / "tests" / "golden" / "expert_full.in"
CLI = str(Path(sys.executable).with_name("baxter-tutor"))
DOC = REPO / "docs" / "performance.md"
SECTION_RE = re.compile(r"^## Expert session\n.*?(?=^## |\Z)", re.S | re.M)
TARGET = 5.0


def _timed(cmd: list[str], root: Path, stdin_path: Path | None) -> float:
    env = dict(os.environ, BAXTER_TUTOR_SESSIONS=str(root))
    stdin = open(stdin_path, "rb") if stdin_path is not None else subprocess.DEVNULL  # noqa: SIM115
    try:
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, stdin=stdin, capture_output=True, env=env, timeout=300)
        wall = time.perf_counter() - t0
    finally:
        if stdin_path is not None:
            stdin.close()  # type: ignore[union-attr]
    if proc.returncode not in (0, 3):
        raise SystemExit(f"{cmd} failed ({proc.returncode}): {proc.stderr.decode()}")
    return wall


def bench_processes(runs: int) -> dict[str, list[float]]:
    out: dict[str, list[float]] = {"sim": [], "nosim": [], "resume": []}
    from baxter_tutor.transcript.runner import read_items

    lines = TRANSCRIPT.read_bytes().splitlines(keepends=True)
    items = list(read_items(lines))
    cut = items[len(items) // 2].end_line  # after a whole input, never inside a script block
    half = TRANSCRIPT.with_name(".bench_half.in")
    half.write_bytes(b"".join(lines[:cut]))
    try:
        for _ in range(runs):
            with tempfile.TemporaryDirectory() as tmp:
                root = Path(tmp)
                out["sim"].append(_timed([CLI, "expert"], root / "a", TRANSCRIPT))
                out["nosim"].append(_timed([CLI, "expert", "--no-sim"], root / "b", TRANSCRIPT))
                _timed([CLI, "expert", "--session", "h"], root / "c", half)
                rest = TRANSCRIPT.with_name(".bench_rest.in")
                rest.write_bytes(b"".join(lines[cut:]))
                try:
                    out["resume"].append(_timed([CLI, "resume", "h"], root / "c", rest))
                finally:
                    rest.unlink()
    finally:
        half.unlink()
    return out


def bench_in_process() -> dict[str, float]:
    """Learning once, then the per-input cost of the bundled transcript (no simulator)."""
    import io

    from baxter_tutor.session.expert import ExpertSession
    from baxter_tutor.transcript import runner as transcript

    with tempfile.TemporaryDirectory() as tmp:
        ExpertSession.create("warm", None, root=tmp).close()  # imports, first-use costs
        t0 = time.perf_counter()
        ExpertSession.create("s", None, root=tmp).close()
        learn = time.perf_counter() - t0
        items = list(transcript.read_items(TRANSCRIPT.read_bytes().splitlines(True)))
        n_demo = sum(1 for it in items if it.kind != "answer")
        t0 = time.perf_counter()
        code = transcript.run(
            TRANSCRIPT.read_bytes().splitlines(True),
            name="s",
            resume=True,
            root=tmp,
            out=io.StringIO(),
            err=io.StringIO(),
            sim=False,
        )
        dialogue = time.perf_counter() - t0
        assert code == 0
        shutil.rmtree(Path(tmp) / "s")
    return {
        "learn": learn,
        "dialogue": dialogue,
        "inputs": float(len(items)),
        "demos": n_demo,
        "fsync_ms": fsync_ms(),
    }


FSYNCS = 50


def fsync_ms(n: int = FSYNCS) -> float:
    """Median milliseconds of one fsync of a freshly written 4 KB file, on the sessions' disk."""
    times = []
    with tempfile.TemporaryDirectory(dir=REPO) as tmp:
        path = Path(tmp) / "probe"
        with open(path, "wb") as fh:
            for _ in range(n):
                fh.write(os.urandom(4096))
                fh.flush()
                t0 = time.perf_counter()
                os.fsync(fh.fileno())
                times.append(time.perf_counter() - t0)
    return 1000 * statistics.median(times)


def _row(name: str, xs: list[float], note: str = "") -> str:
    return (
        f"| {name} | {len(xs)} | {statistics.median(xs):.2f} | {min(xs):.2f} | {max(xs):.2f} "
        f"| {note} |"
    )


def report(proc: dict[str, list[float]], inproc: dict[str, float]) -> str:
    med = statistics.median(proc["sim"])
    verdict = "meets" if med < TARGET else "MISSES"
    n = int(inproc["inputs"])
    lines = [
        f"`python benchmarks/bench_expert.py` ({date.today().isoformat()}; Python "
        f"{platform.python_version()}, {platform.machine()}, {os.cpu_count()} cores). Each run "
        "is a fresh `baxter-tutor` process in an empty sessions folder, timed from spawn to "
        f"exit; the transcript is `tests/golden/expert_full.in` ({n} inputs, of which "
        f"{int(inproc['demos'])} inline-script re-demonstrations), on the 4 bundled "
        "demonstrations.",
        "",
        "| run | runs | median s | min s | max s | note |",
        "|---|---|---|---|---|---|",
        _row(
            "`baxter-tutor expert < expert_full.in`",
            proc["sim"],
            f"simulator on (default); target < {TARGET:g} s: {verdict}",
        ),
        _row("same, `--no-sim`", proc["nosim"], "no PyBullet"),
        _row(
            "`baxter-tutor resume NAME < second half`",
            proc["resume"],
            "reopen + replay the first half's journal, then finish",
        ),
        "",
        f"In-process (after a warm-up): learning and saving a new session "
        f"{inproc['learn']:.2f} s; the dialogue without the simulator {inproc['dialogue']:.2f} s "
        f"for {n} inputs, {1000 * inproc['dialogue'] / n:.0f} ms per input. Each input costs a "
        "journal append with fsync before anything else, then atomic rewrites (temp file, "
        "fsync, rename, directory fsync) of meta.json, hierarchy.json and, once a motion is "
        "kept, semantic.csv and the new motions/ file: on this disk one fsync took a median "
        f"of {inproc['fsync_ms']:.1f} ms ({FSYNCS} fsyncs of a 4 KB file, measured in this run). "
        "A process start (imports of numpy, "
        "scipy, networkx, click) and learning (DTW in dtaidistance's C code) make "
        "most of the rest.",
    ]
    return "\n".join(lines)


def write_doc(body: str) -> None:
    section = f"## Expert session\n\n{body}\n\n"
    text = DOC.read_text(encoding="utf-8") if DOC.exists() else "# Performance\n\n"
    if SECTION_RE.search(text):
        text = SECTION_RE.sub(lambda _m: section, text)
    else:
        text = text.rstrip("\n") + "\n\n" + section
    DOC.write_text(text.rstrip("\n") + "\n", encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--write", action="store_true", help="update docs/performance.md")
    args = ap.parse_args(argv)
    proc = bench_processes(args.runs)
    inproc = bench_in_process()
    body = report(proc, inproc)
    print(body)
    if args.write:
        write_doc(body)
        print(f"\nwrote the Expert session section of {DOC}")
    return 0 if statistics.median(proc["sim"]) < TARGET else 1


if __name__ == "__main__":
    sys.exit(main())
