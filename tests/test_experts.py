"""Simulated experts: determinism, the skill knob, truth that matches the motion, SDK quirks,
and the bundled data (regenerated here and compared byte for byte)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from baxter_tutor.data import (
    DEFAULT_SEED,
    DEMOS_DIR,
    default_demo_paths,
    default_demos,
    gold_trajectory,
    load_gold_script,
)
from baxter_tutor.learning.metrics import dtw_rmse
from baxter_tutor.robot.control_script import parse_control_script
from baxter_tutor.robot.joints import LOWER, POSES, SHORT_NAMES, UPPER
from baxter_tutor.robot.sdk_csv import SDK_HEADER, read_sdk_csv
from baxter_tutor.robot.sim import PyBulletArm
from baxter_tutor.study.experts import (
    COHORT_SEED,
    MIN_GAP,
    MIN_INPUT,
    SENSOR_NOISE,
    TrueInput,
    cohort,
    default_true_inputs,
    default_truth,
    simulate_demonstration,
    simulate_expert,
    true_boundaries,
    write_bundle,
)

TASK = ["left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1"]


@pytest.fixture(scope="module")
def gold_script():
    return load_gold_script()


def test_deterministic_per_seed(gold_script):
    a = simulate_demonstration(gold_script, skill=0.7, seed=5)
    b = simulate_demonstration(gold_script, skill=0.7, seed=5)
    c = simulate_demonstration(gold_script, skill=0.7, seed=6)
    assert a.trajectory.allclose(b.trajectory) and a.inputs == b.inputs
    assert a.trajectory.n_steps != c.trajectory.n_steps or not a.trajectory.allclose(c.trajectory)


def test_lower_skill_deviates_more_from_gold(gold_script):
    gold = gold_trajectory().select(TASK)

    def spread(skill: float) -> tuple[float, float]:
        demos = [d for s in (21, 22) for d in simulate_expert(gold_script, skill=skill, seed=s)]
        err = np.mean([dtw_rmse(d.trajectory.select(TASK), gold) for d in demos])
        return float(err), float(np.mean([d.trajectory.duration for d in demos]))

    err_hi, dur_hi = spread(0.95)
    err_lo, dur_lo = spread(0.35)
    assert err_lo > 1.5 * err_hi
    assert dur_lo > dur_hi  # slower, more pauses and corrections


def _moving_mask(demo, joint: str, pad: float = 0.0) -> np.ndarray:
    t = demo.trajectory.times
    mask = np.zeros(t.shape, bool)
    for inp in demo.inputs:
        if joint in inp.joints:
            mask |= (t >= inp.start - pad) & (t <= inp.end + pad)
    return mask


@pytest.mark.parametrize("skill,seed", [(0.9, 1), (0.4, 2)])
def test_truth_matches_the_motion(gold_script, skill, seed):
    demo = simulate_demonstration(gold_script, skill=skill, seed=seed)
    traj = demo.trajectory
    # every scripted input is there once, in order; extra ones are nudges or corrections
    intended = [i for i in demo.inputs if i.kind == "intended"]
    assert [i.intended_index for i in intended] == list(range(len(gold_script.inputs)))
    for inp, want in zip(intended, gold_script.inputs, strict=True):
        assert set(inp.joints) == set(want.rates)
        assert all(np.sign(inp.rates[j]) == np.sign(want.rates[j]) for j in want.rates)
    starts = [i.start for i in demo.inputs]
    assert starts == sorted(starts)
    for inp in demo.inputs:
        assert inp.duration >= MIN_INPUT - 0.011
        assert inp.kind in ("intended", "nudge", "correction")
    for a, b in zip(demo.inputs, demo.inputs[1:], strict=False):
        assert b.start - a.end >= MIN_GAP - 0.011
    # a joint moves only inside its true inputs (beyond sensor noise) ...
    for j in SHORT_NAMES:
        col = traj.column(j)
        still = ~_moving_mask(demo, j, pad=0.02)
        # split the still samples into runs and look at each run's spread
        idx = np.flatnonzero(still)
        runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
        for run in runs:
            if run.size > 1:
                assert np.ptp(col[run]) < 10 * SENSOR_NOISE, (j, traj.times[run[0]])
    # ... and really moves, in the commanded direction, inside each of them
    for inp in demo.inputs:
        i0 = int(np.searchsorted(traj.times, inp.start))
        i1 = int(np.searchsorted(traj.times, inp.end))
        for j, rate in inp.rates.items():
            moved = traj.column(j)[i1] - traj.column(j)[i0]
            expected = rate * inp.duration
            assert np.sign(moved) == np.sign(rate)
            assert 0.5 * abs(expected) < abs(moved) < 1.2 * abs(expected) + 0.005


def test_boundaries_rule():
    mk = lambda s, e: TrueInput(s, e, ("s1",), {"s1": 0.3}, "intended", 0)  # noqa: E731
    b = true_boundaries([mk(1.0, 2.0), mk(2.03, 3.0), mk(4.0, 5.0)])
    assert np.allclose(b, [1.0, 2.015, 3.0, 4.0, 5.0])
    assert true_boundaries([]).size == 0


def test_joint_limits_respected():
    script = parse_control_script("start untuck\ns0+1.0 w0+1.5 3s  # into the limits\n")
    demo = simulate_demonstration(script, skill=0.3, seed=3)
    q = demo.trajectory.positions
    assert np.all(q >= LOWER - 1e-12) and np.all(q <= UPPER + 1e-12)
    assert q[:, 0].max() > UPPER[0] - 0.01  # reached the s0 limit and stayed on it
    assert q[:, 4].max() > UPPER[4] - 0.01


def test_fast_integration_equals_jog_step():
    from baxter_tutor.robot.teleop import jog_step
    from baxter_tutor.study.experts import _integrate

    rng = np.random.default_rng(4)
    vel = rng.normal(0.0, 0.3, (300, 7))
    start = POSES["untuck"]["left"]
    q, want = start.copy(), [start.copy()]
    for v in vel:
        q, _, _ = jog_step(q, v)
        want.append(q)
    assert np.array_equal(_integrate(start, vel, 100), np.array(want))


def test_sdk_recorder_quirks(gold_script):
    demo = simulate_demonstration(gold_script, skill=0.8, seed=9)
    t = demo.trajectory.times
    assert 0.4 <= t[0] <= 3.6
    assert t[1] - t[0] == pytest.approx(1e-4, abs=2e-6)
    dt = np.diff(t[1:])
    assert np.all(dt > 0) and abs(np.median(dt) - 0.01) < 1e-4
    assert demo.trajectory.grippers["left"].min() == 100.0


def test_bundled_demos_load_and_are_regenerated_exactly(tmp_path):
    paths = default_demo_paths()
    assert [p.name for p in paths] == [f"demo{i}.csv" for i in range(1, 5)]
    demos = default_demos()
    for p, traj in zip(paths, demos, strict=True):
        assert p.read_text().splitlines()[0] == SDK_HEADER
        assert traj.n_joints == 14
        assert np.allclose(traj.arm("right").positions, POSES["untuck"]["right"])
        assert 0.4 <= traj.start <= 3.6 and traj.times[1] - traj.times[0] < 2e-4
    truth = default_truth()
    assert truth["experts"][0]["seed"] == DEFAULT_SEED
    assert len(default_true_inputs()) == 4
    arm = PyBulletArm("left")
    try:
        written = write_bundle(
            tmp_path, seed=DEFAULT_SEED, experts=1, demos=4, collision_check=arm.check_collision
        )
    finally:
        arm.close()
    assert [w.name for w in written] == [p.name for p in paths] + ["truth.json"]
    for w in written:
        assert w.read_bytes() == (DEMOS_DIR / w.name).read_bytes(), w.name
    again = read_sdk_csv(written[0])
    assert again.allclose(demos[0])
    obj = json.loads((tmp_path / "truth.json").read_text())
    d0 = obj["experts"][0]["demos"][0]
    assert d0["boundaries"] == [round(b, 6) for b in true_boundaries(default_true_inputs()[0])]


def test_cohort_nine_experts_collision_free():
    experts = cohort()
    assert [e.expert_id for e in experts] == [f"E{k:02d}" for k in range(1, 10)]
    assert all(len(e.demos) == 4 for e in experts)
    skills = [e.skill for e in experts]
    assert len(set(skills)) == 9 and min(skills) >= 0.5 and max(skills) <= 0.95
    assert cohort()[0].demos[0].trajectory is experts[0].demos[0].trajectory  # cached
    kinds = {i.kind for e in experts for d in e.demos for i in d.inputs}
    assert kinds == {"intended", "nudge", "correction"}
    assert experts[0].seed == COHORT_SEED * 1000 + 1
    arm = PyBulletArm("left")
    try:
        for e in experts:
            for d in e.demos:
                q = d.trajectory.positions
                for k in list(range(0, len(q), 8)) + [len(q) - 1]:
                    assert arm.check_collision(q[k]) is None, (e.expert_id, k)
    finally:
        arm.close()


def test_geometric_guard_never_misses_a_pybullet_contact():
    from baxter_tutor.study.experts import GUARD_CLEARANCE, approx_clearance

    rng = np.random.default_rng(0)
    gold = gold_trajectory().positions
    near = gold[rng.integers(0, len(gold), 1200)] + rng.normal(0.0, 0.3, (1200, 7))
    poses = np.clip(np.vstack([near, rng.uniform(LOWER, UPPER, (800, 7))]), LOWER, UPPER)
    guard = approx_clearance(poses)
    arm = PyBulletArm("left")
    try:
        hits = np.array([arm.check_collision(q) is not None for q in poses])
    finally:
        arm.close()
    assert hits.sum() > 100  # the sample really probes contacts
    assert not np.any(hits & (guard >= GUARD_CLEARANCE))
    assert approx_clearance(gold).min() > GUARD_CLEARANCE


def test_error_model_rates_scale_and_skips_and_extras_show_in_the_truth():
    from baxter_tutor.study.experts import (
        NAIVE_WHOLE_SEQUENCE,
        REDEMONSTRATION,
        WHOLE_SEQUENCE,
        ErrorRates,
        simulate_demonstration,
    )

    assert WHOLE_SEQUENCE.at("wrong_joint", 1.0) == pytest.approx(0.03)
    assert WHOLE_SEQUENCE.at("overshoot", 0.0) == pytest.approx(0.48)
    assert WHOLE_SEQUENCE.at("skip", 0.2) == 0.0 and NAIVE_WHOLE_SEQUENCE.at("skip", 0.0) > 0
    double = NAIVE_WHOLE_SEQUENCE.scaled(2.0)
    assert double.at("extra", 0.5) == pytest.approx(2 * NAIVE_WHOLE_SEQUENCE.at("extra", 0.5))
    assert double.hold_sd == NAIVE_WHOLE_SEQUENCE.hold_sd  # spreads are not error rates
    for name in ("wrong_joint", "overshoot", "skip", "extra"):
        assert REDEMONSTRATION.at(name, 0.5) <= WHOLE_SEQUENCE.at(name, 0.5) + (
            NAIVE_WHOLE_SEQUENCE.at(name, 0.5) if name == "extra" else 0.0
        )
    from baxter_tutor.data import load_gold_script

    script = load_gold_script()
    base = simulate_demonstration(script, skill=0.6, seed=11)
    skipping = simulate_demonstration(script, skill=0.6, seed=11, rates=ErrorRates(skip=(0.5, 0)))
    intended = {i.intended_index for i in skipping.inputs if i.kind == "intended"}
    assert len(intended) < len(script.inputs)  # some inputs left out
    # extras come from their own random stream: every other push is as without them (when
    # neither draw had to be redrawn for a collision)
    compared = 0
    for seed in range(12):
        base = simulate_demonstration(script, skill=0.8, seed=seed)
        adding = simulate_demonstration(
            script, skill=0.8, seed=seed, rates=ErrorRates(extra=(0.2, 0))
        )
        if adding.attempt or base.attempt or not any(i.kind == "extra" for i in adding.inputs):
            continue
        others = [i.rates for i in adding.inputs if i.kind != "extra"]
        assert others == [i.rates for i in base.inputs]
        compared += 1
    assert compared >= 3
