"""DBA: equal to tslearn from the same start, medoid start, spread, distances, down-sampling."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from baxter_tutor.learning import dba
from baxter_tutor.learning.dba import DBA, medoid_index
from baxter_tutor.learning.dtw import dtw_distance, dtw_path

#: Agreement with tslearn's dtw_barycenter_averaging given the same initial barycenter, band
#: and number of iterations (float rounding only).
TSLEARN_TOL = 1e-10


def _tslearn_dba(X, init, n_iter, r=None):
    from tslearn.barycenters import dtw_barycenter_averaging

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return dtw_barycenter_averaging(
            X,
            init_barycenter=init,
            max_iter=n_iter,
            tol=0.0,
            metric_params=None if r is None else {"sakoe_chiba_radius": r},
        )


def _warped_sines():
    """Four time-warped, slightly noisy copies of an 8 s two-joint motion at 100 Hz."""
    rng = np.random.default_rng(5)
    t = np.arange(0, 8, 0.01)
    X = []
    for k in range(4):
        warp = t * (1 + 0.05 * (k - 1.5)) + 0.2 * np.sin(t / 3 + k)
        X.append(
            np.column_stack([np.sin(warp), np.clip(warp - 3, 0, 2)])
            + rng.normal(0, 1e-3, (t.size, 2))
        )
    return X


@pytest.fixture(params=["numpy", "compiled"])
def kernels(request, monkeypatch):
    """Each test that takes this runs on both of DBA's implementations: dtaidistance's C
    with numpy (a fresh process) and the compiled kernels (after ``dba.warm_up``)."""
    monkeypatch.setattr(dba, "_JIT", None)  # restored after the test
    if request.param == "compiled":
        dba.warm_up()
    return request.param


def _walks(rng, lengths, d=3):
    return [np.cumsum(rng.normal(size=(n, d)), axis=0) for n in lengths]


def test_equals_tslearn_on_different_lengths_full_dtw(kernels):
    X = _walks(np.random.default_rng(1), (40, 52, 47, 45))
    m = DBA(n_iter=5, radius=None, downsample_hz=None, tol=0.0, weighting="samples").fit(X)
    ref = _tslearn_dba(X, X[m.medoid_index_], 5)
    assert m.n_iter_ == 5
    np.testing.assert_allclose(m.barycenter_, ref, atol=TSLEARN_TOL, rtol=0)


def test_equals_tslearn_with_a_band(kernels):
    X = _walks(np.random.default_rng(2), (50, 50, 50, 50))
    m = DBA(n_iter=4, radius=0.1, downsample_hz=None, tol=0.0, weighting="samples").fit(X)
    ref = _tslearn_dba(X, X[m.medoid_index_], 4, r=5)  # ceil(0.1 * 50)
    np.testing.assert_allclose(m.barycenter_, ref, atol=TSLEARN_TOL, rtol=0)


def test_one_vote_per_series_keeps_a_lingering_series_from_setting_a_sample():
    """Three demonstrations hold a joint at 0 while another joint moves; the fourth makes an
    extra excursion of the first joint (up to 0.5 and back) there. DTW matches the whole
    excursion to a few samples of the average: with Petitjean's update (tslearn's) that one
    series sets those samples, a spike; with one vote per series it moves them by at most a
    quarter of its mean there."""
    t = np.linspace(0, 1, 200)
    base = np.column_stack([np.zeros_like(t), t])
    bump = 0.5 * np.sin(np.linspace(0, np.pi, 60))
    odd = np.vstack([base[:100], np.column_stack([bump, np.full(60, t[100])]), base[100:]])
    X = [base, base.copy(), base.copy(), odd]
    kw = {"radius": None, "downsample_hz": None, "tol": 0.0, "n_iter": 5}
    samples = DBA(weighting="samples", **kw).fit(X, init_barycenter=base).barycenter_
    series = DBA(weighting="series", **kw).fit(X, init_barycenter=base).barycenter_
    assert samples[:, 0].max() > 0.2  # the spike
    assert series[:, 0].max() <= 0.5 / 4 + 1e-12
    with pytest.raises(ValueError, match="weighting"):
        DBA(weighting="mean").fit(X)


def test_one_vote_update_keeps_the_lowest_cost_barycenter():
    """One vote per series is not the least-squares step, so the mean DTW cost can rise from
    one iteration to the next (it does here, after three falls). The iterations must then
    stop and return the barycenter with the lowest cost seen, not the update after the rise.
    The reference sequence of barycenters is recomputed here step by step, with the
    one-vote update written out in plain numpy (not the module's own accumulation)."""
    X = _warped_sines()
    m = DBA(downsample_hz=None, tol=0.0, n_iter=50).fit(X)
    bary, costs = X[m.medoid_index_], []
    for _ in range(50):
        sums, cnt = np.zeros_like(bary), np.zeros(len(bary))
        cost = 0.0
        for x in X:
            path, c = dtw_path(bary, x, 0.1)
            for i in range(len(bary)):  # each series votes once per barycenter sample:
                matched = x[path[path[:, 0] == i, 1]]  # the mean of what it matched there
                sums[i] += matched.mean(axis=0)
                cnt[i] += 1
            cost += c / len(X)
        if costs and cost >= costs[-1]:
            break
        costs.append(cost)
        bary = sums / cnt[:, None]
    assert len(costs) < 50 and len(costs) >= 2  # it did rise
    assert m.cost_ == pytest.approx(min(costs), rel=1e-12)
    assert m.n_iter_ == len(costs)


def test_medoid_minimises_the_summed_dtw_cost():
    X = _walks(np.random.default_rng(3), (30, 34, 31, 33, 29))
    sums = [sum(dtw_distance(a, b, 0.1) for b in X) for a in X]
    assert medoid_index(X, 0.1) == int(np.argmin(sums))
    assert DBA(downsample_hz=None).fit(X).medoid_index_ == int(np.argmin(sums))


def test_identical_demos_give_themselves_zero_spread_and_distance():
    x = np.cumsum(np.random.default_rng(4).normal(size=(60, 2)), axis=0)
    m = DBA(downsample_hz=None).fit([x, x.copy(), x.copy()])
    np.testing.assert_allclose(m.barycenter_, x, atol=1e-12)
    assert m.spread_.shape == x.shape and np.all(m.spread_ < 1e-6)
    assert np.all(m.distances_ < 1e-9)


def test_spread_and_distances_measure_disagreement():
    t = np.linspace(0, 2 * np.pi, 200)
    base = np.column_stack([np.sin(t), np.cos(t)])
    offsets = [0.0, 0.1, -0.1, 0.5]
    X = [base + o for o in offsets]
    m = DBA(downsample_hz=None).fit(X)
    assert m.spread_.mean() > 0.05  # the offsets alone have a std of 0.23
    assert int(np.argmax(m.distances_)) == 3
    # distance = DTW RMSE of the demo to the barycenter
    path, c = dtw_path(m.barycenter_, X[3], 0.1)
    assert m.distances_[3] == pytest.approx(np.sqrt(c / (path.shape[0] * 2)))


def test_downsampled_average_is_close_to_the_full_rate_one_and_keeps_the_rate():
    X = _warped_sines()
    full = DBA(downsample_hz=None).fit(X, sample_hz=100)
    low = DBA(downsample_hz=25).fit(X, sample_hz=100)
    assert low.barycenter_.shape == full.barycenter_.shape == X[low.medoid_index_].shape
    path, c = dtw_path(low.barycenter_, full.barycenter_)
    assert np.sqrt(c / (path.shape[0] * 2)) < 0.01
    # iterations at 1/16 the cells, then one refinement and the final alignment at full rate
    assert low.cells_ < full.cells_ / 2


def test_deterministic_and_validates_input():
    X = _walks(np.random.default_rng(6), (40, 44, 41))
    a = DBA().fit(X, sample_hz=100).barycenter_
    b = DBA().fit(X, sample_hz=100).barycenter_
    np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match="fewer than 2"):
        DBA().fit([np.zeros((1, 3)), np.zeros((5, 3))])
    with pytest.raises(ValueError, match="shape"):
        DBA().fit([np.zeros((5, 3)), np.zeros((5, 2))])


def test_distances_can_be_over_the_positions_only():
    """With velocities appended to the series, the outlier distances stay in rad of position."""
    rng = np.random.default_rng(7)
    X = _walks(rng, (40, 44, 41))
    aug = [np.hstack([x, 10.0 * np.gradient(x, axis=0)]) for x in X]
    m = DBA(downsample_hz=None).fit(aug, distance_dims=3)
    for k, x in enumerate(aug):
        path, _ = dtw_path(m.barycenter_, x, 0.1)
        d = m.barycenter_[path[:, 0], :3] - x[path[:, 1], :3]
        assert m.distances_[k] == pytest.approx(np.sqrt(np.mean(d**2)))
    assert m.spread_.shape == m.barycenter_.shape == (X[m.medoid_index_].shape[0], 6)


# ------------------------------------------------------------------ multi-resolution
def test_reading_along_a_warp_keeps_every_sample_and_reads_points_where_slow(kernels):
    from baxter_tutor.learning.dba import _read_along

    x = np.cumsum(np.random.default_rng(8).normal(size=(41, 2)), axis=0)
    np.testing.assert_array_equal(_read_along(x, np.arange(41.0)), x)  # identity: x itself
    fast = _read_along(x, np.arange(0.0, 41.0, 2.0))  # two samples per position
    inner = 0.25 * x[1:-2:2] + 0.5 * x[2:-1:2] + 0.25 * x[3::2]  # the interpolant's mean
    np.testing.assert_allclose(fast[1:-1], inner, atol=1e-12)
    slow = _read_along(x, np.linspace(0.0, 40.0, 161))  # four positions per sample
    np.testing.assert_allclose(
        slow,
        np.column_stack(
            [np.interp(np.linspace(0, 40, 161), np.arange(41), x[:, k]) for k in range(2)]
        ),
        atol=1e-12,
    )


def test_following_an_alignment_reads_its_mean_positions(kernels):
    from baxter_tutor.learning.dba import _follow, _Match

    rows = np.array([0, 0, 1, 2, 2, 3])
    cols = np.array([0, 1, 2, 3, 4, 5], dtype=float)
    guide = _Match(rows, cols, np.zeros((6, 1)), 0.0)
    np.testing.assert_allclose(_follow(guide, 1.0, 4, 6), [0.0, 2.0, 3.5, 5.0])
    up = _follow(guide, 4.0, 13, 21)  # the same alignment at 4x the rate
    assert up[0] == 0.0 and up[-1] == 20.0 and np.all(np.diff(up) >= 0)
    np.testing.assert_allclose(up[4], 8.0)


def test_guided_multi_resolution_dba_matches_the_exact_one_with_far_fewer_cells():
    X = _warped_sines()
    exact = DBA(guide_radius=None, refine_radius=None, medoid_hz=None).fit(X, sample_hz=100)
    fast = DBA().fit(X, sample_hz=100)
    assert fast.medoid_index_ == exact.medoid_index_
    assert fast.barycenter_.shape == exact.barycenter_.shape
    path, c = dtw_path(fast.barycenter_, exact.barycenter_)
    assert np.sqrt(c / (path.shape[0] * 2)) < 0.005
    np.testing.assert_allclose(fast.distances_, exact.distances_, rtol=0.2, atol=2e-3)
    assert fast.cells_ < exact.cells_ / 3  # 8 s only: the exact first iteration weighs most


def _fitted(model: DBA) -> list:
    return [
        model.barycenter_,
        model.spread_,
        model.distances_,
        model.cost_,
        model.n_iter_,
        model.medoid_index_,
        model.cells_,
    ]


@pytest.mark.parametrize(
    "params",
    [
        {},  # multi-resolution, guided, one vote per series
        {"weighting": "samples"},
        {"downsample_hz": None, "weighting": "samples", "n_iter": 4},  # plain DBA
        {"guide_radius": None, "refine_radius": None, "medoid_hz": None},
    ],
)
def test_the_compiled_kernels_give_the_same_bits(params, monkeypatch):
    """dtaidistance + numpy and the compiled kernels are one computation: same paths, tie
    for tie, and the same floating-point operations in the same order."""
    X = _warped_sines()
    X[2] = X[2][::2].repeat(2, axis=0)[: X[2].shape[0] - 37]  # lingering and a faster pace
    init = X[1][:700]
    monkeypatch.setattr(dba, "_JIT", None)
    plain = [_fitted(DBA(**params).fit(X)), _fitted(DBA(**params).fit(X, init_barycenter=init))]
    medoid = medoid_index(X)
    dba.warm_up()
    assert dba._JIT is not None
    handed = []
    real_pool = dba._pool
    monkeypatch.setattr(dba, "_pool", lambda: handed.append(1) or real_pool())
    monkeypatch.setattr(dba, "_PARALLEL_CELLS", 0)  # every alignment goes to the threads
    for workers in (1, 2):  # one at a time, and the independent alignments on two threads
        monkeypatch.setattr(dba, "_WORKERS", workers)
        handed.clear()
        compiled = [
            _fitted(DBA(**params).fit(X)),
            _fitted(DBA(**params).fit(X, init_barycenter=init)),
        ]
        for a, b in zip(plain, compiled, strict=True):
            for u, v in zip(a, b, strict=True):
                np.testing.assert_array_equal(u, v)
        assert medoid_index(X) == medoid
        assert bool(handed) == (workers == 2)  # the threads were used, or not


def test_a_fit_large_enough_to_pay_for_them_loads_the_kernels(monkeypatch):
    monkeypatch.setattr(dba, "_JIT", None)
    monkeypatch.setattr(dba, "_JIT_CELLS", 1e12)
    DBA().fit(_warped_sines())
    assert dba._JIT is None  # a few demonstrations: dtaidistance and numpy
    monkeypatch.setattr(dba, "_JIT_CELLS", 1000)
    DBA().fit(_warped_sines())
    assert dba._JIT is not None
