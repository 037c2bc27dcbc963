"""Action primitives: exact k-means, directions, the paper's eta rule, the robust stationary
Gaussian, the labelled files (simulated and real) and their eta."""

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
    ETA_RECORDING,
    ActionPrimitives,
    kmeans_1d,
)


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
    for k in range(30):
        parts = [rng.normal(0, 0.02, 80), rng.normal(0.4, 0.05, 30)]
        parts.append(rng.normal(-0.3, 0.05, int(rng.integers(1, 40))))
        v = rng.permutation(np.concatenate(parts))
        if k % 3 == 0:
            v = rng.normal(0, 1, 150)
        if k % 5 == 0:
            v = np.round(v, 1)  # ties
        labels = kmeans_1d(v)
        assert _inertia(v, labels) == pytest.approx(_optimal_inertia(v), rel=1e-9)
        means = [v[labels == c].mean() for c in range(3)]
        assert means == sorted(means)  # clusters numbered by increasing mean
    assert np.unique(kmeans_1d(rng.normal(0, 1, 50), 4)).tolist() == [0, 1, 2, 3]
    np.testing.assert_array_equal(kmeans_1d(np.array([0.0, 1.0, 1.0, 0.0])), [0, 1, 1, 0])


def test_kmeans_on_order_statistics_of_long_recordings():
    """Above KMEANS_MAX_SAMPLES the programme runs on evenly spaced order statistics: the
    clusters of 3000 held-stick samples are those of the exact optimum but for a few samples
    at a cluster edge."""
    v = _joystick_velocities(np.random.default_rng(8))
    sketch, exact = kmeans_1d(v), kmeans_1d(v, max_samples=None)
    assert np.mean(sketch == exact) > 0.998
    assert _inertia(v, sketch) <= 1.001 * _inertia(v, exact)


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
    v = np.linspace(-0.6, 0.6, 2401).reshape(-1, 1)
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


def test_stationary_gaussian_is_the_rest_not_the_slow_motion():
    """A joint that rests half the time and sweeps otherwise (a wave): 3-means puts the slow
    parts of the sweep into the cluster nearest zero. Its sample standard deviation measures
    that motion; the median and MAD measure the rest, so the band stays a noise band and the
    sweep is motion."""
    rng = np.random.default_rng(3)
    t = np.arange(4000) / 100
    v = np.where(t > 20, 0.8 * np.sin(2 * np.pi * t / 3), 0.0) + rng.normal(0, 0.004, t.size)
    prim = ActionPrimitives().fit(v.reshape(-1, 1))
    s = prim.stationary_index_[0]
    assert prim.stds_[0, s] > 0.05  # the cluster itself is wide
    assert prim.stationary_std_[0] == pytest.approx(0.004, rel=0.5)  # ten times narrower
    assert prim.stationary_band()[0] < 0.03
    cls = prim.predict(v.reshape(-1, 1))[:, 0]
    assert np.mean(cls[t > 20] != 2) > 0.9 and np.mean(cls[t < 20] == 2) > 0.99
    assert prim.moving_[0] and sorted(prim.cluster_class_[0].tolist()) == [1, 2, 3]


def test_joint_moving_one_way_only_has_one_moving_class():
    rng = np.random.default_rng(4)
    levels = rng.choice([0.0, 0.3, 0.6], size=30)
    v = np.repeat(levels, 100) + rng.normal(0, 0.01, 3000)
    prim = ActionPrimitives().fit(v.reshape(-1, 1))
    assert sorted(prim.cluster_class_[0].tolist()) == [1, 1, 2]
    cls = prim.predict(v.reshape(-1, 1))[:, 0]
    assert np.all(cls[np.repeat(levels, 100) > 0] == 1)
    assert np.mean(cls == 3) < 0.005  # only far noise tails below zero, never a run


def test_default_eta_is_the_one_computed_from_the_real_labelled_recording():
    """eta is calibrated, as the paper did, on a hand-labelled trajectory: a real recording."""
    import real_recordings as real

    from baxter_tutor.learning.calibration import calibrate_trajectory, span_labels

    real.require()
    traj = real.moving_arm(ETA_RECORDING)
    fit = calibrate_trajectory(
        traj, span_labels(traj.times, traj.joint_names, real.labels(ETA_RECORDING)["joints"])
    )
    assert fit.eta == pytest.approx(DEFAULT_ETA, rel=1e-9)
    assert fit.eta_low < fit.eta < fit.eta_high
    assert fit.accuracy_away_from_edges > 0.97 and fit.accuracy > 0.95
    assert ActionPrimitives().fit(np.zeros((5, 1)) + np.arange(5)[:, None]).eta_ == DEFAULT_ETA


def test_the_simulated_labelled_file_leaves_eta_open():
    """The shipped simulated file separates its labels at any density between 1e-138 and
    3e-8 (its inputs are fast and its noise small), so its midpoint says little; the default
    comes from a real recording (docs/learning.md)."""
    result = calibrate_file(LABELLED_FILE)
    lo, hi = result.eta_range
    assert lo < result.eta < hi and hi / lo > 1e100
    assert result.accuracy_away_from_edges == 1.0 and result.accuracy > 0.99
    assert result.eta < DEFAULT_ETA / 1e60


def test_eta_decides_on_the_real_labelled_recording():
    """eta is not a formality: a hundred times larger or smaller, fewer labels are right."""
    import real_recordings as real

    from baxter_tutor.learning.calibration import calibrate_trajectory, span_labels
    from baxter_tutor.learning.segmentation import estimate_velocity, uniform, velocity_windows

    real.require()
    traj = real.moving_arm(ETA_RECORDING)
    u = uniform(traj)
    labels = span_labels(u.times, u.joint_names, real.labels(ETA_RECORDING)["joints"])
    V = estimate_velocity(u.positions, 100, velocity_windows(traj))
    fit = calibrate_trajectory(
        traj, span_labels(traj.times, traj.joint_names, real.labels(ETA_RECORDING)["joints"])
    )
    keep = ~edge_mask(labels, 13) & fit.used

    def agreement(eta):
        return np.mean(fit.primitives.predict(V, eta=eta)[keep] == labels[keep])

    assert agreement(fit.eta) > agreement(fit.eta * 100) + 0.01
    assert agreement(fit.eta) > agreement(fit.eta / 100)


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
