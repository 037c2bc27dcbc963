"""Action primitives: per joint, each velocity sample is counter-clockwise, stationary or clockwise.

This is the paper's rule (section 3.1.1, equations 1 and 2), per joint ``j``:

1. k-means with k = 3 on the joint's sampled velocities;
2. a Gaussian ``N(mu_ji, sigma_ji^2)`` per cluster (the cluster's sample mean and variance);
3. the cluster whose mean is nearest zero is *stationary* (class 2); the others are
   *counter-clockwise* (class 1) when their mean is positive and *clockwise* (class 3) when it
   is negative. Positive joint velocity is a counter-clockwise turn about the joint's +z axis
   by the right-hand rule (the URDF axis), hence class 1 = positive velocity;
4. a sample is class 2 when its stationary density ``N(v | mu_j2, sigma_j2^2)`` exceeds the
   noise threshold ``eta``, otherwise class 1 or 3, whichever Gaussian is the more likely.

``eta`` is a density (unit: 1 / (rad/s)); :func:`calibrate_eta` computes it from a
hand-labelled trajectory (the rule is in ``docs/learning.md``) and :data:`DEFAULT_ETA` is its
value on the labelled demonstration shipped in ``learning/data/labelled.csv``.

Two cases the paper leaves open:

* a cluster whose mean speed is below ``min_speed`` is noise, not motion: it joins the
  stationary cluster (whose Gaussian is then fitted to the union). A joint that never moves
  therefore has only a stationary class and is always 2, whatever ``eta``;
* a joint that moves in one direction only keeps one moving class; when both remaining
  clusters have the same sign they both vote for that class (its density is the larger of
  the two).

k-means: in one dimension the clusters of an optimal k-means solution are contiguous runs of
the sorted values, so the exact optimum is found by trying every pair of split points with
prefix sums (numba, a few ms for 3000 samples). scikit-learn's ``KMeans`` reaches the same
partition from its k-means++ starts on this kind of data (tested) but importing scikit-learn
takes 1.4 s here, most of the 2 s budget for a first ``learn``; ``kmeans="sklearn"`` uses it.
"""

from __future__ import annotations

import numpy as np

from baxter_tutor.learning._jit import njit

#: Noise threshold (density, 1/(rad/s)) computed by :func:`calibrate_file` from the shipped
#: ``learning/data/labelled.csv``; ``tests/test_primitives.py`` recomputes it.
DEFAULT_ETA = 1.4051394286433002e-23

CCW, STATIONARY, CW = 1, 2, 3

_SQRT_2PI = float(np.sqrt(2.0 * np.pi))


@njit()
def _kmeans3_sorted(x):  # pragma: no cover - compiled
    """Optimal 3-means split of sorted ``x``: returns (a, b) with clusters x[:a], x[a:b], x[b:].

    For each first split ``a`` the best second split ``b(a)`` is non-decreasing in ``a`` (the
    1-D sum-of-squares cost is Monge), so divide and conquer over ``a`` finds every ``b(a)``
    in O(n log n) instead of trying all pairs.
    """
    n = x.shape[0]
    s1 = np.zeros(n + 1)
    s2 = np.zeros(n + 1)
    for i in range(n):
        s1[i + 1] = s1[i] + x[i]
        s2[i + 1] = s2[i] + x[i] * x[i]
    best = np.inf
    ba = 1
    bb = 2
    # stack of (a_lo, a_hi, b_lo, b_hi), inclusive ranges
    stack = np.empty((64 + 4 * n, 4), dtype=np.int64)
    top = 0
    stack[0, 0] = 1
    stack[0, 1] = n - 2
    stack[0, 2] = 2
    stack[0, 3] = n - 1
    top = 1
    while top > 0:
        top -= 1
        a_lo = stack[top, 0]
        a_hi = stack[top, 1]
        b_lo = stack[top, 2]
        b_hi = stack[top, 3]
        if a_lo > a_hi:
            continue
        a = (a_lo + a_hi) // 2
        c0 = s2[a] - s1[a] * s1[a] / a
        lo = b_lo if b_lo > a + 1 else a + 1
        bestb = lo
        bestc = np.inf
        for b in range(lo, b_hi + 1):
            m1 = s1[b] - s1[a]
            c1 = (s2[b] - s2[a]) - m1 * m1 / (b - a)
            m2 = s1[n] - s1[b]
            c2 = (s2[n] - s2[b]) - m2 * m2 / (n - b)
            c = c1 + c2
            if c < bestc:
                bestc = c
                bestb = b
        if c0 + bestc < best:
            best = c0 + bestc
            ba = a
            bb = bestb
        stack[top, 0] = a_lo
        stack[top, 1] = a - 1
        stack[top, 2] = b_lo
        stack[top, 3] = bestb
        stack[top + 1, 0] = a + 1
        stack[top + 1, 1] = a_hi
        stack[top + 1, 2] = bestb
        stack[top + 1, 3] = b_hi
        top += 2
    return ba, bb


@njit()
def _kmeans3_brute(x):  # pragma: no cover - compiled
    """All-pairs reference for :func:`_kmeans3_sorted` (tests)."""
    n = x.shape[0]
    s1 = np.zeros(n + 1)
    s2 = np.zeros(n + 1)
    for i in range(n):
        s1[i + 1] = s1[i] + x[i]
        s2[i + 1] = s2[i] + x[i] * x[i]
    best = np.inf
    ba = 1
    bb = 2
    for a in range(1, n - 1):
        c0 = s2[a] - s1[a] * s1[a] / a
        for b in range(a + 1, n):
            m1 = s1[b] - s1[a]
            c1 = (s2[b] - s2[a]) - m1 * m1 / (b - a)
            m2 = s1[n] - s1[b]
            c2 = (s2[n] - s2[b]) - m2 * m2 / (n - b)
            c = c0 + c1 + c2
            if c < best:
                best = c
                ba = a
                bb = b
    return ba, bb


def kmeans_1d(
    v: np.ndarray, n_clusters: int = 3, *, method: str = "exact", random_state: int | None = 0
) -> np.ndarray:
    """Cluster labels shape ``(n,)`` of 1-D ``v``, clusters numbered by increasing mean.

    ``method="exact"`` is the optimal solution (k = 3 only); ``"sklearn"`` runs
    ``sklearn.cluster.KMeans(n_clusters, n_init=10, random_state)``.
    """
    v = np.asarray(v, dtype=float).reshape(-1)
    uniq = np.unique(v)
    if uniq.size <= n_clusters:
        return np.searchsorted(uniq, v).astype(np.int64)
    if method == "sklearn":
        from sklearn.cluster import KMeans

        km = KMeans(n_clusters=n_clusters, n_init=10, random_state=random_state).fit(
            v.reshape(-1, 1)
        )
        order = np.argsort(km.cluster_centers_.ravel())
        rank = np.empty(n_clusters, dtype=np.int64)
        rank[order] = np.arange(n_clusters)
        return rank[km.labels_]
    if method != "exact" or n_clusters != 3:
        raise ValueError("exact k-means is implemented for k = 3; use method='sklearn'")
    order = np.argsort(v, kind="stable")
    a, b = _kmeans3_sorted(v[order])
    labels = np.empty(v.size, dtype=np.int64)
    labels[order[:a]] = 0
    labels[order[a:b]] = 1
    labels[order[b:]] = 2
    return labels


class ActionPrimitives:
    """Per-joint direction classes of velocity samples (scikit-learn conventions).

    Parameters
    ----------
    n_clusters : int
        k of k-means; the paper's 3.
    eta : float or None
        Noise threshold on the stationary density; ``None`` uses :data:`DEFAULT_ETA`.
    min_speed : float
        Clusters whose mean speed (rad/s) is below this are noise and join the stationary one.
    sigma_floor : float
        Smallest standard deviation (rad/s) of a cluster Gaussian, so a joint that is exactly
        still (a simulated recording without noise) has a finite density.
    kmeans : {"exact", "sklearn"}
        Optimal 1-D k-means (default) or scikit-learn's ``KMeans``.
    random_state : int or None
        Seed for ``kmeans="sklearn"``.

    Attributes (J = number of joints)
    ----------
    means_, stds_ : arrays, shape ``(J, 3)``
        Mean and standard deviation (rad/s) of each k-means cluster, clusters sorted by mean
        (NaN when a joint had fewer than three distinct velocity values).
    cluster_class_ : int array, shape ``(J, 3)``
        The class (1, 2, 3) each cluster stands for.
    stationary_index_ : int array, shape ``(J,)``
        The cluster nearest zero, whose Gaussian (refitted on every class-2 cluster's samples)
        is the stationary one.
    stationary_mean_, stationary_std_ : arrays, shape ``(J,)``
    moving_ : bool array, shape ``(J,)``
        Whether the joint has any moving class.
    eta_ : float
        The threshold in use.
    """

    def __init__(
        self,
        n_clusters: int = 3,
        eta: float | None = None,
        min_speed: float = 0.05,
        sigma_floor: float = 1e-3,
        kmeans: str = "exact",
        random_state: int | None = 0,
    ) -> None:
        self.n_clusters = n_clusters
        self.eta = eta
        self.min_speed = min_speed
        self.sigma_floor = sigma_floor
        self.kmeans = kmeans
        self.random_state = random_state

    def get_params(self, deep: bool = True) -> dict[str, object]:
        names = ("n_clusters", "eta", "min_speed", "sigma_floor", "kmeans", "random_state")
        return {k: getattr(self, k) for k in names}

    def set_params(self, **params: object) -> ActionPrimitives:
        for k, v in params.items():
            if k not in self.get_params():
                raise ValueError(f"unknown parameter {k!r}")
            setattr(self, k, v)
        return self

    def __repr__(self) -> str:
        return (
            "ActionPrimitives("
            + ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
            + ")"
        )

    def fit(self, V: np.ndarray, y: None = None) -> ActionPrimitives:
        """Learn the per-joint clusters from velocities ``V`` shape ``(n_samples, J)`` (rad/s)."""
        V = np.asarray(V, dtype=float)
        if V.ndim == 1:
            V = V.reshape(-1, 1)
        if V.ndim != 2 or V.shape[0] < 2:
            raise ValueError(f"need velocities of shape (n >= 2, J), got {V.shape}")
        if not np.all(np.isfinite(V)):
            raise ValueError("velocities contain NaN or infinity")
        k = self.n_clusters
        J = V.shape[1]
        self.means_ = np.full((J, k), np.nan)
        self.stds_ = np.full((J, k), np.nan)
        self.cluster_class_ = np.full((J, k), STATIONARY, dtype=np.int64)
        self.stationary_index_ = np.zeros(J, dtype=np.int64)
        self.stationary_mean_ = np.zeros(J)
        self.stationary_std_ = np.zeros(J)
        self.moving_ = np.zeros(J, dtype=bool)
        for j in range(J):
            v = V[:, j]
            labels = kmeans_1d(v, k, method=self.kmeans, random_state=self.random_state)
            present = [c for c in range(k) if np.any(labels == c)]
            for c in present:
                vc = v[labels == c]
                self.means_[j, c] = vc.mean()
                self.stds_[j, c] = max(vc.std(), self.sigma_floor)
            mu = self.means_[j]
            s = int(np.nanargmin(np.where(np.isnan(mu), np.inf, np.abs(mu))))
            self.stationary_index_[j] = s
            still = np.zeros(v.size, dtype=bool)
            for c in present:
                if c == s or abs(mu[c]) < self.min_speed:
                    self.cluster_class_[j, c] = STATIONARY
                    still |= labels == c
                else:
                    self.cluster_class_[j, c] = CCW if mu[c] > 0 else CW
                    self.moving_[j] = True
            self.stationary_mean_[j] = v[still].mean()
            self.stationary_std_[j] = max(v[still].std(), self.sigma_floor)
        self.n_features_in_ = J
        self.eta_ = float(DEFAULT_ETA if self.eta is None else self.eta)
        return self

    def log_densities(self, V: np.ndarray) -> np.ndarray:
        """``log N(v | mu, sigma^2)`` per class, shape ``(n, J, 3)`` for classes 1, 2, 3.

        A moving class's density is the largest of its clusters' Gaussians (``-inf`` if it
        has none). Logs, because far from a cluster the densities underflow.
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

    def stationary_probability(self, V: np.ndarray) -> np.ndarray:
        """``p(r_j = 2 | v)``, shape ``(n, J)``: the stationary Gaussian's share of all three.

        Equal priors: ``N_2(v) / (N_1(v) + N_2(v) + N_3(v))``, computed in logs. A sample
        at least as fast as a moving cluster's mean (on that cluster's side) counts as moving
        (probability 0) even where a wide stationary Gaussian's tail would win.
        """
        V = self._check(V)
        lp = self.log_densities(V)
        top = lp.max(axis=2, keepdims=True)
        w = np.exp(lp - top)
        prob = w[:, :, 1] / w.sum(axis=2)
        for j in range(V.shape[1]):
            for c in range(self.n_clusters):
                mu = self.means_[j, c]
                if self.cluster_class_[j, c] == STATIONARY or np.isnan(mu):
                    continue
                beyond = V[:, j] >= mu if mu > 0 else V[:, j] <= mu
                prob[beyond, j] = 0.0
        return prob

    def _check(self, V: np.ndarray) -> np.ndarray:
        V = np.asarray(V, dtype=float).reshape(len(V), -1)
        if V.shape[1] != self.n_features_in_:
            raise ValueError(f"fitted on {self.n_features_in_} joints, got {V.shape[1]}")
        return V

    def predict(self, V: np.ndarray, eta: float | None = None) -> np.ndarray:
        """Classes shape ``(n, J)`` in {1 ccw, 2 stationary, 3 cw} for velocities ``V`` (n, J).

        Equation (2): 2 where ``p(r_j = 2 | v) > eta``, else the more likely of 1 and 3.
        """
        V2 = self._check(V)
        eta_v = self.eta_ if eta is None else float(eta)
        lp = self.log_densities(V2)
        moving_cls = np.where(lp[:, :, 0] > lp[:, :, 2], CCW, CW)
        tie = lp[:, :, 0] == lp[:, :, 2]  # only when neither exists
        moving_cls = np.where(tie, np.where(V2 > 0, CCW, CW), moving_cls)
        cls = np.where(self.stationary_probability(V2) > eta_v, STATIONARY, moving_cls)
        cls[:, ~self.moving_] = STATIONARY
        return cls.astype(np.int8)

    def fit_predict(self, V: np.ndarray, y: None = None) -> np.ndarray:
        return self.fit(V).predict(V)


def _log_gauss(v: np.ndarray, mu: np.ndarray | float, sigma: np.ndarray | float) -> np.ndarray:
    z = (v - mu) / sigma
    return -0.5 * z * z - np.log(np.asarray(sigma) * _SQRT_2PI)
