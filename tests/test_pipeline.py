"""learn_motion end to end on synthetic demonstrations, its errors, outliers and score()."""

from __future__ import annotations

import json

import numpy as np
import pytest

from baxter_tutor.common.errors import LearningError
from baxter_tutor.learning.metrics import dtw_rmse
from baxter_tutor.learning.pipeline import PIECE_NOISE, learn_motion, score
from baxter_tutor.learning.synthetic import random_script, simulate
from baxter_tutor.robot.trajectory import Trajectory

SCRIPT = [
    ((1,), (-1,), 1.2),
    ((3,), (1,), 1.0),
    ((0, 1), (1, -1), 0.8),
    ((5,), (1,), 0.7),
    ((3,), (-1,), 1.0),
    ((1,), (1,), 0.9),
]


@pytest.fixture(scope="module")
def demos():
    return [simulate(SCRIPT, seed=s, speed_jitter=0.05)[0] for s in range(4)]


def test_learned_motion_has_the_demonstrations_structure(demos):
    lm = learn_motion(demos, names=[f"d{i}.csv" for i in range(4)])
    L = lm.trajectory
    assert L.joint_names == tuple(f"left_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2"))
    assert L.times[0] == 0 and np.allclose(np.diff(L.times), 0.01)
    assert L.n_steps == demos[lm.medoid].n_steps
    assert lm.spread.shape == L.positions.shape and np.all(lm.spread >= 0)
    assert lm.distances.shape == (4,) and lm.outliers == []
    moving = [s for s in lm.segments if s.moving]
    assert [s.description for s in moving] == [
        "s1 up",
        "e1 bends",
        "s0 out, s1 up",
        "w1 pitches down",
        "e1 straightens",
        "s1 down",
    ]
    # as many subtasks as each demonstration shows
    from baxter_tutor.learning.segmentation import segment_trajectory

    assert len(lm.segments) == len(segment_trajectory(demos[lm.medoid])) == 13
    js = json.loads(json.dumps(lm.summary_json()))
    assert js["n_segments"] == len(lm.segments) and js["medoid"] == f"d{lm.medoid}.csv"


def test_learned_motion_is_closer_to_the_truth_than_a_demo(demos):
    clean, _ = simulate(SCRIPT, seed=0, speed_jitter=0.0, noise=0.0, pause=(0.65, 0.65))
    lm = learn_motion(demos)
    err_l = dtw_rmse(lm.trajectory, clean)
    err_demo = np.mean([dtw_rmse(d, clean) for d in demos])
    assert err_l < err_demo


def test_outlier_demonstration_is_named_and_can_be_excluded(demos):
    other = simulate(random_script(np.random.default_rng(9), 6), seed=9)[0]
    names = ["a.csv", "b.csv", "c.csv", "other.csv"]
    lm = learn_motion([*demos[:3], other], names=names)
    assert [o.name for o in lm.outliers] == ["other.csv"]
    rep = lm.outliers[0]
    assert rep.ratio > 2.5 and rep.index == 3
    # exactly its distance over the median of the three others' (not of all four)
    assert rep.distance == lm.distances[3]
    assert rep.ratio == pytest.approx(lm.distances[3] / np.median(lm.distances[:3]), rel=1e-12)
    assert (
        rep.message.startswith("other.csv is ") and "further from the learned motion" in rep.message
    )
    cleaned = learn_motion([*demos[:3], other], names=names, exclude_outliers=True)
    assert cleaned.excluded == ["other.csv"] and cleaned.used == (0, 1, 2)
    assert cleaned.distances.max() < lm.distances[:3].max()


def test_outlier_ratio_is_the_distance_over_the_median_of_the_others():
    """The exact ratio: a demonstration's distance over the median of the *other*
    demonstrations' distances. With 1, 2, 3, 10 rad the others' median is 2, so the last is
    5.0x (a median over all four, itself included, would say 4.0x)."""
    from baxter_tutor.learning.pipeline import _outliers

    names = ["a", "b", "c", "d"]
    [rep] = _outliers(np.array([1.0, 2.0, 3.0, 10.0]), names, [0, 1, 2, 3], 2.5)
    assert rep.name == "d" and rep.ratio == 5.0 and rep.distance == 10.0
    assert "5.0x further" in rep.message and "(10.000 vs 2.000 rad)" in rep.message
    # 2.5 is not above 2.5: the threshold is strict
    assert _outliers(np.array([2.0, 2.0, 2.0, 5.0]), names, [0, 1, 2, 3], 2.5) == []


def test_bad_inputs_give_clear_learning_errors(demos):
    with pytest.raises(LearningError, match="at least two demonstrations, got 1"):
        learn_motion(demos[:1])
    right = Trajectory(
        demos[1].times,
        demos[1].positions,
        tuple(n.replace("left", "right") for n in demos[1].joint_names),
    )
    with pytest.raises(LearningError, match="demo 2 has no left arm joints.*different arms"):
        learn_motion([demos[0], right])
    fewer = demos[1].select(["left_s0", "left_s1", "left_e0"])
    with pytest.raises(LearningError, match="different joint sets"):
        learn_motion([demos[0], fewer])
    still = Trajectory(
        demos[1].times, np.tile(demos[1].positions[0], (demos[1].n_steps, 1)), demos[1].joint_names
    )
    with pytest.raises(LearningError, match="demo 2 is a constant recording"):
        learn_motion([demos[0], still])
    short = demos[1].slice(0.0, 0.5)
    with pytest.raises(LearningError, match="too short"):
        learn_motion([demos[0], short])
    # both arms in the file but the right one moves: different arms
    both = Trajectory(
        demos[1].times,
        np.hstack([np.tile(demos[0].positions[0], (demos[1].n_steps, 1)), demos[1].positions]),
        demos[0].joint_names + right.joint_names,
    )
    with pytest.raises(LearningError, match="moves the right arm"):
        learn_motion([demos[0], both])


def test_score_reports_both_rmse_definitions(demos):
    a, g = demos[0], demos[1]
    out = score(a, g)
    js = json.loads(json.dumps(out))
    for key in ("time_normalised_rmse", "dtw_rmse"):
        assert set(js[key]) == {"overall", "per_joint"}
        assert set(js[key]["per_joint"]) == set(a.joint_names)
        per = np.array(list(js[key]["per_joint"].values()))
        assert js[key]["overall"] == pytest.approx(np.sqrt(np.mean(per**2)))
    assert js["dtw_rmse"]["overall"] <= js["time_normalised_rmse"]["overall"]
    assert score(a, a)["dtw_rmse"]["overall"] == 0.0
    assert out["time_normalised_rmse"]["overall"] == pytest.approx(a.rmse(g))
    with pytest.raises(LearningError, match="share no joint"):
        score(a.select(["left_s0"]), g.select(["left_s1"]))


@pytest.mark.parametrize("expert", ["E02", "E06"])
def test_segments_of_the_learned_motion_are_the_gold_inputs(expert):
    """L of a cohort expert has one segment per gold input and per pause (19), its moving
    segments follow the gold's 9 inputs in order, its boundaries meet the gold's mapped onto
    L, and no segment is still in a joint that moved."""
    from baxter_tutor.data import gold_spans
    from baxter_tutor.study.experts import cohort

    rec = next(r for r in cohort() if r.expert_id == expert)
    lm = learn_motion(list(rec.trajectories))
    L = lm.trajectory
    assert lm.velocity.shape == L.positions.shape
    assert len(lm.segments) == 19
    spans = gold_spans()
    gold_sets = [{f"left_{j}" for j in s.joints} for s in spans]
    moving = [set(s.moving) for s in lm.segments if s.moving]
    k = 0
    for m in moving:  # the gold's inputs appear in order among L's moving segments
        if k < len(gold_sets) and m == gold_sets[k]:
            k += 1
    assert k == 9
    assert _l_f1(lm) >= 0.8  # the cohort mean is tested below
    from baxter_tutor.learning.primitives import ActionPrimitives

    # the classification itself (before the projection makes still joints exactly still):
    # no segment is called still in a joint that the average moves there by more than the
    # noise (a piece that moves less than the demonstrations' spread is merged away)
    raw = learn_motion(list(rec.trajectories), project=False)
    band = ActionPrimitives().fit(raw.velocity).stationary_band()
    for s in raw.segments:
        a, b = round(s.start * 100), round(s.end * 100)
        noise = np.maximum(PIECE_NOISE * raw.spread[a : b + 1].max(axis=0), 0.03)
        for j, (c, d) in enumerate(zip(s.classes, s.displacement, strict=True)):
            if c == 2:
                assert abs(d) <= band[j] * s.duration + noise[j]


def _l_f1(lm) -> float:
    """F1 (0.2 s) of L's change points against the gold's input boundaries mapped onto L."""
    from baxter_tutor.data import gold_spans, gold_trajectory
    from baxter_tutor.learning.evaluation import change_point_f1, interior, map_boundaries
    from baxter_tutor.learning.segmentation import change_points

    spans = gold_spans()
    L = lm.trajectory
    mapped = map_boundaries(
        gold_trajectory().arm("left").positions,
        L.positions,
        [round(s.start * 100) for s in spans],
        [round(s.end * 100) for s in spans],
    )
    return change_point_f1(change_points(lm.segments), interior(mapped, L.start, L.end), 0.2).f1


def test_learned_motions_boundaries_meet_the_gold_over_the_cohort():
    """Over all nine cohort experts, L's change points meet the gold's inputs (mapped onto L)
    with a mean F1 of at least 0.9 at 0.2 s (docs/learning.md, "Quality on the cohort")."""
    from baxter_tutor.study.experts import cohort

    f1 = [_l_f1(learn_motion(list(r.trajectories))) for r in cohort()]
    assert float(np.mean(f1)) >= 0.9, f1


@pytest.mark.slow  # tslearn's numba compilation, paid once per process
def test_tslearn_averaging_is_a_reference_through_the_same_pipeline(demos):
    """``averaging="tslearn"``: tslearn's DBA of the same series; segments, projection and
    spread computed as for ours, and the two learned motions close to each other."""
    ours = learn_motion(demos[:3])
    ref = learn_motion(demos[:3], averaging="tslearn")
    assert ref.medoid in (0, 1, 2) and ref.spread.shape == ref.trajectory.positions.shape
    assert [s.moving for s in ref.segments if s.moving] == [
        s.moving for s in ours.segments if s.moving
    ]
    assert dtw_rmse(ref.trajectory, ours.trajectory) < 0.02
    with pytest.raises(LearningError, match="unknown averaging"):
        learn_motion(demos, averaging="mean")
