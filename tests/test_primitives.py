"""Action primitives: k-means directions, degenerate joints, the eta rule and the labelled file."""

from __future__ import annotations

import numpy as np
import pytest

from baxter_tutor.errors import InputFileError
from baxter_tutor.learning.calibration import (
    LABELLED_FILE,
    calibrate_eta,
    calibrate_file,
    read_labelled,
)
from baxter_tutor.learning.primitives import (
    DEFAULT_ETA,
    ActionPrimitives,
    _kmeans3_brute,
    _kmeans3_sorted,
    kmeans_1d,
)


def _joystick_velocities(rng, n=3000):
    """Held-stick velocities: runs of 0, +0.4 and -0.4 rad/s with noise, shape (n,)."""
    levels = rng.choice([0.0, 0.4, -0.4], size=n // 100, p=[0.5, 0.25, 0.25])
    v = np.repeat(levels, 100)
    return v + rng.normal(0, 0.01, v.size)


def test_exact_kmeans_is_optimal_and_matches_scikit_learn():
    from sklearn.cluster import KMeans

    rng = np.random.default_rng(0)
    for _ in range(20):
        parts = [rng.normal(0, 0.02, 80), rng.normal(0.4, 0.05, 30)]
        parts.append(rng.normal(-0.3, 0.05, int(rng.integers(1, 40))))
        x = np.sort(np.concatenate(parts))
        assert _kmeans3_sorted(x) == _kmeans3_brute(x)
    v = _joystick_velocities(rng)
    ours = kmeans_1d(v)
    km = KMeans(n_clusters=3, n_init=10, random_state=0, tol=1e-12).fit(v.reshape(-1, 1))
    order = np.argsort(km.cluster_centers_.ravel())
    rank = np.empty(3, dtype=int)
    rank[order] = np.arange(3)
    np.testing.assert_array_equal(ours, rank[km.labels_])
    np.testing.assert_array_equal(kmeans_1d(v, method="sklearn"), ours)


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


def test_rule_is_the_papers_equation_two():
    rng = np.random.default_rng(2)
    V = _joystick_velocities(rng).reshape(-1, 1)
    prim = ActionPrimitives(eta=0.5).fit(V)
    v = np.linspace(-0.6, 0.6, 241).reshape(-1, 1)
    lp = prim.log_densities(v)[:, 0, :]
    p_stat = prim.stationary_probability(v)[:, 0]
    # p(r = 2 | v) is the stationary Gaussian's share of the three (equal priors)
    inside = np.abs(v[:, 0]) < 0.4
    share = np.exp(lp[:, 1]) / np.exp(lp).sum(axis=1)
    np.testing.assert_allclose(p_stat[inside], share[inside], atol=1e-12)
    expected = np.where(p_stat > 0.5, 2, np.where(lp[:, 0] > lp[:, 2], 1, 3))
    np.testing.assert_array_equal(prim.predict(v)[:, 0], expected)
    # a higher eta makes the stationary band narrower
    wide = (ActionPrimitives(eta=1e-20).fit(V).predict(v) == 2).sum()
    narrow = (ActionPrimitives(eta=0.99).fit(V).predict(v) == 2).sum()
    assert narrow < wide
    # faster than a moving cluster's mean is always moving
    assert np.all(prim.predict(np.array([[2.0], [-2.0]]), eta=1e-300)[:, 0] == [1, 3])


def test_joint_that_never_moves_is_always_stationary():
    rng = np.random.default_rng(3)
    V = np.column_stack([_joystick_velocities(rng), rng.normal(0, 0.01, 3000), np.zeros(3000)])
    prim = ActionPrimitives(eta=1.0).fit(V)  # even when nothing may be stationary
    assert list(prim.moving_) == [True, False, False]
    cls = prim.predict(V)
    assert np.all(cls[:, 1:] == 2)
    assert set(np.unique(ActionPrimitives().fit(V).predict(V)[:, 0])) == {1, 2, 3}


def test_joint_moving_one_way_only_has_one_moving_class():
    rng = np.random.default_rng(4)
    levels = rng.choice([0.0, 0.3, 0.6], size=30)
    v = np.repeat(levels, 100) + rng.normal(0, 0.01, 3000)
    prim = ActionPrimitives().fit(v.reshape(-1, 1))
    cls = prim.predict(v.reshape(-1, 1))[:, 0]
    assert set(np.unique(cls)) == {1, 2}
    assert np.all(cls[np.repeat(levels, 100) > 0] == 1)


def test_default_eta_is_the_one_computed_from_the_shipped_labelled_file():
    result = calibrate_file(LABELLED_FILE)
    assert result.eta == pytest.approx(DEFAULT_ETA, rel=1e-9)
    assert result.accuracy > 0.98
    assert ActionPrimitives().fit(np.zeros((5, 1)) + np.arange(5)[:, None]).eta_ == DEFAULT_ETA


def test_calibration_recovers_the_labels_it_was_given():
    rng = np.random.default_rng(5)
    v = _joystick_velocities(rng)
    labels = np.where(np.abs(v) < 0.2, 2, np.where(v > 0, 1, 3)).reshape(-1, 1)
    eta, acc, prim = calibrate_eta(v.reshape(-1, 1), labels)
    assert acc == 1.0
    assert np.all(prim.predict(v.reshape(-1, 1), eta=eta) == labels)
    with pytest.raises(ValueError, match="no labelled joint moves"):
        calibrate_eta(np.zeros((50, 1)) + rng.normal(0, 1e-3, (50, 1)), np.full((50, 1), 2))


def test_labelled_file_format(tmp_path):
    lt = read_labelled(LABELLED_FILE)
    assert lt.labels.shape == (lt.trajectory.n_steps, 7)
    assert set(np.unique(lt.labels)) == {1, 2, 3}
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
