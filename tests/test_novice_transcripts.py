"""Novice sessions driven by transcripts (in process and as the real ``baxter-tutor`` command).

The goldens ``tests/golden/novice_control_day1`` and ``novice_control_retention`` (``.in``
the transcript, ``.out`` the stdout) pin what a control novice is shown: the whole motion,
no label, no subtask. ``BAXTER_TUTOR_REGEN_GOLDEN=1`` rewrites the ``.out`` files and fails
the test (check the diff, then run again without it).
"""

from __future__ import annotations

import io
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from baxter_tutor.common.errors import TranscriptError
from baxter_tutor.data import gold_trajectory
from baxter_tutor.robot import voice as voice_mod
from baxter_tutor.robot.sdk_csv import sdk_csv_text
from baxter_tutor.study.novices import SimulatedNovice, read_joint_words
from baxter_tutor.study.teaching import EXPERT_NAME, make_expert_session
from baxter_tutor.transcript.novice import NoviceTranscriptRunner, run_novice
from baxter_tutor.tutoring.clock import parse_time

CLI = str(Path(sys.executable).with_name("baxter-tutor"))
GOLDEN = Path(__file__).resolve().parent / "golden"
REGEN = os.environ.get("BAXTER_TUTOR_REGEN_GOLDEN") == "1"


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    root = tmp_path_factory.mktemp("novtr")
    make_expert_session(root)
    gold = gold_trajectory()
    n = SimulatedNovice("T", 3, 1, start_pose=gold.positions[0])
    for _ in range(3):
        n.watch(gold, "whole")
    for k, (day, gap) in enumerate(((1, 0.0), (1, 0.0), (2, 3.0))):
        (root / f"att{k}.csv").write_text(sdk_csv_text(n.attempt(day, gap_days=gap)))
    return root


def _run(world, text, *, at="2025-03-03T09:00:00Z", **kw):
    out, err = io.StringIO(), io.StringIO()
    fixed = parse_time(at)
    kw.setdefault("sim", False)
    code = run_novice(
        text.splitlines(keepends=True),
        root=world,
        base_dir=world,
        source="t.in",
        out=out,
        err=err,
        clock=lambda: fixed,
        **kw,
    )
    return code, out.getvalue(), err.getvalue()


DAY1 = """\
# a bad rating, then the rating
maybe
3
replay 2
replay {label}
replay
practice
demo att0.csv
replay
practice
script
s1+0.61 e0-0.457 3.2s
wait 0.5s
e1+0.148 w0-0.619 2.0s
end
perform
demo att1.csv
"""


@pytest.mark.parametrize("condition", ["semantic", "control"])
def test_day1_and_retention_through_transcripts(world, condition):
    pid = f"{condition[:3]}1"
    semantic = condition == "semantic"
    code, out, err = _run(
        world,
        DAY1.format(label="salute outward" if semantic else "3"),
        expert=EXPERT_NAME,
        participant=pid,
        condition=condition,
        strategies=("practice-feedback",),
    )
    assert code == 0, err
    lines = out.splitlines()
    assert lines and all(ln.startswith("Baxter") for ln in lines)
    assert lines.count("Baxter: Please answer with one whole number from 1 to 5.") == 1
    feedback = [ln for ln in lines if ln.startswith(("Baxter: In ", "Baxter: About "))]
    assert len(feedback) == 2  # one sentence after each practice attempt (the strategy is on)
    scores = json.loads((world / f"novice-{pid}" / "scores.json").read_text())
    if semantic:
        assert sum("(plays subtask" in ln for ln in lines) >= 8 + 4
        assert any(
            re.fullmatch(r"Baxter: Subtask 3 of \d+, again: Hello > salute outward\.", ln)
            for ln in lines
        )
        assert feedback[0].startswith("Baxter: In '")
        assert scores["replays"] == 4 and scores["shown"] == "subtasks"
    else:
        # the whole motion, as often as asked; "replay 2" and "replay 3" are refused
        assert sum("(plays the whole task" in ln for ln in lines) == 3
        assert not any("(plays subtask" in ln or "ubtask" in ln for ln in lines)
        assert not any("salute" in ln or "Hello >" in ln or read_joint_words(ln) for ln in lines)
        assert feedback[0].startswith("Baxter: About ")
        assert scores["replays"] == 2 and scores["shown"] == "whole task"
    assert scores["proficiency"] == 3 and scores["strategies"] == ["practice-feedback"]
    assert "--retention" in err
    # retention two days later: instructions, one performance, no warning
    code, out, err = _run(
        world, "replay 1\ndemo att2.csv\n", at="2025-03-06T10:00:00Z", retention=pid
    )
    assert code == 0, err
    assert "warning" not in err
    lines = out.splitlines()
    assert any("no demonstration" in ln for ln in lines)
    assert not any("(plays" in ln for ln in lines)
    if semantic:
        assert "Baxter: 3. Hello > salute outward." in lines
    else:
        assert any(ln.startswith("Baxter: 1. Move ") for ln in lines)
        assert not any("salute" in ln for ln in lines)
    ret = json.loads((world / f"novice-{pid}-retention" / "scores.json").read_text())
    assert ret["retention_gap_days"] == pytest.approx(3 + 1 / 24)
    assert ret["replays"] == scores["replays"]  # the day-1 count is carried


def _golden(name: str, actual: str, rewritten: list[str]) -> None:
    """Compare with the golden, or (REGEN) rewrite it; the caller fails after rewriting."""
    path = GOLDEN / f"{name}.out"
    if REGEN:
        path.write_text(actual, encoding="utf-8")
        rewritten.append(str(path))
        return
    assert actual == path.read_text(encoding="utf-8"), f"stdout differs from {path}"


def test_control_novice_golden_shows_no_label_and_no_subtask(world):
    """The golden transcript of a control novice: day 1 and the retention test."""
    from baxter_tutor.session.novice import load_expert_task

    labels = [s.label for s in load_expert_task(EXPERT_NAME, world).subtasks]
    rewritten: list[str] = []
    day1 = (GOLDEN / "novice_control_day1.in").read_text()
    code, out, err = _run(
        world, day1, expert=EXPERT_NAME, participant="G1", condition="control", proficiency=3
    )
    assert code == 0, err
    _golden("novice_control_day1", out, rewritten)
    assert not any(lab in out for lab in labels)
    assert "ubtask" not in out and " > " not in out and not read_joint_words(out)
    ret = (GOLDEN / "novice_control_retention.in").read_text()
    code, out, err = _run(world, ret, at="2025-03-06T09:00:00Z", retention="G1")
    assert code == 0, err
    _golden("novice_control_retention", out, rewritten)
    assert not any(lab in out for lab in labels) and "ubtask" not in out
    if rewritten:
        pytest.fail(f"rewrote {', '.join(rewritten)}: check the diff, then run without REGEN")


def test_end_of_input_bad_line_and_resume(world):
    code, out, err = _run(
        world, "2\nreplay 1\n", expert=EXPERT_NAME, participant="e1", condition="semantic"
    )
    assert code == 3 and "novice --session novice-e1" in err
    with pytest.raises(TranscriptError) as exc:
        _run(world, "practice\n\ndemo missing.csv\n", name="novice-e1")
    assert exc.value.line == 3 and "missing.csv" in str(exc.value)
    # resumed at the same question (the practice request was saved, the bad line was not)
    code, out, err = _run(world, "demo att0.csv\nperform\ndemo att1.csv\n", name="novice-e1")
    assert code == 0, err
    assert out.splitlines()[0] == "Baxter: Show me the whole task with the gamepad (practice)."
    from baxter_tutor.session import Journal

    recs = Journal.read(world / "novice-e1" / "journal.jsonl").records
    assert [r.get("text", r["type"]) for r in recs] == [
        "2",
        "replay 1",
        "practice",
        "demonstration",
        "perform",
        "demonstration",
    ]


def test_retention_warns_below_the_minimum_gap(world):
    code, _, _ = _run(
        world,
        "4\nperform\ndemo att1.csv\n",
        expert=EXPERT_NAME,
        participant="w1",
        condition="control",
    )
    assert code == 0
    code, out, err = _run(world, "demo att2.csv\n", at="2025-03-04T09:00:00Z", retention="w1")
    assert code == 0
    assert "warning: only 1.00 days have passed since day 1" in err
    assert "It has been 1.0 days" in out


def test_voice_speaks_lines_or_says_once_it_cannot(world, monkeypatch):
    class Recorder:
        def __init__(self) -> None:
            self.said: list[str] = []

        def say(self, text: str) -> bool:
            self.said.append(text)
            return True

        def wait(self, timeout=None) -> None:
            pass

        def close(self) -> None:
            pass

    from baxter_tutor.session.novice import NoviceSession

    with NoviceSession.create(
        "v1", expert=EXPERT_NAME, participant="v1", condition="semantic", proficiency=2, root=world
    ) as s:
        rec = Recorder()
        out = io.StringIO()
        r = NoviceTranscriptRunner(s, out=out, err=io.StringIO(), sim=False, voice=rec)
        r.emit(s.start())
        shown = out.getvalue().splitlines()
        spoken = [f"Baxter: {t}" for t in rec.said]
        assert spoken == [ln for ln in shown if ln.startswith("Baxter: ")]
        assert any("Hello > " in t for t in rec.said)  # the labels during playback
    # without espeak-ng: one message on stderr, stdout the same as without --voice
    monkeypatch.setenv(voice_mod.ENV_PROGRAM, "no-such-espeak-program")
    voice_mod._reset_warning()
    code, out_v, err_v = _run(
        world,
        "",
        voice=True,
        expert=EXPERT_NAME,
        participant="v2",
        condition="semantic",
        proficiency=2,
    )
    code2, out_n, _ = _run(
        world, "", expert=EXPERT_NAME, participant="v3", condition="semantic", proficiency=2
    )
    assert code == code2 == 3
    assert err_v.count(voice_mod.MISSING_MESSAGE) == 1
    assert out_v.replace("v2", "v3") == out_n
    voice_mod._reset_warning()


def test_real_command_day1_and_retention_spelling(world, tmp_path):
    env = dict(
        os.environ, BAXTER_TUTOR_SESSIONS=str(world), BAXTER_TUTOR_NOW="2025-03-03T09:00:00Z"
    )
    script = tmp_path / "d1.in"
    script.write_text(f"perform\ndemo {world / 'att1.csv'}\n")
    p = subprocess.run(
        [
            CLI,
            "novice",
            "--from",
            EXPERT_NAME,
            "--participant",
            "cli1",
            "--condition",
            "semantic",
            "--proficiency",
            "3",
            "--no-sim",
            "--script",
            str(script),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert p.returncode == 0, p.stderr
    assert all(ln.startswith("Baxter") for ln in p.stdout.splitlines())
    env["BAXTER_TUTOR_NOW"] = "2025-03-04T09:00:00Z"
    p = subprocess.run(
        [CLI, "novice", "--retention", "cli1", "--no-sim"],
        input=f"demo {world / 'att2.csv'}\n",
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert p.returncode == 0, p.stderr
    assert "warning: only 1.00 days" in p.stderr
    assert p.stdout.splitlines()[-1].startswith("Baxter (finished): retention test recorded")


# From the start pose (untuck), s1 up with e1 bending drives the hand into the torso after a
# third of a second; the script asks for 4 s.
COLLIDING_ATTEMPT = "practice\nscript\ns1+1.5 e1+1.5 4s\nend\n"


def test_a_colliding_script_attempt_is_kept_up_to_the_last_safe_pose(world):
    """Issue 7: the simulator refusing a step leaves the session running; the attempt up to
    the last safe pose is journalled and scored, and the robot says what happened."""
    code, out, err = _run(
        world,
        COLLIDING_ATTEMPT,
        expert=EXPERT_NAME,
        participant="col1",
        condition="control",
        proficiency=3,
        sim=True,
    )
    assert code == 3, err
    lines = out.splitlines()
    stopped = re.compile(
        r"Baxter \(note\): the attempt stopped at (\d+\.\d\d) s \(line 3\): "
        r"left hand would touch the torso; stopped"
    )
    k = next(i for i, ln in enumerate(lines) if stopped.fullmatch(ln))
    t = float(stopped.fullmatch(lines[k]).group(1))
    assert 0.0 < t < 1.0
    assert lines[k - 1] == "Baxter (ready to record your attempt, from the start pose)"
    assert lines[k + 1].startswith("Baxter: Thank you.")  # no feedback: not the paper's
    assert "t.in, line 3: left hand would touch the torso" in err and "--strict-collisions" in err
    folder = world / "novice-col1"
    recs = [json.loads(x) for x in (folder / "journal.jsonl").read_text().splitlines()]
    assert [(r["type"], r.get("text")) for r in recs] == [
        ("answer", "practice"),
        ("demonstration", None),
    ]
    rows = (folder / recs[1]["file"]).read_text().splitlines()
    assert len(rows) == 1 + round(t * 100) + 1  # header + the samples up to the stop
    scores = json.loads((folder / "scores.json").read_text())
    assert [a["file"] for a in scores["practice"]] == [recs[1]["file"]]
    assert not scores["finished"]


def test_strict_collisions_stop_a_novice_run(world):
    from baxter_tutor.common.errors import CollisionError, ExitCode

    with pytest.raises(CollisionError) as info:
        _run(
            world,
            COLLIDING_ATTEMPT,
            expert=EXPERT_NAME,
            participant="col2",
            condition="control",
            proficiency=3,
            sim=True,
            strict_collisions=True,
        )
    assert info.value.exit_code == ExitCode.COLLISION
    recs = (world / "novice-col2" / "journal.jsonl").read_text().splitlines()
    assert [json.loads(r)["text"] for r in recs] == ["practice"]
