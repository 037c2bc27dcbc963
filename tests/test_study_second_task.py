"""Any task, end to end: the second bundled task "Hello, please listen to me", from an expert
session (simulated demonstrations, its own gold standard, the simulated expert answering from
it) to a novice's retention score against that gold. Nothing here is "Hello, please"."""

from __future__ import annotations

import json

import pytest

from baxter_tutor.common.errors import BaxterTutorError
from baxter_tutor.data import load_task_script, task_name, task_script_path
from baxter_tutor.robot.control_script import run_control_script
from baxter_tutor.session.expert import ExpertSession
from baxter_tutor.session.novice import load_expert_task
from baxter_tutor.study.experts import simulate_expert
from baxter_tutor.study.novices import SimulatedNovice
from baxter_tutor.study.oracle import OracleExpert, complete_expert_session, oracle_for_session
from baxter_tutor.study.teaching import STUDY_START, _Clock, make_expert_session
from baxter_tutor.study.teaching import simulate_participant as run_participant

KEY = "hello-please-listen-to-me"


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    root = tmp_path_factory.mktemp("listen")
    script = load_task_script(KEY)
    demos = [d.trajectory for d in simulate_expert(script, n_demos=2, skill=0.85, seed=3)]
    make_expert_session(
        root,
        "listen-expert",
        demos=demos,
        gold=task_script_path(KEY),
        task=task_name(KEY),
        parts=script.parts,
    )
    return root, script


def test_the_gold_has_repeated_subtasks_and_four_parts():
    script = load_task_script(KEY)
    labels = [i.label for i in script.inputs]
    assert len(labels) == 20 and script.parts == ("Hello", "Please", "Listen", "Me")
    assert labels.count("curl the fingers") == 2 and labels.count("open the fingers") == 2
    assert labels.count("sweep the hand down to the chest") == 2  # in Please and in Me
    traj, _ = run_control_script(script)
    assert traj.duration == pytest.approx(35.1, abs=0.05)


def test_expert_session_keeps_its_gold_and_repeats(world):
    root, script = world
    with ExpertSession.open("listen-expert", root=root) as s:
        assert s.finished and s.hierarchy.task == "Hello, please listen to me"
        assert s.gold is not None and s.gold.file == "gold.ctl" and s.gold.script == script
        kinds = [m["kind"] for m in s.hierarchy.motions_in_order()]
        assert "repeat" in kinds  # the green boxes: a label the robot already knew
        parts = {m["part"] for m in s.hierarchy.motions_in_order()}
        assert {"Listen", "Me"} <= parts


def test_novice_retention_score_against_the_tasks_gold(world):
    root, script = world
    task = load_expert_task("listen-expert", root)
    assert task.source == "gold.ctl" and len(task.reference_subtasks) == 20
    assert task.reference.duration == pytest.approx(35.1, abs=0.05)
    nov = SimulatedNovice("L01", 4, 2, start_pose=task.reference.positions[0])
    out = run_participant(
        root,
        nov,
        "semantic",
        _Clock(STUDY_START),
        expert="listen-expert",
        practice_rounds=1,
        gap_days=3.0,
    )
    assert out["gap_days"] == pytest.approx(3.0)
    scores = json.loads((root / "novice-L01-retention" / "scores.json").read_text())
    perf = scores["performance"]["score"]
    assert scores["reference"] == "gold.ctl" and scores["phase"] == "retention"
    assert perf["gold_duration"] == pytest.approx(35.1, abs=0.05)
    keys = [st["key"] for st in perf["subtasks"]]
    assert len(keys) == 20 and "curl the fingers #2" in keys
    assert 0 < perf["rmse_dtw"] < 2


def test_without_a_gold_novices_are_scored_on_the_semantic_motion_and_the_oracle_says_why(
    world, tmp_path
):
    root, script = world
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
