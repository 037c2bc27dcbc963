"""The second simulated expert (baxter_tutor.study.joystick_gen): determinism, physics limits,
lag, truth spans and boundaries, the motions' structure."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from baxter_tutor.study import joystick_gen as jg

DT = jg.DT
NAMES = ("reach_and_place", "wave", "circle")


def _many():
    """A spread of demonstrations: every named motion and random motions, three skills."""
    for name in NAMES:
        for skill, seed in ((0.3, 1), (0.65, 2), (0.95, 3)):
            yield from jg.simulate(name, skill=skill, seed=seed, n_demos=2)
    for k in range(12):
        yield from jg.simulate(jg.random_motion(k), skill=0.3 + 0.05 * k, seed=100 + k, n_demos=1)


@pytest.fixture(scope="module")
def many():
    return list(_many())


def test_constants_are_the_reference_limits():
    assert jg.JOINTS == ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
    assert jg.LOWER[1] == -2.147 and jg.UPPER[1] == 1.047
    assert jg.LOWER[3] == -0.05 and jg.UPPER[3] == 2.618
    assert jg.UPPER[0] == pytest.approx(1.70167993878) and jg.LOWER[5] == pytest.approx(-np.pi / 2)
    assert list(jg.VEL_LIMIT) == [1.5] * 4 + [4.0] * 3
    assert np.all((jg.LOWER < jg.NEUTRAL) & (np.array(jg.NEUTRAL) < jg.UPPER))
    assert jg.TAU[0] > jg.TAU[6] and np.all((0.06 <= jg.TAU) & (jg.TAU <= 0.15))


@pytest.mark.parametrize("name", NAMES)
def test_deterministic_per_seed(name):
    a = jg.simulate(name, skill=0.5, seed=7)
    b = jg.simulate(name, skill=0.5, seed=7)
    assert len(a) == len(b) == 4
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x.positions, y.positions)
        assert np.array_equal(x.times, y.times)
        assert x.spans == y.spans
    # demonstration i does not depend on how many are asked for
    c = jg.simulate(name, skill=0.5, seed=7, n_demos=2)
    assert all(np.array_equal(x.positions, y.positions) for x, y in zip(a, c, strict=False))


@pytest.mark.parametrize("name", NAMES)
def test_different_seeds_and_demos_differ(name):
    a = jg.simulate(name, skill=0.5, seed=1, n_demos=2)
    b = jg.simulate(name, skill=0.5, seed=2, n_demos=1)
    assert a[0].spans != b[0].spans
    assert a[0].spans != a[1].spans
    assert a[0].positions.shape != b[0].positions.shape or not np.array_equal(
        a[0].positions, b[0].positions
    )


def test_positions_stay_in_limits(many):
    for d in many:
        for q in (d.positions, d.clean_positions):
            assert np.all(q >= jg.LOWER) and np.all(q <= jg.UPPER), d.motion


def test_speed_and_acceleration_limits_on_the_clean_response(many):
    for d in many:
        v = np.diff(d.clean_positions, axis=0) / DT
        assert np.all(np.abs(v) <= jg.VEL_LIMIT * (1 + 1e-9) + 1e-9), d.motion
        a = np.diff(v, axis=0) / DT
        assert np.all(np.abs(a) <= jg.ACCEL_LIMIT * (1 + 1e-6) + 1e-6), d.motion
        assert np.allclose(v, d.velocities[:-1], atol=1e-9)


def test_limits_are_reached_and_bind():
    # full stick on s0: the acceleration limit shapes the start, the velocity limit the
    # cruise, and the joint stops on its upper limit without passing it
    cmd = np.zeros((600, 7))
    cmd[:, 0] = 1.0
    q, v = jg.respond(cmd, jg.NEUTRAL)
    a = np.diff(v[:, 0]) / DT
    assert a[:5] == pytest.approx([jg.ACCEL_LIMIT[0]] * 5)
    assert v[:, 0].max() == pytest.approx(jg.VEL_LIMIT[0], rel=1e-3)
    assert q[-1, 0] == pytest.approx(jg.UPPER[0], abs=2e-3) and q[:, 0].max() <= jg.UPPER[0]
    assert v[-1, 0] == 0.0 and np.abs(a).max() <= jg.ACCEL_LIMIT[0] + 1e-6
    assert np.all(q[:, 1:] == q[0, 1:])


@pytest.mark.parametrize("k", range(7))
def test_lag_reaches_63_percent_at_the_time_constant(k):
    cmd = np.zeros((200, 7))
    frac = 0.05 if k >= 4 else 0.1  # small enough that the acceleration limit stays idle
    cmd[20:, k] = frac
    _, v = jg.respond(cmd, jg.NEUTRAL)
    step = frac * jg.VEL_LIMIT[k]
    rel = v[20:, k] / step
    t63 = (np.argmax(rel >= 1 - np.exp(-1)) + 1) * DT  # end of the first sample at >= 63 %
    assert t63 == pytest.approx(jg.TAU[k], abs=DT + 1e-9)
    assert rel[0] < 0.2 and rel[-1] == pytest.approx(1.0, abs=1e-3)


def test_the_response_lags_the_command_in_a_demo():
    d = jg.gold("reach_and_place")
    for s in d.spans:
        k = jg.joint_index(s.joints[0])
        i = int(round(s.start / DT))
        cmd_v = d.command[i : i + 10, k] * jg.VEL_LIMIT[k]
        assert np.all(np.abs(d.velocities[i : i + 10, k]) < np.abs(cmd_v) + 1e-12)
        # after the stick is released the joint is still moving
        j = int(round(s.end / DT))
        assert abs(d.velocities[j, k]) > 0


def test_spans_are_within_the_recording_sorted_and_match_the_command(many):
    for d in many:
        assert d.spans, d.motion
        starts = [s.start for s in d.spans]
        assert starts == sorted(starts)
        for s in d.spans:
            assert 0 < s.start < s.end <= d.times[-1]
            assert len(s.joints) == len(s.directions) and set(s.directions) <= {-1, 1}
        truth = sorted(
            (j, round(s.start, 6), round(s.end, 6), dd)
            for s in d.spans
            for j, dd in zip(s.joints, s.directions, strict=True)
        )
        read = sorted(
            (j, round(a, 6), round(b, 6), dd) for j, a, b, dd in jg.command_spans(d.command)
        )
        assert truth == read, d.motion
        # the stick is zero outside the spans and within [-1, 1]
        assert np.abs(d.command).max() <= 1.0
        assert np.all(d.command[0] == 0) and np.all(d.command[-1] == 0)


def test_circle_spans_overlap_by_design():
    g = jg.gold("circle")
    ring = [s for s in g.spans if s.joints[0] in ("s0", "s1")]
    assert len(ring) == 8
    for a, b in itertools.pairwise(ring):
        assert a.joints != b.joints
        overlap = a.end - b.start
        assert overlap == pytest.approx((a.end - a.start) / 2, abs=0.03)
    for skill, seed in ((0.3, 5), (0.6, 6), (0.95, 7)):
        for d in jg.simulate("circle", skill=skill, seed=seed):
            pairs = [
                (a, b)
                for i, a in enumerate(d.spans)
                for b in d.spans[i + 1 :]
                if b.start < a.end and not set(a.joints) & set(b.joints)
            ]
            assert len(pairs) >= 3


def test_circle_traces_a_loop_and_returns():
    g = jg.gold("circle")
    s0, s1 = g.clean_positions[:, 0], g.clean_positions[:, 1]
    assert s0.max() - s0.min() == pytest.approx(0.4, abs=0.06)
    assert s1.max() - s1.min() == pytest.approx(0.4, abs=0.06)
    assert abs(s0[-1] - s0[0]) < 0.03 and abs(s1[-1] - s1[0]) < 0.03
    # a quarter cycle apart: s1's velocity peaks after s0's
    assert np.argmax(g.velocities[:, 1]) > np.argmax(g.velocities[:, 0])


def _wave_spans(d, joint="w0"):
    return [s for s in d.spans if joint in s.joints]


def test_wave_half_cycles_alternate_direction():
    assert [s.directions[0] for s in _wave_spans(jg.gold("wave"))] == [1, -1] * 3
    assert len(_wave_spans(jg.gold(jg.wave(2, joint="e0"), seed=0), "e0")) == 4
    counts = set()
    for k, skill in enumerate((0.3, 0.5, 0.7, 0.95)):
        for d in jg.simulate("wave", skill=skill, seed=k) + jg.simulate(
            jg.wave(None), skill=skill, seed=50 + k
        ):
            dirs = [s.directions[0] for s in _wave_spans(d)]
            assert all(a == -b for a, b in itertools.pairwise(dirs)), dirs
            assert dirs[0] == 1 and len(dirs) % 2 == 0
            counts.add(len(dirs) // 2)
    assert counts == {2, 3, 4}  # wave(None) draws 2-4 cycles, the default has 3


def test_truth_boundaries_merge_close_changes():
    S = jg.Span
    spans = [
        S(1.0, 2.0, ("s0",), (1,)),
        S(1.1, 3.0, ("s1",), (-1,)),  # 0.1 s after the first start: merged with it
        S(3.0, 4.0, ("s1",), (-1,)),  # ends and restarts at 3.0: no change
        S(5.0, 5.5, ("w0",), (1,)),
        S(5.5, 6.0, ("w0",), (-1,)),  # reversal: one change
    ]
    b = jg.truth_boundaries(spans, min_gap=0.2)
    assert b == pytest.approx([1.05, 2.0, 4.0, 5.0, 5.5, 6.0])
    assert jg.truth_boundaries(spans, min_gap=0.0) == pytest.approx(
        [1.0, 1.1, 2.0, 4.0, 5.0, 5.5, 6.0]
    )
    # a chain of changes each closer than min_gap to the next becomes one
    chain = [S(1.0, 1.15, ("s0",), (1,)), S(1.3, 2.0, ("s0",), (1,))]
    assert jg.truth_boundaries(chain, min_gap=0.2) == pytest.approx([1.15, 2.0])
    assert jg.truth_boundaries([], 0.2).size == 0
    # sorted, no two closer than min_gap, for every demonstration
    for d in _many():
        b = d.boundaries(0.2)
        assert np.all(np.diff(b) >= 0.2 - 1e-9) or b.size < 2
        assert b[0] >= d.spans[0].start and b[-1] <= max(s.end for s in d.spans)


def test_positions_lie_on_the_encoder_grid(many):
    for d in many:
        ticks = d.positions / jg.ENCODER_STEP
        assert np.allclose(ticks, np.round(ticks), atol=1e-6)
        assert 0.0005 <= d.noise <= 0.002
        resid = d.positions - d.clean_positions
        assert np.std(resid) == pytest.approx(
            np.sqrt(d.noise**2 + jg.ENCODER_STEP**2 / 12), rel=0.15
        )


def test_noise_off_leaves_only_the_grid():
    (d,) = jg.simulate("wave", skill=0.5, seed=3, n_demos=1, noise=0.0)
    assert np.abs(d.positions - d.clean_positions).max() <= jg.ENCODER_STEP / 2 + 1e-12


@pytest.mark.parametrize("name", NAMES)
def test_gold_is_the_intended_demonstration(name):
    g = jg.gold(name)
    m = jg.MOTIONS[name]()
    assert g.expert == -1 and g.skill == 1.0 and g.noise == 0.0
    assert len(g.spans) == len(m.inputs) and all(s.kind == "input" for s in g.spans)
    assert [s.input for s in g.spans] == sorted(s.input for s in g.spans)
    assert np.array_equal(g.positions, jg.gold(name).positions)
    assert np.allclose(g.clean_positions[0], jg.NEUTRAL)
    # the arm ends where the inputs intend (a few % off: ramps and the acceleration limit)
    assert np.allclose(g.clean_positions[-1], m.nominal_positions()[-1], atol=0.04)


def test_gold_boundary_counts():
    # every gold push starts and ends apart from the others except the designed joins
    assert len(jg.gold("reach_and_place").boundaries()) == 18
    assert len(jg.gold("wave").boundaries()) == 2 * 4 + 7  # 4 pushes + 6 half-cycles joined
    assert len(jg.gold("circle").boundaries()) == 2 * 4 + 9 + 1


def test_skill_matters():
    def extra(skill):
        n = []
        for seed in range(12):
            for d in jg.simulate("reach_and_place", skill=skill, seed=seed, n_demos=2):
                n.append(sum(s.kind != "input" for s in d.spans))
        return np.mean(n)

    assert extra(0.3) > extra(0.95) + 1.0
    lo, hi = jg.ExpertParams.for_skill(0.3), jg.ExpertParams.for_skill(0.95)
    assert lo.p_hesitate > hi.p_hesitate and lo.p_correct > hi.p_correct
    assert lo.duration_sigma > hi.duration_sigma and lo.wobble_max <= 0.30
    with pytest.raises(ValueError):
        jg.ExpertParams.for_skill(0.0)


def test_analog_speed_varies_within_an_input():
    (d,) = jg.simulate("reach_and_place", skill=0.5, seed=4, n_demos=1)
    s = next(s for s in d.spans if s.kind == "input" and s.end - s.start > 0.6)
    k = jg.joint_index(s.joints[0])
    a, b = int(round(s.start / DT)), int(round(s.end / DT))
    stick = np.abs(d.command[a:b, k])
    mid = stick[len(stick) // 4 : 3 * len(stick) // 4]
    assert stick[0] < 0.5 * stick.max() and stick[-1] < 0.5 * stick.max()  # ramps
    assert mid.std() / mid.mean() > 0.02  # wobble on the plateau
    assert np.all(stick > 0)


def test_corrections_reverse_the_same_joint_and_hesitations_split_inputs():
    seen = {"correction": 0, "resume": 0}
    for seed in range(10):
        for d in jg.simulate("reach_and_place", skill=0.3, seed=seed, n_demos=2):
            for i, s in enumerate(d.spans):
                if s.kind == "correction":
                    seen["correction"] += 1
                    prev = [p for p in d.spans[:i] if p.input == s.input and p.kind != s.kind]
                    j = prev[-1].joints.index(s.joints[0])
                    assert s.directions[0] == -prev[-1].directions[j]
                    assert len(s.joints) == 1 and s.start >= prev[-1].end
                if s.kind == "resume":
                    seen["resume"] += 1
                    first = [p for p in d.spans[:i] if p.input == s.input][-1]
                    assert first.joints == s.joints and first.directions == s.directions
                    assert s.start - first.end >= 0.2 - 1e-9
    assert seen["correction"] >= 5 and seen["resume"] >= 5


def test_random_motions():
    sizes = set()
    for seed in range(30):
        m = jg.random_motion(seed)
        assert 5 <= len(m.inputs) <= 10
        sizes.add(len(m.inputs))
        assert m == jg.random_motion(seed)
        nominal = m.nominal_positions()
        assert np.all(nominal >= jg.LOWER) and np.all(nominal <= jg.UPPER)
    assert len(sizes) >= 4
    assert jg.random_motion(1) != jg.random_motion(2)
    assert any(len(i.joints) == 2 for s in range(10) for i in jg.random_motion(s).inputs)


def test_cohort():
    c = jg.cohort("wave", n_experts=5, n_demos=2, seed=3)
    assert len(c) == 5 and all(len(e) == 2 for e in c)
    skills = [e[0].skill for e in c]
    assert skills == sorted(skills) and skills[0] == 0.3 and skills[-1] == pytest.approx(0.95)
    assert [e[0].expert for e in c] == list(range(5))
    assert len({e[0].seed for e in c}) == 5
    again = jg.cohort("wave", n_experts=5, n_demos=2, seed=3)
    assert all(
        np.array_equal(a[1].positions, b[1].positions) for a, b in zip(c, again, strict=True)
    )
    assert set(jg.MOTIONS) >= {"reach_and_place", "wave", "circle"}


def test_bad_inputs_are_refused():
    with pytest.raises(ValueError):
        jg.Input.of("s0+", 0.5)  # neither duration nor displacement
    with pytest.raises(ValueError):
        jg.Input.of("s0+", 1.5, dur=1.0)
    with pytest.raises(ValueError):
        jg.Input.of("x9+", 0.5, dur=1.0)
    with pytest.raises(ValueError):
        jg.simulate("wave", skill=1.2, seed=0)
    with pytest.raises(KeyError):
        jg.simulate("juggle", skill=0.5, seed=0)
