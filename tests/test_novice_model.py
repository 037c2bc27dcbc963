"""The simulated novice: determinism, the protocol, and the direction of the modelled effects."""

from __future__ import annotations

import numpy as np
import pytest

from baxter_tutor.robot.control_script import ControlInput, parse_control_script
from baxter_tutor.robot.joints import LOWER, UPPER
from baxter_tutor.study.novices import (
    PAPER_PROFICIENCY,
    SimulatedNovice,
    draw_proficiency,
    gold_subtasks,
    run_protocol,
    simulate_cohort,
)
from baxter_tutor.study.stats import COLUMNS

GOLD = """\
arm left
start untuck
rate 0.5
part Hello
s1- 1.0s  # raise the arm
e1+ 0.8s  # bend to the temple
s0+ 0.8s  # salute outward
wait 0.3s
part Please
s0- e1- 1.0s  # bring the hand to the chest
s1+ 0.6s  # circle down
e1+ 0.6s  # circle in
s1- 0.6s  # circle up
e1- 0.6s  # circle out
w1+ 0.4s  # rest the hand
"""


@pytest.fixture(scope="module")
def script():
    return parse_control_script(GOLD)


def _taught(pid, cond, prof, seed, script):
    """A novice through day 1's replays (the part of the protocol without scoring)."""
    n = SimulatedNovice(pid, cond, prof, seed, script=script)
    n.watch_demonstration()
    for k in range(n.n_subtasks):
        while n.wants_replay(k):
            pass
    for r in range(3):
        n.attempt_script(1, r)
    return n


def test_same_seed_same_attempts_other_seed_differs(script):
    a = _taught("P1", "control", 3, 5, script).attempt(2, 0, 3.0)
    b = _taught("P1", "control", 3, 5, script).attempt(2, 0, 3.0)
    c = _taught("P1", "control", 3, 6, script).attempt(2, 0, 3.0)
    d = _taught("P2", "control", 3, 5, script).attempt(2, 0, 3.0)
    assert a.allclose(b)
    assert not (a.positions.shape == c.positions.shape and np.allclose(a.positions, c.positions))
    assert not (a.positions.shape == d.positions.shape and np.allclose(a.positions, d.positions))


def test_attempt_is_a_100hz_trajectory_from_the_gold_start_within_limits(script):
    n = SimulatedNovice("P1", "semantic", 2, 0, script=script)
    t = n.attempt(1, 0)
    assert t.joint_names[0] == "left_s0" and t.n_joints == 7
    assert np.allclose(np.diff(t.times), 0.01)
    assert np.allclose(t.positions[0], script.start)
    assert np.all(t.positions >= LOWER - 1e-12) and np.all(t.positions <= UPPER + 1e-12)
    assert n.last is not None and len(n.last.outcomes) == len(script.inputs)
    assert n.views.min() == 1  # the first attempt implies the demonstration was watched


def test_semantic_novices_ask_for_fewer_replays(script):
    sem = [_taught(f"S{i}", "semantic", 3, 1, script).replays for i in range(12)]
    ctl = [_taught(f"C{i}", "control", 3, 1, script).replays for i in range(12)]
    assert np.mean(sem) < 0.8 * np.mean(ctl)
    assert all(r > 0 for r in sem + ctl)


def test_control_novices_skip_more_and_choose_wrong_more_at_retention(script):
    counts = {}
    for cond in ("semantic", "control"):
        skips = wrong = 0
        for i in range(15):
            n = _taught(f"{cond}{i}", cond, 3, 2, script)
            n.attempt_script(2, 0, 4.0)
            skips += len(n.last.skipped)
            wrong += len(n.last.wrong)
        counts[cond] = (skips, wrong)
    assert counts["control"][0] > 1.5 * counts["semantic"][0]
    assert counts["control"][1] > counts["semantic"][1]


def test_recall_decays_with_the_gap_and_slower_with_labels(script):
    sem = _taught("X", "semantic", 3, 0, script)
    ctl = _taught("X", "control", 3, 0, script)
    ctl.recall[:] = sem.recall  # same day-1 memory, to isolate forgetting
    for n in (sem, ctl):
        short, long = n.recall_probability(2, 2.0), n.recall_probability(2, 10.0)
        assert np.all(long < short) and np.all(short < n.recall_probability(1))
    assert np.all(sem.recall_probability(2, 5.0) > ctl.recall_probability(2, 5.0))


def test_motor_error_shrinks_with_practice_and_proficiency(script):
    n_low = SimulatedNovice("A", "control", 1, 0, script=script)
    n_high = SimulatedNovice("A", "control", 5, 0, script=script)
    assert n_high._sigma(1, 0, 0) < n_low._sigma(1, 0, 0)
    assert n_low._sigma(1, 3, 0) < n_low._sigma(1, 0, 0)

    def mean_scale(nov):
        nov.recall[:] = 1.0  # remembers everything: only motor error is left
        nov.views[:] = 1
        scales = []
        for rnd in range(20):
            s = nov.attempt_script(1, 0, gap_days=rnd)  # gap_days only varies the draw here
            ins = [st for st in s.steps if isinstance(st, ControlInput)]
            scales += [
                abs(a.duration / g.duration - 1) for a, g in zip(ins, script.inputs, strict=True)
            ]
        return np.mean(scales)

    expert = mean_scale(SimulatedNovice("B", "semantic", 5, 0, script=script))
    beginner = mean_scale(SimulatedNovice("B", "semantic", 1, 0, script=script))
    assert expert < 0.8 * beginner


def test_proficiency_draws_mirror_the_paper():
    rng = np.random.default_rng(0)
    for cond, mean in PAPER_PROFICIENCY.items():
        v = [draw_proficiency(cond, rng) for _ in range(4000)]
        assert set(v) <= {1, 2, 3, 4, 5}
        assert np.mean(v) == pytest.approx(mean, abs=0.05)
    flat = [draw_proficiency("semantic", rng, mirror_paper=False) for _ in range(4000)]
    assert np.mean(flat) == pytest.approx(2.80, abs=0.05)


def test_protocol_and_small_cohort_give_tidy_rows(script):
    gold, subs = gold_subtasks(script)
    out = run_protocol(
        SimulatedNovice("S1", "semantic", 3, 0, script=script),
        gold,
        subs,
        practice_rounds=2,
        gap_days=3.0,
    )
    day1, ret = out["rows"]
    assert day1["session"] == "day1" and ret["session"] == "retention"
    assert ret["retention_gap_days"] == 3.0 and np.isnan(day1["retention_gap_days"])
    assert set(COLUMNS) <= set(day1)
    assert "rmse_dtw__circle down" in day1
    assert 0 < day1["rmse_dtw"] < 1.0 and 0 < ret["rmse_time"] < 1.0
    rows = simulate_cohort(script, n_semantic=2, n_control=2, seed=1, practice_rounds=1)
    assert [r["participant"] for r in rows] == [
        "S01",
        "S01",
        "S02",
        "S02",
        "C01",
        "C01",
        "C02",
        "C02",
    ]
    assert rows == simulate_cohort(script, n_semantic=2, n_control=2, seed=1, practice_rounds=1)


def test_bad_arguments(script):
    with pytest.raises(ValueError, match="condition"):
        SimulatedNovice("x", "labels", 3, script=script)
    with pytest.raises(ValueError, match="Likert"):
        SimulatedNovice("x", "control", 6, script=script)
    with pytest.raises(IndexError):
        SimulatedNovice("x", "control", 3, script=script).wants_replay(99)
