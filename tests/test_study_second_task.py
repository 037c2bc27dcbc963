"""Any task, end to end: ``baxter-tutor experiment teaching --task hello-please-listen-to-me``
(the second bundled task) run as a user runs it, one novice per group: the expert session it
makes (simulated demonstrations of that task's gold standard, the simulated expert answering
from it), the study's own runner, both groups' day-1 and retention scores against that gold,
the report and the printed protocol naming the task. Nothing here is "Hello, please", and the
checks fail if the first task is taught instead."""

from __future__ import annotations

import csv
import json

import pytest
from click.testing import CliRunner

from baxter_tutor.cli import main
from baxter_tutor.common.errors import BaxterTutorError
from baxter_tutor.data import gold_trajectory, load_task_script, task_name
from baxter_tutor.learning.metrics import dtw_rmse
from baxter_tutor.robot.control_script import run_control_script
from baxter_tutor.robot.sdk_csv import read_sdk_csv
from baxter_tutor.session.expert import ExpertSession
from baxter_tutor.session.novice import load_expert_task
from baxter_tutor.study.experts import simulate_expert
from baxter_tutor.study.oracle import OracleExpert, complete_expert_session, oracle_for_session
from baxter_tutor.study.report import TIDY_CSV
from baxter_tutor.study.teaching import EXPERT_NAME

KEY = "hello-please-listen-to-me"


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    """The command with the second task, 1 + 1 novices, one practice round (lean); returns
    the sessions folder, the task's script, the printed JSON and the tidy rows."""
    out = tmp_path_factory.mktemp("listen") / "out"
    args = ["experiment", "teaching", "--task", KEY, "--semantic", "1", "--control", "1"]
    args += ["--seed", "2", "--practice-rounds", "1", "--workers", "1", "--power-reps", "50"]
    res = CliRunner().invoke(main, [*args, "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    with (out / TIDY_CSV).open(newline="") as f:
        rows = list(csv.DictReader(f))
    return out / "sessions", load_task_script(KEY), doc, rows


@pytest.fixture(scope="module")
def golds():
    """The second task's gold and the first task's, over the left arm's joints."""
    listen, _ = run_control_script(load_task_script(KEY))
    names = [n for n in listen.joint_names if n.startswith("left_")]
    return listen.select(names), gold_trajectory().select(names)


def test_the_gold_has_repeated_subtasks_and_four_parts():
    script = load_task_script(KEY)
    labels = [i.label for i in script.inputs]
    assert len(labels) == 20 and script.parts == ("Hello", "Please", "Listen", "Me")
    assert labels.count("curl the fingers") == 2 and labels.count("open the fingers") == 2
    assert labels.count("sweep the hand down to the chest") == 2  # in Please and in Me
    traj, _ = run_control_script(script)
    assert traj.duration == pytest.approx(35.1, abs=0.05)


def test_expert_session_keeps_its_gold_and_repeats(world):
    root, script, _, _ = world
    with ExpertSession.open(EXPERT_NAME, root=root) as s:
        assert s.finished and s.hierarchy.task == "Hello, please listen to me"
        assert s.gold is not None and s.gold.file == "gold.ctl" and s.gold.script == script
        kinds = [m["kind"] for m in s.hierarchy.motions_in_order()]
        assert "repeat" in kinds  # the green boxes: a label the robot already knew
        parts = {m["part"] for m in s.hierarchy.motions_in_order()}
        assert {"Listen", "Me"} <= parts


def test_the_second_task_is_what_gets_taught(world, golds):
    root, _, doc, rows = world
    listen, hello = golds
    task = load_expert_task(EXPERT_NAME, root)
    assert task.task == "Hello, please listen to me" and task.source == "gold.ctl"
    assert task.reference.select(listen.joint_names).allclose(listen)
    assert doc["settings"]["n_semantic"] == doc["settings"]["n_control"] == 1
    assert doc["settings"]["practice_rounds"] == 1 and doc["problems"] == []
    assert {(r["participant"], r["session"]) for r in rows} == {
        (p, s) for p in ("S01", "C01") for s in ("day1", "retention")
    }
    # the printed protocol says which task was taught and against what it was scored
    steps = {a["name"]: a["value"] for a in doc["protocol"]}
    assert steps["task"] == "Hello, please listen to me (scored against gold.ctl)"
    assert steps["practice_rounds"] == 1
    # what each group was shown is the second task: the semantic novice its subtasks with the
    # Listen and Me labels, the control novice its whole learned motion
    sem = json.loads((root / "novice-S01" / "scores.json").read_text())
    ctl = json.loads((root / "novice-C01" / "scores.json").read_text())
    assert sem["shown"] == "subtasks" and ctl["shown"] == "whole task"
    assert {"Listen", "Me"} <= {st["part"] for st in sem["subtasks"]}
    assert "cup the hand at the ear" in {st["label"] for st in sem["subtasks"]}
    whole = read_sdk_csv(root / "novice-C01" / "whole.csv").arm("left")
    assert dtw_rmse(whole, listen) < 0.1 < dtw_rmse(whole, hello)


@pytest.mark.parametrize("phase", ["day1", "retention"])
@pytest.mark.parametrize(("pid", "condition"), [("S01", "semantic"), ("C01", "control")])
def test_both_groups_are_scored_against_the_second_tasks_gold(world, golds, pid, condition, phase):
    root, _, _, rows = world
    listen, hello = golds
    name = f"novice-{pid}" + ("-retention" if phase == "retention" else "")
    scores = json.loads((root / name / "scores.json").read_text())
    assert scores["condition"] == condition and scores["reference"] == "gold.ctl"
    perf = scores["performance"]
    assert perf["score"]["gold_duration"] == pytest.approx(35.1, abs=0.05)
    keys = [st["key"] for st in perf["score"]["subtasks"]]
    assert len(keys) == 20 and "curl the fingers #2" in keys
    # the reported figure is this attempt against this task's gold ...
    attempt = read_sdk_csv(root / name / perf["file"]).arm("left")
    row = next(r for r in rows if r["participant"] == pid and r["session"] == phase)
    assert row["condition"] == condition
    assert float(row["rmse_dtw"]) == pytest.approx(dtw_rmse(attempt, listen), rel=1e-3)
    # ... and the attempt is a performance of this task: closer to its gold than to the
    # first task's (time-normalised, which sees the 20 inputs' order and timing)
    assert attempt.rmse(listen) < 0.9 * attempt.rmse(hello)


def test_without_a_gold_novices_are_scored_on_the_semantic_motion_and_the_oracle_says_why(
    world, tmp_path
):
    _, script, _, _ = world
    demos = [d.trajectory for d in simulate_expert(script, n_demos=2, skill=0.9, seed=4)]
    with ExpertSession.create(
        "no-gold", demos, task=task_name(KEY), parts=script.parts, root=tmp_path
    ) as s:
        assert s.gold is None
        with pytest.raises(BaxterTutorError, match="--gold"):
            oracle_for_session(s)
        # answered by an expert who knows the motion (not stored with the session)
        gold, _ = run_control_script(script)
        s.start()
        complete_expert_session(
            s, OracleExpert(script, gold, learned=s.dialogue.learned_trajectory, seed=4)
        )
    task = load_expert_task("no-gold", tmp_path)
    assert task.source == "semantic motion" and task.reference is not None
    assert [r.label for r in task.reference_subtasks] == [t.label for t in task.subtasks]
    assert task.reference.duration == pytest.approx(task.whole.duration)
