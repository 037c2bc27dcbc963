"""Action primitives: per joint, each velocity sample is counter-clockwise, stationary or clockwise.

This is the paper's rule (section 3.1.1, equations 1 and 2), per joint ``j``:

1. k-means with k = 3 on the joint's sampled velocities;
2. a Gaussian ``N(mu_ji, sigma_ji^2)`` per cluster;
3. the cluster whose mean is nearest zero is *stationary* (class 2); the others are
   *counter-clockwise* (class 1) when their mean is positive and *clockwise* (class 3) when it
   is negative. Positive joint velocity is a counter-clockwise turn about the joint's +z axis
   by the right-hand rule (the URDF axis), hence class 1 = positive velocity;
4. equation (2): a sample is class 2 when the stationary likelihood of equation (1), the
   density ``p(r_j = 2 | v) = N(v | mu_j2, sigma_j2^2)``, exceeds the noise threshold ``eta``;
   otherwise class 1 or 3, whichever moving Gaussian is the more likely (never against the
   sample's own sign).

``eta`` is a density (unit: 1 / (rad/s)). A sample is stationary when its velocity is within
``sigma_j2 * sqrt(-2 ln(eta sigma_j2 sqrt(2 pi)))`` of ``mu_j2``: the stationary Gaussian's
spread sets the band, eta how far into its tails noise may reach. :func:`calibrate_eta`
computes it from a hand-labelled trajectory (``docs/learning.md``) and :data:`DEFAULT_ETA`
is its value on a hand-labelled real recording.

What this module adds to the paper, each measured in ``docs/learning.md``:

* **The stationary Gaussian is fitted to the core of its cluster**: its mean is the cluster's
  median and its standard deviation ``1.4826 * MAD`` (median absolute deviation), not the
  cluster's sample moments. Where a joint rests for a while and moves continuously otherwise
  (a wave, a hand-guided sweep), 3-means puts the slow parts of the motion into the cluster
  nearest zero; its sample standard deviation then measures that motion (0.08-0.6 rad/s on
  the real recordings), the band covers most of the wave and it is called still. The
  median and MAD are those of the resting samples as long as they are at least half the
  cluster (0.003-0.01 rad/s on the same recordings).
* **No joint-level gate here.** Whether a joint moves at all is decided by the segmentation
  on the *excursion* of its runs (``segmentation.MIN_EXCURSION``); the previous gate,
  Ashman's separation D >= 4 between clusters, flipped on the third decimal on a real wave
  (D 3.95-4.01 on jittered copies) because D measures how far apart two clusters are, not
  whether the joint moved.
* **k-means is solved exactly** (:func:`kmeans_1d`): optimal 1-D clusters are contiguous runs
  of the sorted values, and the optimal split points move monotonically (Grønlund et al.
  2017), so a divide-and-conquer dynamic programme finds the global optimum in
  ``O(k n log n)`` with no random starts. Above :data:`KMEANS_MAX_SAMPLES` samples it runs
  on that many evenly spaced order statistics, and Lloyd's iterations on all the samples
  polish the thresholds from there.
"""

from __future__ import annotations

from typing import Self

import numpy as np

#: Noise threshold (density, 1/(rad/s)) computed by
#: :func:`~baxter_tutor.learning.calibration.calibrate_trajectory` from the hand labels of the
#: real recording ``birlrobotics_open_drawer_s1_go_to_start_right`` (docs/learning.md, "eta");
#: ``tests/test_primitives.py`` recomputes it.
DEFAULT_ETA = 0.031246951924321833
#: The real recording :data:`DEFAULT_ETA` is calibrated on (in ``../shared/data/real-baxter``).
ETA_RECORDING = "birlrobotics_open_drawer_s1_go_to_start_right.csv"

CCW, STATIONARY, CW = 1, 2, 3

#: k-means runs on at most this many order statistics of a joint's velocities.
KMEANS_MAX_SAMPLES = 256
#: ``1.4826 * MAD`` estimates a Gaussian's standard deviation.
MAD_TO_SD = 1.4826

_SQRT_2PI = float(np.sqrt(2.0 * np.pi))


def _split_layer(
    prev: np.ndarray, cost, b_lo: int, b_hi: int, a_lo: int
) -> tuple[np.ndarray, np.ndarray]:
    """One layer of the k-means dynamic programme by divide and conquer, for J joints at once.

    ``prev`` shape ``(J, m + 1)``; ``cost(j, i, b)`` the sum of squares of joint ``j``'s
    sorted values ``i .. b - 1``. For every end ``b`` in ``b_lo .. b_hi`` (inclusive): the
    least ``prev[j, a] + cost(j, a, b)`` over ``a_lo <= a < b`` and the first ``a`` reaching
    it, arrays shape ``(J, m + 1)`` (entries outside ``b_lo .. b_hi`` unused). The best ``a``
    does not decrease with ``b``, so each level of the recursion is one vectorised pass over
    the candidates of every interval of every joint.
    """
    n_j, width = prev.shape
    best_cost = np.full((n_j, width), np.inf)
    best_at = np.zeros((n_j, width), dtype=np.int64)
    jid = np.arange(n_j)
    lo = np.full(n_j, b_lo)
    hi = np.full(n_j, b_hi + 1)  # exclusive
    olo = np.full(n_j, a_lo)
    ohi = np.full(n_j, b_hi - 1)
    flat_prev = prev.ravel()
    while lo.size:
        mid = (lo + hi) // 2
        up = np.minimum(ohi, mid - 1)
        cnt = up - olo + 1
        first = np.cumsum(cnt) - cnt
        grp = np.repeat(np.arange(mid.size), cnt)
        a = olo[grp] + (np.arange(grp.size) - first[grp])
        j = jid[grp]
        c = flat_prev[j * width + a] + cost(j, a, mid[grp])
        mn = np.minimum.reduceat(c, first)
        hit = np.flatnonzero(c <= mn[grp])
        gh = grp[hit]
        arg = a[hit[np.concatenate([[True], gh[1:] != gh[:-1]])]]
        best_cost[jid, mid] = mn
        best_at[jid, mid] = arg
        left = lo < mid
        right = mid + 1 < hi
        jid = np.concatenate([jid[left], jid[right]])
        lo, hi, olo, ohi = (
            np.concatenate([lo[left], mid[right] + 1]),
            np.concatenate([mid[left], hi[right]]),
            np.concatenate([olo[left], arg[right]]),
            np.concatenate([arg[left], ohi[right]]),
        )
    return best_cost, best_at


def kmeans_thresholds(
    V: np.ndarray, n_clusters: int = 3, *, max_samples: int | None = KMEANS_MAX_SAMPLES
) -> np.ndarray:
    """The k-means optimum of every column of ``V`` (n, J) as value thresholds between
    consecutive clusters, shape ``(J, n_clusters - 1)`` (a sample ``v`` is in cluster
    ``searchsorted(thresholds, v, side="right")``, clusters by increasing mean).

    Exact: clusters are contiguous in the sorted values, so the optimum is a dynamic
    programme over split points (:func:`_split_layer`), all joints at once. With
    ``max_samples`` (default :data:`KMEANS_MAX_SAMPLES`) and more samples than that, the
    programme runs on that many evenly spaced order statistics and Lloyd's iterations on all
    the samples polish the thresholds (:func:`_polish`). Every column needs more than
    ``n_clusters`` distinct values (:func:`kmeans_1d` handles fewer).
    """
    X = np.sort(np.asarray(V, dtype=float), axis=0).T  # (J, n), rows sorted
    n_j, n_all = X.shape
    xs = X
    if max_samples is not None and n_all > max_samples:
        xs = X[:, np.linspace(0, n_all - 1, max_samples).round().astype(np.int64)]
    m = xs.shape[1]
    k = n_clusters
    width = m + 1
    x = xs - xs.mean(axis=1, keepdims=True)  # centred: the prefix sums keep their precision
    zero = np.zeros((n_j, 1))
    s1 = np.concatenate([zero, np.cumsum(x, axis=1)], axis=1).ravel()
    s2 = np.concatenate([zero, np.cumsum(x * x, axis=1)], axis=1).ravel()

    def cost(j: np.ndarray, i: np.ndarray, b: np.ndarray) -> np.ndarray:
        lo, hi = j * width + i, j * width + b
        t = s1[hi] - s1[lo]
        return (s2[hi] - s2[lo]) - t * t / (b - i)

    rows = np.arange(n_j)[:, None]
    ends = np.arange(width)[None, :]
    layer = np.full((n_j, width), np.inf)
    layer[:, 1:] = cost(rows, np.zeros_like(ends[:, 1:]), ends[:, 1:])  # one cluster on x[:b]
    back = []
    for c in range(2, k):
        layer, at = _split_layer(layer, cost, c, m - (k - c), c - 1)
        back.append(at)
    a = np.arange(k - 1, m)[None, :]
    last = layer[:, k - 1 : m] + cost(rows, a, np.full_like(a, m))
    cut = np.empty((n_j, k + 1), dtype=np.int64)
    cut[:, k] = m
    cut[:, k - 1] = k - 1 + np.argmin(last, axis=1)
    for c, at in zip(range(k - 2, 0, -1), reversed(back), strict=True):
        cut[:, c] = at[np.arange(n_j), cut[:, c + 1]]
    cut[:, 0] = 0
    inner = cut[:, 1:-1]
    r = np.arange(n_j)[:, None]
    thresholds = 0.5 * (xs[r, inner - 1] + xs[r, inner])
    if m < n_all:
        thresholds = _polish(X, thresholds)
    return thresholds


def kmeans_1d(
    v: np.ndarray, n_clusters: int = 3, *, max_samples: int | None = KMEANS_MAX_SAMPLES
) -> np.ndarray:
    """Cluster labels shape ``(n,)`` of 1-D ``v``: the k-means optimum
    (:func:`kmeans_thresholds`), clusters numbered by increasing mean. Fewer than
    ``n_clusters + 1`` distinct values: one cluster per value."""
    x = np.asarray(v, dtype=float).reshape(-1)
    uniq = np.unique(x)
    if uniq.size <= n_clusters:
        return np.searchsorted(uniq, x).astype(np.int64)
    t = kmeans_thresholds(x.reshape(-1, 1), n_clusters, max_samples=max_samples)[0]
    return np.searchsorted(t, x, side="right").astype(np.int64)


def _polish(X: np.ndarray, thresholds: np.ndarray, max_iter: int = 50) -> np.ndarray:
    """Lloyd's iterations on every row of the sorted values ``X`` (J, n) from the sketch's
    ``thresholds`` (J, k - 1): each threshold moves to the midpoint of the cluster means on
    either side (running sums), until none moves. From the sketch's optimum this reaches
    the full data's optimum or a neighbour of it (``tests/test_primitives.py`` compares)."""
    n_j, n = X.shape
    centre = X.mean(axis=1, keepdims=True)
    s1 = np.concatenate([np.zeros((n_j, 1)), np.cumsum(X - centre, axis=1)], axis=1)
    # all rows searched at once: row j shifted by j * span keeps the rows apart
    span = float(np.ptp(X)) * 2.0 + 1.0
    shift = (np.arange(n_j) * span)[:, None]
    flat = (X + shift).ravel()
    base = (np.arange(n_j) * n)[:, None]
    r = np.arange(n_j)[:, None]

    def cuts_of(t: np.ndarray) -> np.ndarray:
        return np.searchsorted(flat, (t + shift).ravel(), side="right").reshape(t.shape) - base

    cuts = cuts_of(thresholds)
    for _ in range(max_iter):
        edges = np.concatenate([np.zeros((n_j, 1), int), cuts, np.full((n_j, 1), n)], axis=1)
        sizes = np.diff(edges, axis=1)
        if np.any(sizes < 1):
            break
        means = (s1[r, edges[:, 1:]] - s1[r, edges[:, :-1]]) / sizes + centre
        new_t = 0.5 * (means[:, 1:] + means[:, :-1])
        new = cuts_of(new_t)
        thresholds = new_t
        if np.array_equal(new, cuts):
            break
        cuts = new
    return thresholds


class ActionPrimitives:
    """Per-joint direction classes of velocity samples (scikit-learn's estimator conventions).

    Hyperparameters in ``__init__``, stored as given; fitted state in trailing-underscore
    attributes; ``fit`` returns ``self``. This class does not subclass scikit-learn's
    ``BaseEstimator``, so that the commands that segment a recording start without loading
    scikit-learn (docs/performance.md, "First call"); the estimator with ``BaseEstimator``'s
    ``get_params``, ``set_params``, ``clone`` and repr is
    :class:`baxter_tutor.learning.estimators.ActionPrimitives`, this class with that base.

    Parameters
    ----------
    n_clusters : int
        k of k-means; the paper's 3.
    eta : float or None
        Noise threshold on the stationary density ``N(v | mu_2, sigma_2^2)`` (1/(rad/s));
        ``None`` uses :data:`DEFAULT_ETA`.
    sigma_floor : float
        Smallest standard deviation (rad/s) of a cluster Gaussian, so a joint that is exactly
        still (a simulated recording without noise) has a finite density.

    Attributes (J = number of joints)
    ----------
    means_, stds_ : arrays, shape ``(J, n_clusters)``
        Mean and standard deviation (rad/s) of each k-means cluster, clusters sorted by mean
        (NaN when a joint had fewer distinct velocity values than clusters).
    cluster_class_ : int array, shape ``(J, n_clusters)``
        The class (1, 2, 3) each cluster stands for: a cluster whose mean lies inside the
        stationary band is stationary.
    stationary_index_ : int array, shape ``(J,)``
        The cluster nearest zero.
    stationary_mean_, stationary_std_ : arrays, shape ``(J,)``
        The stationary Gaussian: median and ``1.4826 * MAD`` of the stationary cluster.
    moving_ : bool array, shape ``(J,)``
        Whether some cluster of the joint is a direction of motion (informative only: the
        segmentation decides whether a joint moves from the excursion of its runs).
    eta_ : float
        The threshold in use.
    n_features_in_ : int
        J.
    """

    def __init__(
        self, n_clusters: int = 3, eta: float | None = None, sigma_floor: float = 1e-3
    ) -> None:
        self.n_clusters = n_clusters
        self.eta = eta
        self.sigma_floor = sigma_floor

    def fit(self, V: np.ndarray, y: None = None) -> Self:
        """Learn the per-joint clusters from velocities ``V`` shape ``(n_samples, J)`` (rad/s)."""
        V = np.asarray(V, dtype=float)
        if V.ndim == 1:
            V = V.reshape(-1, 1)
        if V.ndim != 2 or V.shape[0] < 2:
            raise ValueError(f"need velocities of shape (n >= 2, J), got {V.shape}")
        if not np.all(np.isfinite(V)):
            raise ValueError("velocities contain NaN or infinity")
        self.eta_ = float(DEFAULT_ETA if self.eta is None else self.eta)
        if not self.eta_ > 0:
            raise ValueError(f"eta must be a positive density, got {self.eta_}")
        k = self.n_clusters
        J = V.shape[1]
        self.means_ = np.full((J, k), np.nan)
        self.stds_ = np.full((J, k), np.nan)
        self.cluster_class_ = np.full((J, k), STATIONARY, dtype=np.int64)
        self.stationary_index_ = np.zeros(J, dtype=np.int64)
        self.stationary_mean_ = np.zeros(J)
        self.stationary_std_ = np.zeros(J)
        self.moving_ = np.zeros(J, dtype=bool)
        self.n_features_in_ = J
        distinct = np.array([np.unique(V[:, j]).size > k for j in range(J)])
        thresholds = np.zeros((J, k - 1))
        if np.any(distinct):
            thresholds[distinct] = kmeans_thresholds(V[:, distinct], k)
        for j in range(J):
            v = V[:, j]
            if distinct[j]:
                labels = np.searchsorted(thresholds[j], v, side="right")
            else:
                labels = kmeans_1d(v, k)
            present = [c for c in range(k) if np.any(labels == c)]
            for c in present:
                vc = v[labels == c]
                self.means_[j, c] = vc.mean()
                self.stds_[j, c] = max(vc.std(), self.sigma_floor)
            mu = self.means_[j]
            s = int(np.nanargmin(np.where(np.isnan(mu), np.inf, np.abs(mu))))
            self.stationary_index_[j] = s
            core = v[labels == s]
            med = float(np.median(core))
            self.stationary_mean_[j] = med
            self.stationary_std_[j] = max(
                MAD_TO_SD * float(np.median(np.abs(core - med))), self.sigma_floor
            )
        band = self.stationary_band()
        for j in range(J):
            for c in range(k):
                if c == self.stationary_index_[j] or np.isnan(self.means_[j, c]):
                    continue
                off = self.means_[j, c] - self.stationary_mean_[j]
                if abs(off) > band[j]:
                    self.cluster_class_[j, c] = CCW if off > 0 else CW
                    self.moving_[j] = True
        return self

    def log_densities(self, V: np.ndarray) -> np.ndarray:
        """``log N(v | mu, sigma^2)`` per class, shape ``(n, J, 3)`` for classes 1, 2, 3.

        Equation (1) in logs (far from a cluster the densities underflow). A moving class's
        density is the largest of its clusters' Gaussians (``-inf`` if it has none).
        """
        V = self._check(V)
        n, J = V.shape
        out = np.full((n, J, 3), -np.inf)
        out[:, :, 1] = _log_gauss(V, self.stationary_mean_, self.stationary_std_)
        for j in range(J):
            for c in range(self.n_clusters):
                cls = self.cluster_class_[j, c]
                if cls == STATIONARY or np.isnan(self.means_[j, c]):
                    continue
                lp = _log_gauss(V[:, j], self.means_[j, c], self.stds_[j, c])
                out[:, j, cls - 1] = np.maximum(out[:, j, cls - 1], lp)
        return out

    def densities(self, V: np.ndarray) -> np.ndarray:
        """The class densities of equation (1), shape ``(n, J, 3)`` (see :meth:`log_densities`)."""
        return np.exp(self.log_densities(V))

    def log_stationary_density(self, V: np.ndarray) -> np.ndarray:
        """``log p(r_j = 2 | v) = log N(v | mu_j2, sigma_j2^2)``, shape ``(n, J)``."""
        V = self._check(V)
        return _log_gauss(V, self.stationary_mean_, self.stationary_std_)

    def stationary_band(self, eta: float | None = None) -> np.ndarray:
        """Half-width (rad/s) of the stationary band around ``mu_j2`` at ``eta``, shape ``(J,)``.

        0 where the stationary Gaussian's peak density is below ``eta`` (nothing is stationary).
        """
        e = self.eta_ if eta is None else float(eta)
        arg = -2.0 * np.log(e * self.stationary_std_ * _SQRT_2PI)
        return self.stationary_std_ * np.sqrt(np.maximum(arg, 0.0))

    def _check(self, V: np.ndarray) -> np.ndarray:
        V = np.asarray(V, dtype=float).reshape(len(V), -1)
        if V.shape[1] != self.n_features_in_:
            raise ValueError(f"fitted on {self.n_features_in_} joints, got {V.shape[1]}")
        return V

    def moving_class(self, V: np.ndarray) -> np.ndarray:
        """The class each sample would get if it were not stationary, shape ``(n, J)``: 1 or 3
        by the larger moving likelihood, never against the sample's own sign."""
        V2 = self._check(V)
        lp = self.log_densities(V2)
        cls = np.where(lp[:, :, 0] > lp[:, :, 2], CCW, CW)
        tie = lp[:, :, 0] == lp[:, :, 2]  # only when neither exists
        above = V2 > self.stationary_mean_
        cls = np.where(tie, np.where(above, CCW, CW), cls)
        return np.where(above, np.where(cls == CW, CCW, cls), np.where(cls == CCW, CW, cls))

    def predict(self, V: np.ndarray, eta: float | None = None) -> np.ndarray:
        """Classes shape ``(n, J)`` in {1 ccw, 2 stationary, 3 cw} for velocities ``V`` (n, J).

        Equation (2): 2 where ``N(v | mu_j2, sigma_j2^2) > eta``, else the more likely of 1, 3.
        """
        V2 = self._check(V)
        eta_v = self.eta_ if eta is None else float(eta)
        log_eta = np.log(eta_v) if eta_v > 0 else -np.inf
        cls = np.where(self.log_stationary_density(V2) > log_eta, STATIONARY, self.moving_class(V2))
        return cls.astype(np.int8)

    def fit_predict(self, V: np.ndarray, y: None = None) -> np.ndarray:
        """``fit(V).predict(V)``: classes shape ``(n, J)``."""
        return self.fit(V).predict(V)


def _log_gauss(v: np.ndarray, mu: np.ndarray | float, sigma: np.ndarray | float) -> np.ndarray:
    z = (v - mu) / sigma
    return -0.5 * z * z - np.log(np.asarray(sigma) * _SQRT_2PI)
