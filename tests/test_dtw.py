"""DTW: exact against tslearn, band handling, no JIT in the learning path."""

from __future__ import annotations

import numpy as np
import pytest
from tslearn.metrics import dtw_path as ts_dtw_path

from baxter_tutor.learning.dtw import (
    band_cells,
    band_limits,
    band_offsets,
    band_samples,
    dtw_distance,
    dtw_path,
    warping_path,
)
from baxter_tutor.learning.metrics import dtw_rmse
from baxter_tutor.robot.trajectory import Trajectory


@pytest.mark.parametrize(
    ("n", "m", "r"),
    [(30, 40, None), (50, 37, 3), (20, 20, 0), (1, 5, None), (5, 1, 2), (64, 80, 7)],
)
def test_path_and_cost_equal_tslearn(n, m, r):
    rng = np.random.default_rng(n * 100 + m)
    a, b = rng.normal(size=(n, 3)), rng.normal(size=(m, 3))
    path, cost = dtw_path(a, b, r_samples=r)
    kw = {} if r is None else {"sakoe_chiba_radius": r}
    ref_path, ref_dist = ts_dtw_path(a, b, **kw)
    np.testing.assert_array_equal(path, np.asarray(ref_path))
    assert cost == pytest.approx(ref_dist**2, rel=1e-12, abs=1e-12)
    assert dtw_distance(a, b, r_samples=r) == pytest.approx(cost, rel=1e-12)


@pytest.mark.parametrize(("n", "m", "r"), [(120, 100, 3), (100, 110, 2), (90, 90, 2)])
def test_a_binding_band_matches_tslearns_sakoe_chiba_radius(n, m, r):
    """Smooth signals shifted in time, so the optimal path leaves the diagonal by more than
    the band allows: the band must bind (a higher cost than without it) and give tslearn's
    banded cost and path, with lengths that differ (the band widens by the difference)."""
    a = np.column_stack([np.sin(np.linspace(0, 6, n)), np.cos(np.linspace(0, 6, n))])
    b = np.column_stack([np.sin(np.linspace(-1.5, 6, m)), np.cos(np.linspace(-1.5, 6, m))])
    free_path, free = dtw_path(a, b)
    path, cost = dtw_path(a, b, r_samples=r)
    assert cost > free * (1 + 1e-6)
    ref_path, ref_dist = ts_dtw_path(a, b, sakoe_chiba_radius=r)
    np.testing.assert_array_equal(path, np.asarray(ref_path))
    assert cost == pytest.approx(ref_dist**2, rel=1e-12)
    lo, hi = band_limits(n, m, r)
    assert np.all(path[:, 1] >= lo[path[:, 0]]) and np.all(path[:, 1] <= hi[path[:, 0]])


def test_exact_ties_give_tslearns_cost_on_an_optimal_path():
    """On integer-valued series two predecessors can tie exactly; dtaidistance then takes the
    horizontal step where tslearn takes the vertical one. The cost must still be tslearn's
    and the returned cost the sum along the returned path."""
    rng = np.random.default_rng(3)
    differ = 0
    for _ in range(300):
        a = rng.integers(0, 3, size=(int(rng.integers(2, 8)), 1)).astype(float)
        b = rng.integers(0, 3, size=(int(rng.integers(2, 8)), 1)).astype(float)
        path, cost = dtw_path(a, b)
        ref_path, ref_dist = ts_dtw_path(a, b)
        assert cost == pytest.approx(ref_dist**2, abs=1e-12)
        assert cost == float(((a[path[:, 0]] - b[path[:, 1]]) ** 2).sum())
        differ += int(not np.array_equal(path, np.asarray(ref_path)))
    assert differ > 0  # ties do occur on such data, so the test exercises them


@pytest.mark.parametrize(("n", "m"), [(10, 60), (60, 10), (33, 34)])
def test_band_always_contains_a_path_even_with_zero_radius(n, m):
    a = np.linspace(0, 1, n).reshape(-1, 1)
    b = np.linspace(0, 1, m).reshape(-1, 1)
    path, cost = dtw_path(a, b, radius=0.0)
    assert np.isfinite(cost)
    assert tuple(path[0]) == (0, 0) and tuple(path[-1]) == (n - 1, m - 1)
    steps = np.diff(path, axis=0)
    assert np.all((steps >= 0) & (steps <= 1)) and np.all(steps.sum(axis=1) >= 1)
    lo, hi = band_limits(n, m, 0)
    assert np.all(path[:, 1] >= lo[path[:, 0]]) and np.all(path[:, 1] <= hi[path[:, 0]])


def test_time_warped_copy_costs_nothing():
    a = np.sin(np.linspace(0, 6, 80)).reshape(-1, 1)
    b = np.repeat(a, 2, axis=0)  # the same motion at half speed
    path, cost = dtw_path(a, b)
    assert cost == pytest.approx(0.0, abs=1e-20)
    assert path.shape[0] == b.shape[0]


def test_band_narrows_the_search_and_counts_cells():
    assert band_cells(100, 100, None) == 100 * 100
    assert band_cells(100, 100, 0.1) < 100 * 21 + 1
    assert band_cells(100, 120, 0.0) == sum(min(119, i + 20) - i + 1 for i in range(100))


def test_trajectory_dtw_rmse_uses_this_dtw():
    t = np.arange(200) / 100
    q = np.column_stack([np.sin(t), np.cos(t)])
    a = Trajectory(t, q, ("left_s0", "left_s1"))
    # the same motion with a 1 s pause in the middle: DTW sees no error, time-normalising does
    paused = np.vstack([q[:100], np.repeat(q[100:101], 100, axis=0), q[100:]])
    slow = Trajectory(np.arange(paused.shape[0]) / 100, paused, ("left_s0", "left_s1"))
    assert dtw_rmse(a, slow) == pytest.approx(0.0, abs=1e-12)
    assert a.rmse(slow) > 0.05


def test_bad_shapes_raise():
    with pytest.raises(ValueError):
        dtw_path(np.zeros((3, 2)), np.zeros((3, 3)))
    with pytest.raises(ValueError):
        dtw_path(np.zeros((3, 0)), np.zeros((3, 0)))
    with pytest.raises(ValueError):
        dtw_path(np.zeros((0, 2)), np.zeros((3, 2)))


def test_learning_path_compiles_nothing_at_run_time():
    """The first ``learn`` in a fresh process pays no JIT (docs/performance.md): learning
    the bundled demonstrations imports neither numba nor llvmlite."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from baxter_tutor.data import default_demo_paths\n"
        "from baxter_tutor.robot.sdk_csv import read_sdk_csv\n"
        "from baxter_tutor.learning.pipeline import learn_motion\n"
        "lm = learn_motion([read_sdk_csv(p) for p in default_demo_paths()[:2]])\n"
        "assert len(lm.segments) > 1\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('numba', 'llvmlite')))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_the_compiled_path_is_dtaidistances_tie_for_tie():
    """DBA's compiled DTW (``learning/_dtw_jit.py``) against dtaidistance's C: the same path
    on random data and on integer data full of exact ties, in narrow and wide bands (the
    kernel sums a row's distances two ways), and the same cost to the rounding."""
    from baxter_tutor.learning import _dtw_jit

    rng = np.random.default_rng(3)
    for trial in range(120):
        n, m = (int(v) for v in rng.integers(2, 70, 2))
        d = int(rng.integers(1, 5))
        a, b = rng.normal(size=(n, d)), rng.normal(size=(m, d))
        if trial % 3 == 0:
            a, b = np.round(a), np.round(b)
        for radius in (None, 0.0, 0.1, 0.4):
            r = band_samples(n, m, radius)
            ref = warping_path(a, b, r)
            rows, cols, cost = _dtw_jit.band_path(a, b, *band_offsets(n, m, r))
            np.testing.assert_array_equal(np.column_stack([rows, cols]), ref)
            diff = a[rows] - b[cols]
            assert cost == pytest.approx(float(np.sum(diff * diff)), rel=1e-12, abs=1e-12)
