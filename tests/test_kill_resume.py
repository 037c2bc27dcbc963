"""Crash safety of expert sessions: real ``baxter-tutor`` processes killed with SIGKILL.

Every trial copies a freshly created session, runs ``baxter-tutor resume NAME --script T
--skip-answered -v`` (T: the whole bundled session as the simulated expert answers it, as in
tests/golden/expert_full.in; inputs already in the journal are skipped) and kills it after it
has acknowledged a random number K of inputs (``-v`` prints a stderr line for each input once
its journal line is fsynced; K = 0 kills it while it starts). The kill lands wherever the
process is at that moment: writing the journal, the hierarchy, the semantic motion, a
recording, meta.json, or reading the next line. Each trial kills up to three times in a row,
then runs the rest to the end. After every kill:

- the journal reads (a torn last line is allowed: it was never acknowledged) and is an exact
  prefix of the transcript's inputs (same kinds, same answer texts, in order);
- **answers lost** = inputs acknowledged before the kill that are not in the journal: must
  be 0;
- the session reopens (in this process, taking over the stale lock) at the right question:
  the one the uninterrupted reference run was asking after the same number of inputs.

At the end each trial's hierarchy.json and semantic.csv must equal the reference run's.
A few extra trials kill ``baxter-tutor expert --session NAME`` while it learns and creates the
session: afterwards the session either does not exist or opens with nothing recorded.

Novice sessions get the same treatment (``test_sigkill_novice_sessions_loses_nothing``): real
``baxter-tutor novice --session NAME --script T --skip-answered -v`` processes on a whole
day-1 transcript (rating, replays, practice attempts, the performance) taught from the
finished reference expert session, killed after a random number of acknowledged inputs
(including while the session is being created); after each kill the journal is a prefix of the
transcript, nothing acknowledged is lost, the session reopens at the reference run's question,
and at the end scores.json equals the uninterrupted run's.

CI runs ``BAXTER_TUTOR_KILLS`` expert kills (default 24) and ``BAXTER_TUTOR_NOVICE_KILLS``
novice kills (default 9). The full run across both (50+):
``BAXTER_TUTOR_KILLS=30 BAXTER_TUTOR_NOVICE_KILLS=30 .venv/bin/pytest -q -s
tests/test_kill_resume.py``. (``-s`` shows the figures lines).
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from baxter_tutor.session import Journal, SessionFolder, list_sessions
from baxter_tutor.session.expert import ExpertSession
from baxter_tutor.transcript.runner import read_items

CLI = str(Path(sys.executable).with_name("baxter-tutor"))
KILLS = int(os.environ.get("BAXTER_TUTOR_KILLS", "24"))
SEED = int(os.environ.get("BAXTER_TUTOR_KILL_SEED", "20241"))


def _env(root: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["BAXTER_TUTOR_SESSIONS"] = str(root)
    env["PYTHONUNBUFFERED"] = "1"
    return env


TRANSCRIPT = Path()  # set by the world fixture: the simulated expert's whole transcript


def _resume_cmd(name: str, *extra: str) -> list[str]:
    return [CLI, "resume", name, "--script", str(TRANSCRIPT), "--skip-answered", "--no-sim", *extra]


def _write_transcript(root: Path) -> Path:
    """The whole transcript of the bundled session as the simulated expert answers it (the
    same answers as tests/golden/expert_full.in, made fresh so this test follows the data)."""
    from baxter_tutor.study.oracle import default_oracle

    with ExpertSession.open("template", root=root) as s:
        d = s.dialogue
        lines = default_oracle(d.learned_trajectory, arm=s.side).transcript_for(
            d.learned_trajectory, d.segments, comments=True
        )
    path = root / "transcript.in"
    path.write_text("\n".join(lines) + "\n")
    return path


def _items() -> list[tuple[str, str]]:
    with open(TRANSCRIPT, "rb") as fh:
        return [
            (
                "answer" if it.kind == "answer" else "demonstration",
                it.text if it.kind == "answer" else "",
            )
            for it in read_items(fh, str(TRANSCRIPT))
        ]


def _records(root: Path, name: str) -> list[dict]:
    return Journal.read(SessionFolder(root, name).journal_path).records


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    """A fresh session (template), the uninterrupted reference run and its journal."""
    root = tmp_path_factory.mktemp("kill")
    env = _env(root)
    made = subprocess.run(
        [CLI, "expert", "--session", "template", "--no-sim"],
        stdin=subprocess.DEVNULL,
        capture_output=True,
        env=env,
        timeout=120,
    )
    assert made.returncode == 3, made.stderr.decode()
    global TRANSCRIPT
    TRANSCRIPT = _write_transcript(root)
    shutil.copytree(root / "template", root / "ref")
    ref = subprocess.run(_resume_cmd("ref"), capture_output=True, env=env, timeout=120)
    assert ref.returncode == 0, ref.stderr.decode()
    ref_records = _records(root, "ref")
    items = _items()
    assert len(ref_records) == len(items)
    return {
        "root": root,
        "env": env,
        "items": items,
        "qids": [r["question_id"] for r in ref_records],
        "hierarchy": json.loads((root / "ref" / "hierarchy.json").read_text()),
        "semantic": (root / "ref" / "semantic.csv").read_bytes(),
    }


def _kill_after(cmd: list[str], env: dict[str, str], k: int) -> tuple[int, bool]:
    """Run ``cmd``; SIGKILL it once it has acknowledged ``k`` inputs (0: at once).

    Returns (acknowledged inputs, whether the kill happened before it exited by itself)."""
    proc = subprocess.Popen(
        cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env
    )
    acked = 0
    assert proc.stderr is not None
    if k > 0:
        for raw in proc.stderr:
            if b"recorded line" in raw:
                acked += 1
                if acked >= k:
                    break
    killed = proc.poll() is None
    if killed:
        proc.send_signal(signal.SIGKILL)
    rest = proc.stderr.read()  # whatever it wrote before dying: those inputs were fsynced
    acked += rest.count(b"recorded line")
    proc.wait(timeout=30)
    proc.stderr.close()
    return acked, killed


def _check_after_kill(world: dict, name: str, acked_before: int, acked: int) -> dict:
    root = world["root"]
    recs = _records(root, name)
    items = world["items"]
    assert len(recs) <= len(items)
    for r, (kind, text) in zip(recs, items, strict=False):
        assert r["type"] == kind
        if kind == "answer":
            assert r["text"] == text
    lost = max(0, acked_before + acked - len(recs))
    s = ExpertSession.open(name, root=root)  # takes over the dead process's lock
    try:
        assert s.n_inputs == len(recs)
        if s.finished:
            assert len(recs) == len(items)
            right = True
        else:
            right = s.pending.question_id == world["qids"][len(recs)]
        took_over = any("stale lock" in w for w in s.warnings)
    finally:
        s.close()
    return {"n": len(recs), "lost": lost, "right_question": right, "took_over": took_over}


def _trial(world: dict, i: int, n_kills: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    root, env = world["root"], world["env"]
    name = f"k{i:03d}"
    shutil.copytree(root / "template", root / name)
    out = {"kills": 0, "lost": 0, "wrong_question": 0, "took_over": 0, "points": []}
    done = 0
    for _ in range(n_kills):
        remaining = len(world["items"]) - done
        k = int(rng.integers(0, remaining + 1))
        acked, killed = _kill_after(_resume_cmd(name, "-v"), env, k)
        out["kills"] += int(killed)
        check = _check_after_kill(world, name, done, acked)
        out["lost"] += check["lost"]
        out["wrong_question"] += int(not check["right_question"])
        out["took_over"] += int(check["took_over"])
        out["points"].append((done, k, check["n"]))
        done = check["n"]
    final = subprocess.run(_resume_cmd(name), capture_output=True, env=env, timeout=120)
    assert final.returncode == 0, final.stderr.decode()
    out["intact"] = (
        json.loads((root / name / "hierarchy.json").read_text()) == world["hierarchy"]
        and (root / name / "semantic.csv").read_bytes() == world["semantic"]
    )
    return out


def test_sigkill_at_random_points_loses_nothing(world):
    per_trial = 3
    n_trials = max(1, -(-KILLS // per_trial))
    seeds = np.random.SeedSequence(SEED).generate_state(n_trials)
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(
            pool.map(lambda a: _trial(world, a[0], per_trial, int(a[1])), enumerate(seeds.tolist()))
        )
    kills = sum(r["kills"] for r in results)
    lost = sum(r["lost"] for r in results)
    wrong = sum(r["wrong_question"] for r in results)
    intact = sum(r["intact"] for r in results)
    print(
        f"\nkill test: {kills} SIGKILLs over {n_trials} sessions; sessions resumed intact "
        f"{intact}/{n_trials}; answers lost {lost}; resumed at a wrong question {wrong}; "
        f"stale locks taken over {sum(r['took_over'] for r in results)}"
    )
    assert lost == 0
    assert wrong == 0
    assert intact == n_trials
    # Most kills must land while the process is running (not after it finished by itself).
    assert kills >= 0.6 * per_trial * n_trials


def test_sigkill_while_creating_leaves_nothing_or_a_whole_session(world, tmp_path):
    env = _env(tmp_path)
    outcomes = []
    for i, marker in enumerate((b"", b"learning from", b"created session")):
        name = f"c{i}"
        proc = subprocess.Popen(
            [CLI, "expert", "--session", name, "--no-sim", "--script", str(TRANSCRIPT)],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            env=env,
        )
        assert proc.stderr is not None
        if marker:
            for raw in proc.stderr:
                if marker in raw:
                    break
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
        proc.stderr.close()
        folder = SessionFolder(tmp_path, name)
        if folder.exists():
            with ExpertSession.open(name, root=tmp_path) as s:
                outcomes.append(("exists", s.n_inputs))
                assert s.n_inputs == len(_records(tmp_path, name))
            cmd = _resume_cmd(name)
        else:
            outcomes.append(("absent", 0))
            cmd = [CLI, "expert", "--session", name, "--no-sim", "--script", str(TRANSCRIPT)]
        # Either way it then finishes from where it stands.
        done = subprocess.run(
            cmd, capture_output=True, env=env, timeout=120, stdin=subprocess.DEVNULL
        )
        assert done.returncode == 0, done.stderr.decode()
        assert json.loads((tmp_path / name / "hierarchy.json").read_text()) == world["hierarchy"]
    # Only whole sessions are listed; none has a problem.
    infos = list_sessions(tmp_path)
    assert [i.name for i in infos] == ["c0", "c1", "c2"]
    assert all(i.problem is None and i.state == "finished" for i in infos)


# ------------------------------------------------------------------------------ novices
NOVICE_KILLS = int(os.environ.get("BAXTER_TUTOR_NOVICE_KILLS", "9"))
NOVICE_NOW = "2025-03-03T09:00:00Z"


def _novice_cmd(world: dict, name: str, *extra: str) -> list[str]:
    return [
        CLI, "novice", "--from", "ref", "--participant", name, "--condition", "semantic",
        "--session", name, "--script", str(world["novice_transcript"]), "--skip-answered",
        "--no-sim", *extra,
    ]  # fmt: skip


@pytest.fixture(scope="module")
def novice_world(world):
    """A day-1 novice transcript (rating, replays, two practices, the performance) taught
    from the finished reference expert session, and its uninterrupted reference run."""
    from baxter_tutor.robot.sdk_csv import sdk_csv_text
    from baxter_tutor.study.novices import SimulatedNovice

    root = world["root"]
    from baxter_tutor.data import gold_trajectory

    gold = gold_trajectory()
    nov = SimulatedNovice("K", 3, 0, start_pose=gold.positions[0])
    nov.watch(gold, "whole")
    for k in range(3):
        (root / f"natt{k}.csv").write_text(sdk_csv_text(nov.attempt(1)))
    text = (
        "# proficiency\nthree\n3\nreplay 2\nreplay 1\nreplay all\npractice\ndemo natt0.csv\n"
        "replay\nreplay 4\npractice\ndemo natt1.csv\nreplay 3\nperform\ndemo natt2.csv\n"
    )
    path = root / "novice.in"
    path.write_text(text)
    nw = dict(world)
    nw["env"] = dict(world["env"], BAXTER_TUTOR_NOW=NOVICE_NOW)
    nw["novice_transcript"] = path
    with open(path, "rb") as fh:
        nw["novice_items"] = [
            ("answer" if it.kind == "answer" else "demonstration", it.text)
            for it in read_items(fh, str(path))
        ]
    ref = subprocess.run(_novice_cmd(nw, "nref"), capture_output=True, env=nw["env"], timeout=120)
    assert ref.returncode == 0, ref.stderr.decode()
    recs = _records(root, "nref")
    assert len(recs) == len(nw["novice_items"])
    nw["novice_qids"] = [r["question_id"] for r in recs]
    nw["novice_scores"] = _scores(root, "nref")
    return nw


def _scores(root: Path, name: str) -> dict:
    doc = json.loads((root / name / "scores.json").read_text())
    doc.pop("session")
    doc.pop("participant")
    return doc


def _novice_trial(nw: dict, i: int, n_kills: int, seed: int) -> dict:
    from baxter_tutor.session.novice import NoviceSession

    rng = np.random.default_rng(seed)
    root, env = nw["root"], nw["env"]
    name = f"n{i:03d}"
    items = nw["novice_items"]
    out = {"kills": 0, "lost": 0, "wrong_question": 0}
    done = 0
    for _ in range(n_kills):
        k = int(rng.integers(0, len(items) - done + 1))
        acked, killed = _kill_after(_novice_cmd(nw, name, "-v"), env, k)
        out["kills"] += int(killed)
        if not SessionFolder(root, name).exists():  # killed while creating: nothing there
            assert acked == 0
            continue
        recs = _records(root, name)
        for r, (kind, text) in zip(recs, items, strict=False):
            assert r["type"] == kind and (kind != "answer" or r["text"] == text)
        out["lost"] += max(0, done + acked - len(recs))
        with NoviceSession.open(name, root=root) as s:
            assert s.n_inputs == len(recs)
            if not s.finished:
                out["wrong_question"] += int(s.pending.question_id != nw["novice_qids"][len(recs)])
        done = len(recs)
    final = subprocess.run(_novice_cmd(nw, name), capture_output=True, env=env, timeout=120)
    assert final.returncode == 0, final.stderr.decode()
    out["intact"] = _scores(root, name) == nw["novice_scores"]
    return out


def test_sigkill_novice_sessions_loses_nothing(novice_world):
    per_trial = 3
    n_trials = max(1, -(-NOVICE_KILLS // per_trial))
    seeds = np.random.SeedSequence(SEED + 1).generate_state(n_trials)
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(
            pool.map(
                lambda a: _novice_trial(novice_world, a[0], per_trial, int(a[1])),
                enumerate(seeds.tolist()),
            )
        )
    kills = sum(r["kills"] for r in results)
    lost = sum(r["lost"] for r in results)
    wrong = sum(r["wrong_question"] for r in results)
    intact = sum(r["intact"] for r in results)
    print(
        f"\nnovice kill test: {kills} SIGKILLs over {n_trials} novice sessions; resumed intact "
        f"{intact}/{n_trials} (scores.json equal to the uninterrupted run's); answers lost "
        f"{lost}; resumed at a wrong question {wrong}"
    )
    assert lost == 0 and wrong == 0 and intact == n_trials
    assert kills >= 0.6 * per_trial * n_trials
