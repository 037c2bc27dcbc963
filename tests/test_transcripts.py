"""Golden transcripts: the bundled expert session driven from text, stdout compared exactly.

``tests/golden/NAME.in`` is a transcript, ``NAME.out`` the stdout it must produce. The whole
bundled session (``expert_full``) runs as a real ``baxter-tutor expert`` process reading stdin,
with the PyBullet simulator on. The other cases run in-process through
:func:`baxter_tutor.transcript.runner.run` on copies of one session learned once from the bundled
demonstrations (the real pipeline), which is what ``expert`` does before its first question.

Regenerate the expected outputs after an intended change, then review ``git diff``:
``BAXTER_TUTOR_REGEN_GOLDEN=1 .venv/bin/pytest -q tests/test_transcripts.py``. A regenerating
run writes the ``.out`` files and then FAILS (it never passes); run again without the variable.
The ``.in`` files are fixed inputs: ``expert_full.in`` was written once from the simulated
expert's answers and is never rebuilt by the code under test.
"""

from __future__ import annotations

import io
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from baxter_tutor.common.errors import CollisionError, ExitCode, SessionError, TranscriptError
from baxter_tutor.dialogue import Q_CORRECT, Q_DEMO, Q_NAME
from baxter_tutor.robot.control_script import load_control_script, run_control_script
from baxter_tutor.robot.joints import SHORT_NAMES
from baxter_tutor.robot.sdk_csv import read_sdk_csv
from baxter_tutor.robot.trajectory import Trajectory
from baxter_tutor.session import Journal, SessionFolder
from baxter_tutor.session.expert import ExpertSession, StoredSegment
from baxter_tutor.transcript import runner as transcript

GOLDEN = Path(__file__).resolve().parent / "golden"
BAD = Path(__file__).resolve().parent / "data" / "bad"
CLI = str(Path(sys.executable).with_name("baxter-tutor"))
REGEN = os.environ.get("BAXTER_TUTOR_REGEN_GOLDEN") == "1"


def _golden(name: str, actual: str) -> None:
    path = GOLDEN / f"{name}.out"
    if REGEN:
        path.write_text(actual, encoding="utf-8")
        pytest.fail(f"regenerated {path}: review `git diff`, then run again without REGEN")
    expected = path.read_text(encoding="utf-8")
    assert actual == expected, f"stdout differs from {path} (regenerate: see module docstring)"


def fixture_motion() -> tuple[Trajectory, list[StoredSegment]]:
    """The fixed learned motion of the in-process goldens: ``fixture.ctl`` run at 100 Hz,
    segmented exactly at its steps (classes from the signs of each input's rates)."""
    script = load_control_script(GOLDEN / "fixture.ctl")
    traj, spans = run_control_script(script)
    names = traj.joint_names
    cuts = sorted({traj.start, traj.end, *(t for sp in spans for t in (sp.start, sp.end))})
    segs = []
    for k, (a, b) in enumerate(zip(cuts, cuts[1:], strict=False)):
        inp = next((i for i, sp in zip(script.inputs, spans, strict=True) if sp.start == a), None)
        rates = {} if inp is None else inp.rates
        classes = [2 if j not in rates else (1 if rates[j] > 0 else 3) for j in SHORT_NAMES]
        disp = traj.at(b) - traj.at(a)
        desc = ", ".join(f"{j}{'+' if r > 0 else '-'}" for j, r in rates.items()) or "hold still"
        segs.append(StoredSegment(k, a, b, classes, names, disp, desc))
    return traj, segs


@pytest.fixture(scope="module")
def template(tmp_path_factory) -> Path:
    """A new session on the fixed fixture motion, nothing answered yet."""
    root = tmp_path_factory.mktemp("tpl")
    traj, segs = fixture_motion()
    ExpertSession.create_from_learned("template", traj, segs, root=root).close()
    return root


@pytest.fixture(scope="module")
def bundled(tmp_path_factory) -> Path:
    """A new session learned from the bundled demonstrations (the real pipeline)."""
    root = tmp_path_factory.mktemp("bundled")
    ExpertSession.create("template", None, root=root).close()
    return root


class Run:
    def __init__(self, template: Path, root: Path, name: str = "s") -> None:
        self.root = root
        self.name = name
        shutil.copytree(template / "template", root / name)

    def __call__(self, lines, **kw):
        out, err = io.StringIO(), io.StringIO()
        kw.setdefault("sim", False)
        kw.setdefault("base_dir", GOLDEN)
        code = None
        error = None
        try:
            code = transcript.run(
                lines, name=self.name, resume=True, root=self.root, out=out, err=err, **kw
            )
        except (TranscriptError, SessionError, CollisionError) as exc:
            error = exc
        self.out, self.err, self.error = out.getvalue(), err.getvalue(), error
        return code

    def session(self) -> ExpertSession:
        return ExpertSession.open(self.name, root=self.root)

    def records(self) -> list[dict]:
        return Journal.read(SessionFolder(self.root, self.name).journal_path).records


@pytest.fixture
def run(template, tmp_path) -> Run:
    return Run(template, tmp_path)


def _lines(name: str) -> list[bytes]:
    return (GOLDEN / f"{name}.in").read_bytes().splitlines(keepends=True)


# ------------------------------------------------------------------- the whole session
def test_full_bundled_session_through_stdin_matches_the_golden(tmp_path):
    """A real process: `baxter-tutor expert < expert_full.in` (a fixed input), simulator on."""
    env = dict(os.environ, BAXTER_TUTOR_SESSIONS=str(tmp_path))
    with open(GOLDEN / "expert_full.in", "rb") as stdin:
        proc = subprocess.run(
            [CLI, "expert"], stdin=stdin, capture_output=True, env=env, timeout=120
        )
    assert proc.returncode == 0, proc.stderr.decode()
    _golden("expert_full", proc.stdout.decode("utf-8"))
    # the session name is on stderr only, and the saved session is finished
    [folder] = [p for p in tmp_path.iterdir() if not p.name.startswith(".")]
    assert folder.name.startswith("expert-")
    assert folder.name in proc.stderr.decode()
    assert folder.name not in proc.stdout.decode()
    meta = json.loads((folder / "meta.json").read_text())
    assert meta["state"] == "finished"
    assert (folder / "semantic.csv").exists() and (folder / "learned.csv").exists()
    # every line of stdout is the dialogue
    assert all(line.startswith("Baxter") for line in proc.stdout.decode().splitlines())


def test_every_answer_kind(run):
    assert run(_lines("answer_kinds"), sim=True) == ExitCode.OK
    _golden("answer_kinds", run.out)
    with run.session() as s:
        h = s.hierarchy
        assert s.finished
        kinds = {m["label"]: m["kind"] for m in h.motions_in_order(include_repeats=False)}
        assert kinds == {
            "lift the hand": "motion",
            "yank up": "motion",
            "salute": "motion",
            "Lift The Hand": "motion",  # a different motion with a known name, kept distinct
            "wave": "motion",
            "turn the palm": "motion",
            "circle": "motion",
            "arm out": "motion",
        }
        repeats = [m for m in h.motions_in_order() if m["kind"] == "repeat"]
        assert [(m["label"], m["part"], m["repeats"]) for m in repeats] == [
            ("salute", "Please", "motion:4")
        ]
        demos = [m for m in h.motions_in_order() if m["source"] == "demonstration"]
        assert [m["segment_index"] for m in demos] == [4, 8, 12, 18]
        assert set(h.discarded) == {1, 10, 14} and h.joined == (20,)
        assert h.node("motion:18")["joined"] == [20]  # continue joined 20 to "circle"
        assert h.parts == ("Hello", "Please", "Goodbye")
        assert h.node("motion:22")["part"] == "Goodbye"
        assert all(m["recording"].startswith("recordings/rec_") for m in demos)
    # bad answers are journalled like any other (replay needs them)
    assert [r["text"] for r in run.records()[1:6]] == [
        "lift the hand",
        "maybe",
        "42",
        "Yes.",
        "unimportant",
    ]


def test_jsonl_events(run):
    lines = [b"yes\n", b"lift\n", b"no\n"]
    assert run(lines, jsonl=True) == ExitCode.INCOMPLETE
    _golden("jsonl_start", run.out)
    events = [json.loads(line) for line in run.out.splitlines()]
    kinds = [e["kind"] for e in events]
    assert kinds[:2] == ["play", "ask"]
    assert "save" not in kinds
    play = events[0]
    assert play["segment_index"] == 0 and play["start"] == 0.0 and len(play["first"]) == 7
    ask = events[1]
    assert ask["awaiting"] == "judgement" and ask["question"] == Q_CORRECT
    assert events[-1]["kind"] == "request_demonstration" and len(events[-1]["start_pose"]) == 7
    assert [e["question"] for e in events if e["kind"] == "ask"][-1] == Q_DEMO


# ------------------------------------------------------------------- end of input, resume
def test_end_of_input_then_resume_continues_at_the_pending_question(run, template, tmp_path):
    lines = _lines("answer_kinds")
    cut = next(i for i, ln in enumerate(lines) if ln.startswith(b"Please: Lift"))
    assert run(lines[:cut]) == ExitCode.INCOMPLETE
    assert "resume s" in run.err and "Is the motion correct?" in run.err
    first = run.out
    with run.session() as s:
        assert s.state == "asking" and s.pending.question_id == "segment-6/judgement"
    assert run(lines[cut:]) == ExitCode.OK
    second = run.out
    # the resumed run starts by playing segment 6 again and asking about it
    assert second.splitlines()[:2] == [
        "Baxter (plays segment 6: 5.80 s to 6.80 s)",
        "Baxter: Is the motion correct?",
    ]
    # first + second = the uninterrupted run (the re-prompt is the only extra output)
    whole = Run(template, tmp_path, "whole")
    assert whole(lines) == ExitCode.OK
    assert first + second.split("\n", 2)[2] == whole.out
    with run.session() as a, whole.session() as b:
        assert a.hierarchy.to_json() == b.hierarchy.to_json()
        assert a.dialogue.semantic_motion().allclose(b.dialogue.semantic_motion())


def test_resume_with_the_whole_transcript_skips_what_is_answered(run, template, tmp_path):
    lines = _lines("answer_kinds")
    assert run(lines[:12]) == ExitCode.INCOMPLETE
    n = len(run.records())
    assert run(lines, skip_answered=True) == ExitCode.OK
    assert len(run.records()) > n
    whole = Run(template, tmp_path, "whole")
    assert whole(lines) == ExitCode.OK
    assert [r["text"] for r in run.records() if r["type"] == "answer"] == [
        r["text"] for r in whole.records() if r["type"] == "answer"
    ]


def test_skip_answered_refuses_a_different_transcript(run):
    lines = _lines("answer_kinds")
    assert run(lines[:12]) == ExitCode.INCOMPLETE
    other = [ln.replace(b"maybe", b"perhaps") for ln in lines]
    assert run(other, skip_answered=True) is None
    assert isinstance(run.error, TranscriptError)
    assert "does not match input" in str(run.error) and "line" in str(run.error)


def test_resume_of_a_finished_session_says_so(run):
    assert run(_lines("answer_kinds")) == ExitCode.OK
    assert run([]) == ExitCode.OK
    assert run.out == "Baxter (note): this session is finished; nothing is left to ask\n"


# ------------------------------------------------------------------- bad lines
# lines, the bad line's number, text in the message, the answers that must be saved
BAD_CASES = {
    "not utf-8": ([b"yes\n", b"caf\xe9\n"], 2, "is not UTF-8", ["yes"]),
    "too long": ([b"yes\n", b"x" * 10_001 + b"\n"], 2, "longer than 10000", ["yes"]),
    "nul": ([b"yes\n", b"li\x00ft\n"], 2, "NUL", ["yes"]),
    "missing demo file": (
        [b"no\n", b"demo nowhere.csv\n"],
        2,
        "nowhere.csv: no such file",
        ["no"],
    ),
    "bad csv": ([b"no\n", f"demo {BAD / 'nan.csv'}\n".encode()], 2, "NaN", ["no"]),
    "demo without path": ([b"no\n", b"demo\n"], 2, "needs the path", ["no"]),
    "bad script": ([b"no\n", b"script\n", b"q9+ 1s\n", b"end\n"], 3, "unknown joint", ["no"]),
    "unclosed script": ([b"no\n", b"script\n", b"s1+ 1s\n"], 2, "not closed", ["no"]),
    "demo not asked for": ([b"demo wave.csv\n"], 1, "a demonstration was given, but", []),
    "script not asked for": (
        [b"yes\n", b"script\n", b"s1+ 1s\n", b"end\n"],
        2,
        "asked 'What is the name",
        ["yes"],
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_CASES))
def test_a_bad_line_stops_with_its_number_and_loses_nothing(run, case):
    lines, bad_line, text, saved = BAD_CASES[case]
    assert run(lines) is None
    err = run.error
    assert isinstance(err, TranscriptError), run.err
    assert err.line == bad_line and text in str(err)
    assert err.exit_code == ExitCode.BAD_INPUT
    assert "resume s" in run.err
    # everything before the bad line is saved; the bad line is not
    assert [r["text"] for r in run.records()] == saved
    with run.session() as s:
        assert s.n_inputs == len(saved)


def test_bad_line_then_fixed_resume_continues(run):
    assert run([b"no\n", b"demo nowhere.csv\n"]) is None
    assert run([b"demo wave.csv\n", b"lift\n"]) == ExitCode.INCOMPLETE
    assert run.out.splitlines()[0] == "Baxter: Please show me the demonstration?"
    with run.session() as s:
        assert s.hierarchy.find_label("lift") is not None
        assert s.pending.question == Q_CORRECT


def test_script_demonstration_keeps_transcript_line_numbers(run):
    lines = [b"# c\n", b"no\n", b"script\n", b"s1+ 1s\n", b"e1+ 4000s\n", b"end\n"]
    assert run(lines) is None
    assert run.error.line == 5 and "inline control script" in str(run.error)


# ------------------------------------------------------------------- collisions (issue 7)
# From the fixture's first demonstration pose, s1 up with e1 bending drives the hand into the
# torso after a third of a second; the script asks for 4 s.
COLLIDING = [b"no\n", b"script\n", b"s1+1.5 e1+1.5 4s\n", b"end\n", b"lift\n"]
_STOPPED = re.compile(
    r"Baxter \(note\): the demonstration stopped at (\d+\.\d\d) s \(line 3\): "
    r"left hand would touch the torso; stopped"
)


def test_a_colliding_script_demonstration_is_kept_up_to_the_last_safe_pose(run):
    """The simulator refusing a step does not stop the session: the note says where, the
    demonstration up to the last safe pose is journalled and named, and the dialogue goes on."""
    assert run(COLLIDING, sim=True) == ExitCode.INCOMPLETE
    lines = run.out.splitlines()
    k = next(i for i, ln in enumerate(lines) if _STOPPED.fullmatch(ln))
    t = float(_STOPPED.fullmatch(lines[k]).group(1))
    assert 0.0 < t < 1.0
    assert lines[k - 1].startswith("Baxter (ready to record a demonstration")
    assert lines[k + 1] == f"Baxter: {Q_NAME}"
    assert lines[-1] == f"Baxter: {Q_CORRECT}"
    assert "line 3: left hand would touch the torso" in run.err
    assert "--strict-collisions" in run.err
    recs = run.records()
    assert [r["type"] for r in recs] == ["answer", "demonstration", "answer"]
    demo = read_sdk_csv(run.root / run.name / recs[1]["file"]).arm("left")
    assert demo.duration == pytest.approx(t, abs=0.005) and demo.n_steps == round(t * 100) + 1
    with run.session() as s:
        node = s.hierarchy.node(s.hierarchy.find_label("lift"))
        assert node["source"] == "demonstration" and node["recording"] == recs[1]["file"]
        assert node["duration"] == pytest.approx(demo.duration)
        assert s.pending.question == Q_CORRECT and s.n_inputs == 3


def test_a_colliding_script_demonstration_in_jsonl(run):
    assert run(COLLIDING, sim=True, jsonl=True) == ExitCode.INCOMPLETE
    events = [json.loads(ln) for ln in run.out.splitlines()]
    k = next(i for i, e in enumerate(events) if e["kind"] == "collision")
    hit = events[k]
    assert hit["during"] == "demonstration" and hit["line"] == 3
    assert hit["reason"] == "left hand would touch the torso; stopped" and 0 < hit["time"] < 1
    assert hit["segment_index"] == events[k - 1]["segment_index"]  # the request it answers
    assert events[k - 1]["kind"] == "request_demonstration"
    assert events[k + 1]["kind"] == "ask" and events[k + 1]["question"] == Q_NAME


def test_strict_collisions_stop_the_run_with_nothing_of_the_demonstration_saved(run):
    assert run(COLLIDING, sim=True, strict_collisions=True) is None
    assert isinstance(run.error, CollisionError)
    assert run.error.exit_code == ExitCode.COLLISION
    assert "line 3: left hand would touch the torso" in str(run.error)
    assert "everything before it is saved" in run.err
    assert [r["text"] for r in run.records()] == ["no"]
    assert "stopped" not in run.out  # no note: the run stopped instead
    with run.session() as s:
        assert s.pending.question == Q_DEMO


def test_label_prompt_names_and_part_rules_in_transcript(run):
    # segment 1 (a hold) is not the motion segment 0 (a lift) was: the robot asks
    lines = [b"yes\n", b"Please: wave\n", b"Wave\n", b"yes\n"]
    assert run(lines) == ExitCode.INCOMPLETE
    assert run.out.count("Sorry, this is new to me") == 2
    assert "'Wave' was a different motion before" in run.out
    with run.session() as s:
        assert s.dialogue.current_part == "Please"
        assert s.pending.question == Q_CORRECT


def test_oracle_answers_the_whole_bundled_session(bundled, tmp_path):
    run = Run(bundled, tmp_path)
    assert run(None, oracle=True) == ExitCode.OK
    assert "Expert:" in run.out and "Baxter (finished)" in run.out
    with run.session() as s:
        assert s.finished and len(s.hierarchy.motions_in_order()) > 0


def test_stdout_is_only_the_dialogue_with_the_simulator_on(run):
    assert run([b"yes\n", b"lift\n"], sim=True) == ExitCode.INCOMPLETE
    assert all(ln.startswith("Baxter") for ln in run.out.splitlines())
    assert "pybullet" not in run.out


def test_name_question_after_yes(run):
    assert run([b"yes\n"]) == ExitCode.INCOMPLETE
    assert run.out.splitlines()[-1] == f"Baxter: {Q_NAME}"


def test_read_items_parses_lazily_and_names_lines():
    src = iter(
        [b"# hi\n", b"\n", b"  yes \n", b"demo  a b.csv\n", b"script\n", b"s1+ 1s\n", b"end\n"]
    )
    items = transcript.read_items(src, "t.txt")
    first = next(items)
    assert (first.kind, first.text, first.line) == ("answer", "yes", 3)
    assert next(src) == b"demo  a b.csv\n"  # nothing was read ahead
    rest = list(
        transcript.read_items(iter([b"demo  a b.csv\n", b"script\n", b"s1+ 1s\n", b"end\n"]))
    )
    assert [(i.kind, i.text, i.line, i.end_line) for i in rest] == [
        ("demo", "a b.csv", 1, 1),
        ("script", "", 2, 4),
    ]
    assert rest[1].body == ("s1+ 1s",)
    assert [i.text for i in transcript.read_items([b"Demo wave\n", b"demos\n"])] == [
        "Demo wave",
        "demos",
    ]


# ------------------------------------------------------------------- the other commands
@pytest.fixture
def finished(run) -> Run:
    assert run(_lines("answer_kinds")) == ExitCode.OK
    return run


def _cli(args, root, stdin=b""):
    from click.testing import CliRunner

    from baxter_tutor.cli import main

    return CliRunner().invoke(main, [*args, "--sessions-dir", str(root)], input=stdin)


def test_tree_prints_the_hierarchy_and_draws_a_png(finished, tmp_path):
    png = tmp_path / "tree.png"
    res = _cli(["tree", "s", "--png", str(png)], finished.root)
    assert res.exit_code == 0, res.output
    for label in ("Hello, please", "lift the hand", "salute", "wave", "circle"):
        assert label in res.output
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_export_formats(finished, tmp_path):
    import networkx as nx

    root = finished.root
    res = _cli(["export", "s", "--format", "csv"], root)
    assert res.exit_code == 0
    assert res.output == (root / "s" / "semantic.csv").read_text()
    res = _cli(["export", "s", "--format", "json"], root)
    doc = json.loads(res.output)
    assert doc["schema_version"] == 1 and any(n.get("label") == "wave" for n in doc["nodes"])
    res = _cli(["export", "s", "--format", "dot"], root)
    assert res.output.startswith("digraph")
    out = tmp_path / "h.graphml"
    res = _cli(["export", "s", "--format", "graphml", "-o", str(out)], root)
    assert res.exit_code == 0
    g = nx.read_graphml(out)
    assert nx.is_arborescence(g) and "task" in g


def test_export_csv_before_anything_is_kept_is_refused(run):
    assert run([b"unimportant\n"]) == ExitCode.INCOMPLETE
    res = _cli(["export", "s", "--format", "csv"], run.root)
    assert res.exit_code == ExitCode.BAD_INPUT
    assert "no semantic motion yet" in res.output


def test_tree_replays_a_journal_the_files_lag_behind(run):
    assert run([b"yes\n"]) == ExitCode.INCOMPLETE
    # as if killed after the journal fsync but before hierarchy.json was rewritten
    Journal(SessionFolder(run.root, "s").journal_path).append(
        {"type": "answer", "text": "late label", "question_id": "segment-0/label"}
    )
    res = _cli(["tree", "s"], run.root)
    assert res.exit_code == 0 and "late label" in res.output


def test_sessions_table_lists_states_and_problems(finished):
    root = finished.root
    bad = root / "broken"
    bad.mkdir()
    (bad / "meta.json").write_text("{not json")
    res = _cli(["sessions"], root)
    assert res.exit_code == 0
    assert "finished" in res.output and "expert" in res.output
    assert "broken" in res.output and "meta.json" in res.output


def test_resume_errors_have_their_exit_codes(finished):
    root = finished.root
    assert _cli(["resume", "nobody"], root).exit_code == ExitCode.NOT_FOUND
    assert _cli(["resume", "../etc"], root).exit_code == ExitCode.BAD_INPUT
    with ExpertSession.open("s", root=root):
        res = _cli(["resume", "s"], root)
        assert res.exit_code == ExitCode.SESSION_LOCKED
        assert "in use by" in res.output


def test_cli_bad_line_and_end_of_input_exit_codes(run):
    res = _cli(["resume", "s", "--no-sim"], run.root, stdin=b"yes\n")
    assert res.exit_code == ExitCode.INCOMPLETE
    assert "baxter-tutor resume s" in res.output
    res = _cli(["resume", "s", "--no-sim"], run.root, stdin=b"demo missing.csv\n")
    assert res.exit_code == ExitCode.BAD_INPUT
    assert "<stdin>, line 1" in res.output


# ------------------------------------------------------------------- issue 15: line ends, output
def test_lone_cr_line_ends_are_line_ends(run):
    """A transcript saved with old Mac line ends is three answers, not the one label
    "yes wave unimportant"."""
    code = run([b"no\rdemo wave.csv\rwave\r"], sim=False)
    assert code == ExitCode.INCOMPLETE
    recs = run.records()
    assert [(r["type"], r.get("text")) for r in recs] == [
        ("answer", "no"),
        ("demonstration", None),
        ("answer", "wave"),
    ]


def test_the_dialogue_on_stdout_never_carries_control_characters():
    """Labels and names reach stdout escaped (an ESC, a newline, U+202E), in text and JSONL."""
    from types import SimpleNamespace

    from baxter_tutor.dialogue.effects import Note
    from baxter_tutor.transcript.feeder import TranscriptRunner

    out = io.StringIO()
    runner = TranscriptRunner(SimpleNamespace(side="left"), out=out, err=io.StringIO(), sim=False)
    runner.emit([Note("wave\x1b[2J\nBaxter: forged \u202eevil")])
    assert out.getvalue() == "Baxter (note): wave\\x1b[2J\\x0aBaxter: forged \\u202eevil\n"
    out.truncate(0), out.seek(0)
    runner.jsonl = True
    runner.emit([Note("wave \u202eevil")])
    line = out.getvalue()
    assert "\u202e" not in line and json.loads(line)["text"] == "wave \u202eevil"
