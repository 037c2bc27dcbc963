"""SIGKILL while a real session writes a large recording (issue 7, "a power loss while a file is
being written must leave the previous version intact").

A real ``baxter-tutor resume NAME --script T -v`` process receives a large demonstration:
the session's pending question is "Please show me the demonstration?" and ``T`` answers it
with ``demo BIG.csv`` (``ROWS`` rows, default 60 000: a 600 s recording, 7 MB as the session
writes it), then labels it. Handling that one line writes, in order:
``recordings/rec_0001.csv`` (atomic: a temp file, fsync, rename), the journal record, then the
derived files (``motions/segment_000.csv``, ``semantic.csv``, ``hierarchy.json``,
``meta.json``), each atomic too.

The process is killed with SIGKILL at random moments, two thirds of them inside those writes:
the test watches the session folder and kills a random time (up to the write's duration on an
uninterrupted reference run) after the recording's temp file appears, or after the label's
journal record lands (the derived files, which hold the recording again, are written then);
the other third at a random time after the start. After every kill, in this
process:

- the previous state is intact: the journal's first record (the ``no`` answered before) is
  byte for byte as it was, and learned.csv, segments.json and the demos are unchanged;
- the recording is either **fully present and journalled** (its bytes equal the reference
  run's recording) or **absent from the journal**; a recording file that no record names (an
  orphan, killed between the rename and the journal append) must be complete too, and half
  written data exists only as a temp file, which the next open removes;
- every input acknowledged (``-v``) before the kill is in the journal (answers lost: 0);
- the session reopens (taking over the dead process's lock) at the question the reference
  run was asking after the same number of inputs.

One killed session is then run to the end and must produce the reference hierarchy.

CI: ``BAXTER_TUTOR_WRITE_KILLS`` kills (default 6) of a ``BAXTER_TUTOR_WRITE_ROWS``-row
(default 60 000) recording. Full run (figures in docs/reliability.md):
``BAXTER_TUTOR_WRITE_KILLS=30 BAXTER_TUTOR_WRITE_ROWS=200000 .venv/bin/pytest -q -s
tests/test_crash_writes.py``.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from baxter_tutor.robot.joints import POSES
from baxter_tutor.robot.sdk_csv import SDK_HEADER
from baxter_tutor.session import Journal, SessionFolder
from baxter_tutor.session.expert import ExpertSession

CLI = str(Path(sys.executable).with_name("baxter-tutor"))
KILLS = int(os.environ.get("BAXTER_TUTOR_WRITE_KILLS", "6"))
ROWS = int(os.environ.get("BAXTER_TUTOR_WRITE_ROWS", "60000"))
SEED = int(os.environ.get("BAXTER_TUTOR_WRITE_SEED", "7"))
IMMUTABLE = ("learned.csv", "segments.json", "demos")


def _env(root: Path) -> dict[str, str]:
    return dict(os.environ, BAXTER_TUTOR_SESSIONS=str(root), PYTHONUNBUFFERED="1")


def _big_recording(path: Path, rows: int) -> None:
    """A slow left-arm motion (e1 and w1 swing within their limits), right arm at untuck."""
    left = [float(x) for x in POSES["untuck"]["left"]]
    right = ",".join(repr(float(x)) for x in POSES["untuck"]["right"])
    t = 0.01 + np.arange(rows) / 100.0
    e1 = (left[3] + 0.3 * np.sin(t / 7.0)).tolist()
    w1 = (left[5] + 0.3 * np.sin(t / 11.0)).tolist()
    head = ",".join(repr(x) for x in left[:3])
    w0, w2 = repr(left[4]), repr(left[6])
    lines = [SDK_HEADER]
    for k in range(rows):
        lines.append(f"{t[k]:f},{head},{e1[k]!r},{w0},{w1[k]!r},{w2},100.0,{right},100.0")
    path.write_text("\n".join(lines) + "\n")


def _hashes(folder: Path) -> dict[str, str]:
    out = {}
    for name in IMMUTABLE:
        p = folder / name
        files = sorted(p.rglob("*")) if p.is_dir() else [p]
        for f in files:
            if f.is_file():
                out[f.relative_to(folder).as_posix()] = hashlib.sha256(f.read_bytes()).hexdigest()
    return out


def _temps(folder: Path) -> list[str]:
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob(".*.tmp-*"))


def _window(proc: subprocess.Popen, folder: Path) -> dict[str, float]:
    """Times (s after start) at which the reference run's writes begin and end, measured by
    watching the folder until the process exits."""
    t0 = time.perf_counter()
    marks: dict[str, float] = {}
    rec_dir = folder / "recordings"
    journal = folder / "journal.jsonl"
    size0 = journal.stat().st_size
    while proc.poll() is None:
        now = time.perf_counter() - t0
        names = os.listdir(rec_dir)
        if "rec_tmp" not in marks and any(n.startswith(".rec_0001.csv.tmp-") for n in names):
            marks["rec_tmp"] = now
        if "rec" not in marks and "rec_0001.csv" in names:
            marks["rec"] = now
        size = journal.stat().st_size
        if "journal" not in marks and size > size0:
            marks["journal"], size1 = now, size
        if "journal" in marks and "label" not in marks and size > size1:
            marks["label"] = now
    marks["end"] = time.perf_counter() - t0
    marks.setdefault("rec_tmp", marks.get("rec", marks["end"]) - 0.05)
    marks.setdefault("rec", marks["end"])
    marks.setdefault("journal", marks["rec"])
    marks.setdefault("label", marks["end"])
    return marks


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    root = tmp_path_factory.mktemp("crashw")
    env = _env(root)
    big = root / "big.csv"
    _big_recording(big, ROWS)
    first = root / "first.in"
    first.write_text("no\n")
    made = subprocess.run(
        [CLI, "expert", "--session", "template", "--no-sim", "--script", str(first)],
        capture_output=True,
        env=env,
        timeout=120,
    )
    assert made.returncode == 3, made.stderr.decode()
    transcript = root / "big.in"
    transcript.write_text(f"demo {big}\nbigwave\n")
    shutil.copytree(root / "template", root / "ref")
    proc = subprocess.Popen(
        [CLI, "resume", "ref", "--no-sim", "--script", str(transcript)],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        env=env,
    )
    marks = _window(proc, root / "ref")
    err = proc.stderr.read().decode()
    proc.stderr.close()
    assert proc.wait() == 3, err
    recs = Journal.read(SessionFolder(root, "ref").journal_path).records
    assert [r["type"] for r in recs] == ["answer", "demonstration", "answer"]
    with ExpertSession.open("template", root=root) as s:
        qids = [s.pending.question_id]
    qids += [r["question_id"] for r in recs[2:]]
    with ExpertSession.open("ref", root=root) as s:
        qids.append(s.pending.question_id)  # after the label
    return {
        "root": root,
        "env": env,
        "transcript": transcript,
        "marks": marks,
        "qids": qids,  # pending question after 1, 2, 3 inputs
        "recording": (root / "ref" / "recordings" / "rec_0001.csv").read_bytes(),
        "journal": (root / "template" / "journal.jsonl").read_bytes(),
        "immutable": _hashes(root / "template"),
        "hierarchy": json.loads((root / "ref" / "hierarchy.json").read_text()),
    }


def _plan(marks: dict[str, float], n: int, rng: np.random.Generator) -> list[tuple[str, float]]:
    """Kill moments ``(trigger, delay)``: a third ``delay`` s after the recording's temp file
    appears (inside its write), a third after the label's journal record lands (inside the
    writes of the derived files: the segment's motion CSV and semantic.csv, which hold the
    large recording again), a third ``delay`` s after the start (anywhere)."""
    write = max(0.005, marks["rec"] - marks["rec_tmp"])
    derived = max(0.05, marks["end"] - marks["label"])
    out = []
    for k in range(n):
        if k % 3 == 0:
            out.append(("recording", float(rng.uniform(0.0, 1.2 * write))))
        elif k % 3 == 1:
            out.append(("label", float(rng.uniform(0.0, derived))))
        else:
            out.append(("start", float(rng.uniform(0.3, marks["end"]))))
    return out


def _triggered(proc: subprocess.Popen, folder: Path, trigger: str) -> bool:
    """Watch the folder until ``trigger`` happens (True) or the process exits (False)."""
    if trigger == "start":
        return True
    rec_dir = folder / "recordings"
    journal = folder / "journal.jsonl"
    while proc.poll() is None:
        if trigger == "recording":
            if any(n.startswith(".rec_0001.csv.tmp-") for n in os.listdir(rec_dir)):
                return True
        elif journal.read_bytes().count(b"\n") >= 3:  # the label is journalled
            return True
    return False


def _kill_at(
    cmd: list[str], env: dict[str, str], folder: Path, trigger: str, delay: float
) -> tuple[int, bool]:
    proc = subprocess.Popen(
        cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env
    )
    killed = False
    if _triggered(proc, folder, trigger):
        try:
            proc.wait(timeout=delay)  # the random moment: it runs this much longer, then dies
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGKILL)
            killed = True
    err = proc.stderr.read()
    proc.stderr.close()
    proc.wait(timeout=30)
    return err.count(b"recorded line"), killed


def _check(world: dict, name: str, acked: int) -> dict:
    root = world["root"]
    folder = root / name
    raw = (folder / "journal.jsonl").read_bytes()
    assert raw.startswith(world["journal"]), "the journal's earlier record changed"
    assert _hashes(folder) == world["immutable"], "learned.csv, segments.json or demos changed"
    recs = Journal.read(folder / "journal.jsonl").records
    n_new = len(recs) - 1  # records this run added
    journalled = any(r["type"] == "demonstration" for r in recs)
    recs_on_disk = sorted(p.name for p in (folder / "recordings").glob("rec_*.csv"))
    for rec_name in recs_on_disk:  # journalled or orphan: never half a file under its name
        assert (folder / "recordings" / rec_name).read_bytes() == world["recording"], rec_name
    temps = _temps(folder)
    if journalled:
        state = "journalled" if n_new == 1 else "journalled and labelled"
        assert "rec_0001.csv" in recs_on_disk
    elif recs_on_disk:
        state = "orphan recording (written, not journalled)"
    elif any(".rec_0001.csv.tmp-" in t for t in temps):
        state = "killed mid-write of the recording"
    else:
        state = "before the recording was written"
    if n_new == 2:
        meta_inputs = json.loads((folder / "meta.json").read_text()).get("inputs")
        made = [
            (folder / "motions" / "segment_000.csv").exists(),
            (folder / "semantic.csv").exists(),
            meta_inputs == 3,
        ]
        state += f" (derived files done: {sum(made)}/3" + (", one mid-write)" if temps else ")")
    had_lock = (folder / "lock").exists()  # left by the killed process, its flock gone
    with ExpertSession.open(name, root=root) as s:
        assert s.n_inputs == len(recs)
        assert s.pending.question_id == world["qids"][len(recs) - 1]
        if temps:
            assert any("temporary file" in w for w in s.warnings)
        if had_lock:
            assert any("stale lock" in w for w in s.warnings)
    assert _temps(folder) == []  # the open removed what the killed writer left
    return {"state": state, "lost": max(0, acked - n_new), "n": len(recs)}


def test_sigkill_during_large_recording_writes_loses_nothing(world):
    root, env = world["root"], world["env"]
    rng = np.random.default_rng(SEED)
    plan = _plan(world["marks"], KILLS, rng)
    results = []
    for i, (trigger, delay) in enumerate(plan):
        # On a loaded machine the process can finish before its kill moment; then the same
        # kill is tried again on a fresh copy, sooner (a bounded number of times), so the
        # count of kills does not depend on the machine's load.
        for attempt in range(4):
            name = f"w{i:03d}" + (f"-{attempt}" if attempt else "")
            shutil.copytree(root / "template", root / name)
            cmd = [CLI, "resume", name, "--no-sim", "-v", "--script", str(world["transcript"])]
            acked, killed = _kill_at(cmd, env, root / name, trigger, delay)
            out = _check(world, name, acked)
            if killed:
                break
            delay /= 2
        out.update(name=name, killed=killed, delay=delay, trigger=trigger)
        results.append(out)
    # One killed session (the first with the demonstration still to give, else the first) is
    # run to the end: same hierarchy as the uninterrupted run.
    pick = next((r for r in results if r["n"] == 1), results[0])
    rest = world["transcript"].read_text().splitlines()[pick["n"] - 1 :]
    more = root / "rest.in"
    more.write_text("\n".join(rest) + "\n")
    done = subprocess.run(
        [CLI, "resume", pick["name"], "--no-sim", "--script", str(more)],
        capture_output=True,
        env=env,
        timeout=120,
    )
    assert done.returncode == 3, done.stderr.decode()
    got = json.loads((root / pick["name"] / "hierarchy.json").read_text())
    if pick["state"].startswith("orphan"):
        # killed between the recording's rename and its journal record: the orphan keeps
        # rec_0001.csv (never overwritten), so the demonstration given again is rec_0002.csv
        for node in got["nodes"]:
            if node.get("recording") == "recordings/rec_0002.csv":
                node["recording"] = "recordings/rec_0001.csv"
    assert got == world["hierarchy"]

    kills = sum(r["killed"] for r in results)
    lost = sum(r["lost"] for r in results)
    states: dict[str, int] = {}
    for r in results:
        if r["killed"]:
            states[r["state"]] = states.get(r["state"], 0) + 1
    m = world["marks"]
    print(
        f"\ncrash-write test: {ROWS} rows ({len(world['recording']) / 1e6:.1f} MB recording); "
        f"reference run: recording written {m['rec_tmp']:.2f}-{m['rec']:.2f} s, journalled "
        f"{m['journal']:.2f} s, label journalled {m['label']:.2f} s, exit {m['end']:.2f} s; "
        f"{kills} SIGKILLs; reopened intact {len(results)}/"
        f"{len(results)}; answers lost {lost}; where they landed: "
        + "; ".join(f"{k}: {v}" for k, v in sorted(states.items()))
    )
    assert lost == 0
    assert kills >= max(1, (2 * len(results)) // 3)


# ----------------------------------------------------------------------- durability, call by call
class _Calls:
    """Records the file-system calls that make a write durable, as (call, path, kind).

    ``os.write``/``os.fsync`` are recorded with the path of their descriptor (from
    /proc/self/fd) and ``kind`` "file" or "dir"; ``os.replace`` as (replace, src, dst).
    """

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.log: list[tuple[str, str, str]] = []
        real_write, real_fsync, real_replace = os.write, os.fsync, os.replace

        def where(fd: int) -> tuple[str, str]:
            kind = "dir" if stat.S_ISDIR(os.fstat(fd).st_mode) else "file"
            return os.readlink(f"/proc/self/fd/{fd}"), kind

        def write(fd: int, data) -> int:
            path, kind = where(fd)
            self.log.append(("write", path, kind))
            return real_write(fd, data)

        def fsync(fd: int) -> None:
            path, kind = where(fd)
            self.log.append(("fsync", path, kind))
            real_fsync(fd)

        def replace(src, dst) -> None:
            self.log.append(("replace", str(src), str(dst)))
            real_replace(src, dst)

        monkeypatch.setattr(os, "write", write)
        monkeypatch.setattr(os, "fsync", fsync)
        monkeypatch.setattr(os, "replace", replace)

    def under(self, top: Path) -> list[tuple[str, str, str]]:
        top_s = str(top.resolve())
        return [c for c in self.log if c[1].startswith(top_s)]


def _squash(calls: list[tuple[str, str, str]]) -> list[tuple[str, str, str]]:
    """Consecutive writes to one file are one step (a large write may take several)."""
    out: list[tuple[str, str, str]] = []
    for c in calls:
        if not (out and c[0] == "write" and out[-1] == c):
            out.append(c)
    return out


def _atomic_order(calls: list[tuple[str, str, str]], target: Path) -> None:
    """write temp -> fsync temp -> rename temp over target -> fsync the folder."""
    target = target.resolve()
    steps = _squash(calls)
    assert len(steps) == 4, steps
    (w, tmp, wk), (f, ftmp, fk), (r, src, dst), (d, folder, dk) = steps
    assert (w, wk, f, fk) == ("write", "file", "fsync", "file"), steps
    assert Path(tmp).parent == target.parent and Path(tmp).name.startswith(f".{target.name}.tmp-")
    assert ftmp == tmp and (r, Path(src), Path(dst)) == ("replace", Path(tmp), target), steps
    assert (d, Path(folder), dk) == ("fsync", target.parent, "dir"), steps


def test_atomic_write_is_write_fsync_rename_fsync_folder(tmp_path, monkeypatch):
    """The one atomic-write helper, call by call. Dropping the folder's fsync (a rename that
    a power loss can undo) or the file's fsync fails here."""
    from baxter_tutor.common.files import atomic_write_bytes

    target = tmp_path / "f.json"
    target.write_bytes(b"old")
    calls = _Calls(monkeypatch)
    atomic_write_bytes(target, b"new" * 50_000)
    monkeypatch.undo()
    _atomic_order(calls.under(tmp_path), target)
    assert target.read_bytes() == b"new" * 50_000


@pytest.mark.parametrize(
    "writer", ["sdk_csv", "tidy_csv", "truth_json", "session_file", "figure", "labelled_csv"]
)
def test_every_writer_goes_through_the_atomic_helper(writer, tmp_path, monkeypatch):
    """The files the program writes for people (recordings, the study's CSV, the simulated
    experts' truth, a session's files) all follow the same four steps."""
    from baxter_tutor.data import gold_trajectory
    from baxter_tutor.robot.sdk_csv import write_sdk_csv
    from baxter_tutor.study.stats import write_tidy_csv

    traj = gold_trajectory()
    root = tmp_path / "sessions"
    if writer == "session_file":
        folder = SessionFolder(root, "s").create("expert")
    calls = _Calls(monkeypatch)
    if writer == "sdk_csv":
        target = tmp_path / "out.csv"
        write_sdk_csv(target, traj)
    elif writer == "tidy_csv":
        target = tmp_path / "study.csv"
        write_tidy_csv([{"participant": "P01", "condition": "semantic", "rmse": 0.25}], target)
    elif writer == "truth_json":
        from baxter_tutor.data import load_gold_script
        from baxter_tutor.study.experts import write_bundle

        out = tmp_path / "bundle"
        write_bundle(out, script=load_gold_script(), seed=1, experts=1, demos=1)
        monkeypatch.undo()
        # every file of the bundle: one write-fsync-rename-fsync each, truth.json last
        steps = _squash(calls.under(out))
        assert len(steps) == 4 * 2, steps
        _atomic_order(steps[4:], out / "truth.json")
        _atomic_order(steps[:4], out / "demo1.csv")
        return
    elif writer == "figure":  # the study's Figures 2-4 (study.plots)
        from baxter_tutor.study.plots import plot_learning

        target = tmp_path / "figure2.png"
        plot_learning([0.03, 0.04], [0.035, 0.03], target)
    elif writer == "labelled_csv":  # calibrate's labelled recording
        from baxter_tutor.learning.calibration import write_labelled

        target = tmp_path / "labelled.csv"
        short = traj.arm("left").slice(0.0, 0.5)
        write_labelled(target, short, np.full((short.n_steps, 7), 2))
    else:
        target = folder.write_json("hierarchy.json", {"a": 1})
    monkeypatch.undo()
    _atomic_order(calls.under(tmp_path), target)


def test_journal_append_is_one_write_then_fsync(tmp_path, monkeypatch):
    """The one journal append: the record is written with one write and fsynced before
    append() returns (a new journal's folder is fsynced too). An append without its fsync
    fails here."""
    path = tmp_path / "journal.jsonl"
    j = Journal(path, types=("answer",))
    calls = _Calls(monkeypatch)
    j.append({"type": "answer", "text": "yes"})
    first = calls.under(tmp_path)
    calls.log.clear()
    j.append({"type": "answer", "text": "wave"})
    second = calls.under(tmp_path)
    monkeypatch.undo()
    jp = str(path.resolve())
    assert first == [("write", jp, "file"), ("fsync", jp, "file"), ("fsync", str(tmp_path), "dir")]
    assert second == [("write", jp, "file"), ("fsync", jp, "file")]
    assert [r["text"] for r in Journal.read(path).records] == ["yes", "wave"]
