"""Action primitives: k-means directions, the paper's eta rule, the labelled file and its eta."""

from __future__ import annotations

import numpy as np
import pytest

from baxter_tutor.common.errors import InputFileError
from baxter_tutor.learning.calibration import (
    LABELLED_FILE,
    calibrate_eta,
    calibrate_file,
    edge_mask,
    read_labelled,
)
from baxter_tutor.learning.primitives import (
    DEFAULT_ETA,
    ActionPrimitives,
    kmeans_1d,
)


@pytest.fixture(scope="module")
def cohort_velocities():
    """Velocities (n, 7) of the 36 cohort demonstrations and of the 9 learned motions."""
    from baxter_tutor.learning.pipeline import learn_motion
    from baxter_tutor.learning.segmentation import estimate_velocity, uniform
    from baxter_tutor.study.experts import cohort

    out = []
    for rec in cohort():
        out += [estimate_velocity(uniform(d.trajectory).positions) for d in rec.demos]
        out.append(learn_motion(list(rec.trajectories)).velocity)
    return out


def _joystick_velocities(rng, n=3000):
    """Held-stick velocities: runs of 0, +0.4 and -0.4 rad/s with noise, shape (n,)."""
    levels = rng.choice([0.0, 0.4, -0.4], size=n // 100, p=[0.5, 0.25, 0.25])
    v = np.repeat(levels, 100)
    return v + rng.normal(0, 0.01, v.size)


def _inertia(v, labels):
    return sum(((v[labels == c] - v[labels == c].mean()) ** 2).sum() for c in np.unique(labels))


def _optimal_inertia(v):
    """The exact 3-means optimum of 1-D ``v`` by trying every split of the sorted values
    (optimal 1-D clusters are contiguous runs of them), vectorised over all pairs."""
    x = np.sort(v)
    n = x.size
    s1 = np.concatenate([[0.0], np.cumsum(x)])
    s2 = np.concatenate([[0.0], np.cumsum(x * x)])

    def cost(i, j):
        m = s1[j] - s1[i]
        return (s2[j] - s2[i]) - m * m / (j - i)

    a = np.arange(1, n - 1)[:, None]
    b = np.arange(2, n)[None, :]
    ok = b > a
    total = cost(0, a) + np.where(ok, cost(a, np.where(ok, b, a + 1)), np.inf) + cost(b, n)
    return float(np.min(np.where(ok, total, np.inf)))


def test_kmeans_finds_the_optimum_on_small_inputs():
    rng = np.random.default_rng(0)
    for _ in range(20):
        parts = [rng.normal(0, 0.02, 80), rng.normal(0.4, 0.05, 30)]
        parts.append(rng.normal(-0.3, 0.05, int(rng.integers(1, 40))))
        v = rng.permutation(np.concatenate(parts))
        labels = kmeans_1d(v)
        assert _inertia(v, labels) == pytest.approx(_optimal_inertia(v), rel=1e-9)
        means = [v[labels == c].mean() for c in range(3)]
        assert means == sorted(means)  # clusters numbered by increasing mean
    v = _joystick_velocities(rng)
    np.testing.assert_array_equal(kmeans_1d(v), kmeans_1d(v, random_state=7))


def test_kmeans_seed_moves_no_boundary_by_more_than_a_few_samples(cohort_velocities):
    """scikit-learn's k-means++ runs can end in different local optima of a joint's
    velocities (a few samples near a cluster edge change sides). On the 36 cohort
    demonstrations and 9 learned motions another seed gives the same segments with the same
    class vectors, every boundary within 0.05 s (a quarter of the F1 tolerance)."""
    from baxter_tutor.learning.segmentation import segment_trajectory
    from baxter_tutor.robot.trajectory import Trajectory

    names = tuple(f"left_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2"))
    moved = []
    for V in cohort_velocities:
        traj = Trajectory(np.arange(V.shape[0]) / 100, np.cumsum(V, axis=0) / 100, names)
        a, b = (
            segment_trajectory(traj, primitives=ActionPrimitives(random_state=r), velocities=V)
            for r in (0, 11)
        )
        assert [s.classes for s in a] == [s.classes for s in b]
        moved += [abs(x.start - y.start) for x, y in zip(a, b, strict=True)]
    assert max(moved) <= 0.05
    assert np.mean(np.asarray(moved) == 0) > 0.9


def test_directions_follow_the_sign_of_the_cluster_mean():
    rng = np.random.default_rng(1)
    V = np.column_stack([_joystick_velocities(rng), -_joystick_velocities(rng)])
    prim = ActionPrimitives().fit(V)
    for j in range(2):
        s = prim.stationary_index_[j]
        assert abs(prim.means_[j, s]) < 0.01
        assert list(prim.cluster_class_[j]) == [3, 2, 1]  # clusters sorted by mean: -, 0, +
    cls = prim.predict(np.array([[0.4, 0.4], [-0.4, -0.4], [0.0, 0.001]]))
    np.testing.assert_array_equal(cls, [[1, 1], [3, 3], [2, 2]])


def test_rule_is_the_papers_equation_two_with_the_density():
    rng = np.random.default_rng(2)
    V = _joystick_velocities(rng).reshape(-1, 1)
    prim = ActionPrimitives(eta=0.5).fit(V)
    v = np.linspace(-0.6, 0.6, 241).reshape(-1, 1)
    lp = prim.log_densities(v)[:, 0, :]
    # p(r = 2 | v) is the stationary Gaussian's density N(v | mu_2, sigma_2^2)
    mu, sd = prim.stationary_mean_[0], prim.stationary_std_[0]
    dens = np.exp(-0.5 * ((v[:, 0] - mu) / sd) ** 2) / (sd * np.sqrt(2 * np.pi))
    ok = dens > 1e-300
    np.testing.assert_allclose(np.exp(prim.log_stationary_density(v)[ok, 0]), dens[ok], rtol=1e-9)
    np.testing.assert_allclose(np.exp(lp[ok, 1]), dens[ok], rtol=1e-9)
    expected = np.where(dens > 0.5, 2, np.where(v[:, 0] > mu, 1, 3))
    np.testing.assert_array_equal(prim.predict(v)[:, 0], expected)
    # the band it implies, and a higher eta makes it narrower
    band = prim.stationary_band()[0]
    assert np.all(prim.predict(np.array([[mu + 0.99 * band], [mu - 0.99 * band]])) == 2)
    assert np.all(prim.predict(np.array([[mu + 1.01 * band], [mu - 1.01 * band]]))[:, 0] == [1, 3])
    wide = (ActionPrimitives(eta=1e-3).fit(V).predict(v) == 2).sum()
    narrow = (ActionPrimitives(eta=10.0).fit(V).predict(v) == 2).sum()
    assert narrow < (prim.predict(v) == 2).sum() < wide
    # above the stationary peak density nothing is stationary
    peak = 1 / (sd * np.sqrt(2 * np.pi))
    assert np.all(prim.predict(V, eta=1.01 * peak) != 2)
    with pytest.raises(ValueError, match="positive"):
        ActionPrimitives(eta=0.0).fit(V)


def test_slow_motion_inside_the_stationary_cluster_is_still_motion():
    """A correction at 0.15 rad/s falls in k-means' stationary cluster; eta still calls it
    moving, in its own direction, even though only a negative moving cluster exists."""
    rng = np.random.default_rng(6)
    v = np.concatenate([np.zeros(2000), np.full(400, -0.5), np.full(100, 0.15)])
    v = v + rng.normal(0, 0.004, v.size)
    prim = ActionPrimitives(eta=DEFAULT_ETA).fit(v.reshape(-1, 1))
    s = prim.stationary_index_[0]
    assert prim.means_[0, s] < 0.15 / 2  # the correction's samples are in the stationary cluster
    cls = prim.predict(v.reshape(-1, 1))[:, 0]
    assert np.mean(cls[-100:] == 1) > 0.95
    assert np.mean(cls[2000:2400] == 3) > 0.99 and np.mean(cls[:2000] == 2) > 0.99


def test_joint_that_never_moves_is_always_stationary():
    rng = np.random.default_rng(3)
    V = np.column_stack([_joystick_velocities(rng), rng.normal(0, 0.01, 3000), np.zeros(3000)])
    prim = ActionPrimitives(eta=1e3).fit(V)  # even when nothing may be stationary
    assert list(prim.moving_) == [True, False, False]
    # 3-means splits pure noise into clusters 2.86 standard deviations apart (Ashman's D)
    assert prim.separation_[1].max() == pytest.approx(2.86, abs=0.15)
    assert prim.separation_[0].min(where=prim.separation_[0] > 0, initial=99) > 8
    assert np.all(prim.predict(V)[:, 1:] == 2)
    assert set(np.unique(ActionPrimitives().fit(V).predict(V)[:, 0])) == {1, 2, 3}


def test_joint_moving_one_way_only_has_one_moving_class():
    rng = np.random.default_rng(4)
    levels = rng.choice([0.0, 0.3, 0.6], size=30)
    v = np.repeat(levels, 100) + rng.normal(0, 0.01, 3000)
    prim = ActionPrimitives().fit(v.reshape(-1, 1))
    assert sorted(prim.cluster_class_[0].tolist()) == [1, 1, 2]
    cls = prim.predict(v.reshape(-1, 1))[:, 0]
    assert np.all(cls[np.repeat(levels, 100) > 0] == 1)
    assert np.mean(cls == 3) < 0.005  # only far noise tails below zero, never a run


def test_default_eta_is_the_one_computed_from_the_shipped_labelled_file():
    result = calibrate_file(LABELLED_FILE)
    assert result.eta == pytest.approx(DEFAULT_ETA, rel=1e-9)
    lo, hi = result.eta_range
    assert lo < result.eta < hi and hi / lo > 3  # a real interval, eta at its middle
    assert result.accuracy_away_from_edges == 1.0 and result.accuracy > 0.99
    assert ActionPrimitives().fit(np.zeros((5, 1)) + np.arange(5)[:, None]).eta_ == DEFAULT_ETA


def test_eta_decides_on_the_labelled_file():
    """eta is not a formality: a hundred times larger or smaller, fewer labels are right."""
    from baxter_tutor.learning.segmentation import estimate_velocity, uniform

    lt = read_labelled(LABELLED_FILE)
    u = uniform(lt.trajectory)
    labels = lt.labels[: u.n_steps]
    V = estimate_velocity(u.positions)
    fit = calibrate_eta(V, labels)
    keep = ~edge_mask(labels, 6) & fit.used

    def agreement(eta):
        return np.mean(fit.primitives.predict(V, eta=eta)[keep] == labels[keep])

    assert agreement(fit.eta) == 1.0
    assert agreement(fit.eta * 100) < 0.9 and agreement(fit.eta / 100) < 1.0


def test_shipped_file_is_a_simulated_expert_labelled_from_its_motion():
    from baxter_tutor.study.labels import labelled_demonstration

    traj, labels = labelled_demonstration()
    lt = read_labelled(LABELLED_FILE)
    np.testing.assert_array_equal(lt.labels, labels)
    np.testing.assert_allclose(lt.trajectory.positions, traj.positions, atol=1e-6)
    assert lt.trajectory.joint_names == traj.joint_names
    assert set(np.unique(labels[:, :6])) == {1, 2, 3} and np.all(labels[:, 6] == 2)


def test_labels_follow_the_motion_not_the_stick():
    """A joint held against its limit while the stick is pushed is labelled stationary."""
    from baxter_tutor.data import load_gold_script
    from baxter_tutor.robot.joints import LOWER, UPPER
    from baxter_tutor.study.experts import simulate_demonstration
    from baxter_tutor.study.labels import commanded_velocity, motion_labels

    script = load_gold_script()
    demo = simulate_demonstration(script, skill=0.7, seed=1)  # s1 reaches its limit
    labels, clean = motion_labels(demo, script.start)
    cmd = commanded_velocity(demo.trajectory.times, demo.inputs)
    at_limit = (np.abs(clean[:, 1] - UPPER[1]) < 1e-9) | (np.abs(clean[:, 1] - LOWER[1]) < 1e-9)
    pushed = (np.abs(cmd[:, 1]) > 0) & at_limit
    pushed[1:] &= at_limit[:-1]
    pushed[:-1] &= at_limit[1:]
    assert pushed.sum() > 5 and np.all(labels[pushed, 1] == 2)
    moving = np.abs(np.gradient(clean[:, 3])) > 1e-9
    assert np.all(labels[moving, 3] != 2)


def test_calibration_recovers_the_labels_it_was_given():
    rng = np.random.default_rng(5)
    v = _joystick_velocities(rng)
    labels = np.where(np.abs(v) < 0.2, 2, np.where(v > 0, 1, 3)).reshape(-1, 1)
    fit = calibrate_eta(v.reshape(-1, 1), labels)
    assert fit.accuracy == 1.0
    assert np.all(fit.primitives.predict(v.reshape(-1, 1), eta=fit.eta) == labels)
    with pytest.raises(ValueError, match="no labelled joint moves"):
        calibrate_eta(np.zeros((50, 1)) + rng.normal(0, 1e-3, (50, 1)), np.full((50, 1), 2))


def test_labelled_file_format(tmp_path):
    lt = read_labelled(LABELLED_FILE)
    assert lt.labels.shape == (lt.trajectory.n_steps, 7)
    lines = LABELLED_FILE.read_text().splitlines()

    def write(name, content):
        p = tmp_path / name
        p.write_text("\n".join(content) + "\n")
        return p

    bad_label = lines[:40] + [lines[40].rsplit(",", 1)[0] + ",4"] + lines[41:60]
    with pytest.raises(InputFileError, match=r"line 41: label '4'"):
        read_labelled(write("a.csv", bad_label))
    bad_header = ["time,left_s0"] + lines[1:30]
    with pytest.raises(InputFileError, match="line 1"):
        read_labelled(write("b.csv", bad_header))
    no_labels = [",".join(x.split(",")[:17]) for x in lines[:30]]
    with pytest.raises(InputFileError, match="no label columns"):
        read_labelled(write("c.csv", no_labels))
    cells = lines[10].split(",")
    not_number = lines[:10] + [",".join([cells[0], "abc", *cells[2:]])] + lines[11:40]
    with pytest.raises(InputFileError, match=r"line 11: 'abc' is not a number"):
        read_labelled(write("d.csv", not_number))
    short_row = lines[:5] + ["1.0,2.0"] + lines[6:40]
    with pytest.raises(InputFileError, match=r"line 6: has 2 fields"):
        read_labelled(write("e.csv", short_row))
    with pytest.raises(InputFileError, match="does not exist"):
        calibrate_file(tmp_path / "missing.csv")
    still = [lines[0]] + [",".join([*r.split(",")[:17], *["2"] * 7]) for r in lines[1:200]]
    with pytest.raises(InputFileError, match="no labelled joint moves"):
        calibrate_file(write("f.csv", still))
