"""Action primitives: per joint, each velocity sample is counter-clockwise, stationary or clockwise.

This is the paper's rule (section 3.1.1, equations 1 and 2), per joint ``j``:

1. k-means with k = 3 on the joint's sampled velocities;
2. a Gaussian ``N(mu_ji, sigma_ji^2)`` per cluster (the cluster's sample mean and variance);
3. the cluster whose mean is nearest zero is *stationary* (class 2); the others are
   *counter-clockwise* (class 1) when their mean is positive and *clockwise* (class 3) when it
   is negative. Positive joint velocity is a counter-clockwise turn about the joint's +z axis
   by the right-hand rule (the URDF axis), hence class 1 = positive velocity;
4. equation (2): a sample is class 2 when the stationary likelihood of equation (1), the
   density ``p(r_j = 2 | v) = N(v | mu_j2, sigma_j2^2)``, exceeds the noise threshold ``eta``;
   otherwise class 1 or 3, whichever moving Gaussian is the more likely.

``eta`` is a density (unit: 1 / (rad/s)). A sample is stationary when its velocity is within
``sigma_j2 * sqrt(-2 ln(eta sigma_j2 sqrt(2 pi)))`` of ``mu_j2``: the stationary cluster's
spread sets the band, eta how far into its tails noise may reach. :func:`calibrate_eta`
computes it from a hand-labelled trajectory (``docs/learning.md``) and :data:`DEFAULT_ETA`
is its value on the demonstration shipped in ``learning/data/labelled.csv``.

Cases the paper leaves open (``docs/learning.md``):

* k-means splits the noise of a joint that does not move into three clusters too. A cluster
  is a direction of motion only if it is separated from the stationary one: Ashman's
  ``D = sqrt(2) |mu_c - mu_s| / sqrt(sigma_c^2 + sigma_s^2)`` at least ``min_separation``
  (4). Pure Gaussian noise split by 3-means gives D = 2.86 whatever its level; a held stick
  gives D > 8 on the cohort. A cluster below that joins the stationary one (whose Gaussian
  is fitted to the union); a joint left without a moving cluster is always 2;
* a joint that moves in one direction only keeps one moving class;
* a sample never moves against its own sign: a velocity above the stationary mean is never
  clockwise, one below it never counter-clockwise (a wide moving Gaussian's tail cannot claim
  a sample on the other side).

k-means is scikit-learn's ``KMeans`` with its k-means++ starts, best of ``n_init=10`` runs
from a fixed ``random_state`` (reproducible classes; about 8 ms per joint of a 30 s motion).
``tests/test_primitives.py`` checks that it finds the optimum on small inputs (every split
of the sorted values tried) and that another seed gives the same classes and segments on the
whole cohort. scikit-learn is imported when primitives are first fitted (1.3 s here), not
when this module is.
"""

from __future__ import annotations

import numpy as np

from baxter_tutor.learning._params import ParamsMixin

#: Noise threshold (density, 1/(rad/s)) computed by :func:`calibrate_file` from the shipped
#: ``learning/data/labelled.csv``; ``tests/test_primitives.py`` recomputes it.
DEFAULT_ETA = 0.14814269875733252

CCW, STATIONARY, CW = 1, 2, 3

_SQRT_2PI = float(np.sqrt(2.0 * np.pi))


def kmeans_1d(
    v: np.ndarray, n_clusters: int = 3, *, n_init: int = 10, random_state: int | None = 0
) -> np.ndarray:
    """Cluster labels shape ``(n,)`` of 1-D ``v`` by ``sklearn.cluster.KMeans`` (k-means++
    starts, best of ``n_init`` runs seeded by ``random_state``), clusters numbered by
    increasing mean. Fewer than ``n_clusters + 1`` distinct values: one cluster per value."""
    from sklearn.cluster import KMeans  # 1.3 s to import: only when primitives are fitted
    from threadpoolctl import threadpool_limits  # a scikit-learn dependency

    v = np.asarray(v, dtype=float).reshape(-1)
    uniq = np.unique(v)
    if uniq.size <= n_clusters:
        return np.searchsorted(uniq, v).astype(np.int64)
    km = KMeans(n_clusters=n_clusters, n_init=n_init, random_state=random_state)
    # One OpenMP thread: a few thousand 1-D samples gain nothing from more, and KMeans's
    # threads spinning against other busy threads (the app's simulation worker, another
    # process) once made a 10 ms fit take seconds on 2 cores.
    with threadpool_limits(limits=1, user_api="openmp"):
        km.fit(v.reshape(-1, 1))
    order = np.argsort(km.cluster_centers_.ravel())
    rank = np.empty(n_clusters, dtype=np.int64)
    rank[order] = np.arange(n_clusters)
    return rank[km.labels_]


class ActionPrimitives(ParamsMixin):
    """Per-joint direction classes of velocity samples (scikit-learn conventions).

    Parameters
    ----------
    n_clusters : int
        k of k-means; the paper's 3.
    eta : float or None
        Noise threshold on the stationary density ``N(v | mu_2, sigma_2^2)`` (1/(rad/s));
        ``None`` uses :data:`DEFAULT_ETA`.
    min_separation : float
        Ashman's D below which a cluster is noise and joins the stationary one.
    sigma_floor : float
        Smallest standard deviation (rad/s) of a cluster Gaussian, so a joint that is exactly
        still (a simulated recording without noise) has a finite density.
    n_init : int
        k-means++ runs of scikit-learn's ``KMeans``; the lowest inertia is kept.
    random_state : int or None
        Seed of the k-means++ starts (a fixed seed makes the classes reproducible).

    Attributes (J = number of joints)
    ----------
    means_, stds_ : arrays, shape ``(J, 3)``
        Mean and standard deviation (rad/s) of each k-means cluster, clusters sorted by mean
        (NaN when a joint had fewer than three distinct velocity values).
    cluster_class_ : int array, shape ``(J, 3)``
        The class (1, 2, 3) each cluster stands for.
    separation_ : array, shape ``(J, 3)``
        Ashman's D of each cluster from the stationary one (0 for the stationary cluster).
    stationary_index_ : int array, shape ``(J,)``
        The cluster nearest zero.
    stationary_mean_, stationary_std_ : arrays, shape ``(J,)``
        The stationary Gaussian (fitted on every class-2 cluster's samples).
    moving_ : bool array, shape ``(J,)``
        Whether the joint has any moving class.
    eta_ : float
        The threshold in use.
    """

    def __init__(
        self,
        n_clusters: int = 3,
        eta: float | None = None,
        min_separation: float = 4.0,
        sigma_floor: float = 1e-3,
        n_init: int = 10,
        random_state: int | None = 0,
    ) -> None:
        self.n_clusters = n_clusters
        self.eta = eta
        self.min_separation = min_separation
        self.sigma_floor = sigma_floor
        self.n_init = n_init
        self.random_state = random_state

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
        self.separation_ = np.zeros((J, k))
        self.cluster_class_ = np.full((J, k), STATIONARY, dtype=np.int64)
        self.stationary_index_ = np.zeros(J, dtype=np.int64)
        self.stationary_mean_ = np.zeros(J)
        self.stationary_std_ = np.zeros(J)
        self.moving_ = np.zeros(J, dtype=bool)
        for j in range(J):
            v = V[:, j]
            labels = kmeans_1d(v, k, n_init=self.n_init, random_state=self.random_state)
            present = [c for c in range(k) if np.any(labels == c)]
            for c in present:
                vc = v[labels == c]
                self.means_[j, c] = vc.mean()
                self.stds_[j, c] = max(vc.std(), self.sigma_floor)
            mu, sd = self.means_[j], self.stds_[j]
            s = int(np.nanargmin(np.where(np.isnan(mu), np.inf, np.abs(mu))))
            self.stationary_index_[j] = s
            still = labels == s
            for c in present:
                if c == s:
                    continue
                d = float(np.sqrt(2.0) * abs(mu[c] - mu[s]) / np.hypot(sd[c], sd[s]))
                self.separation_[j, c] = d
                if d < self.min_separation:
                    self.cluster_class_[j, c] = STATIONARY
                    still |= labels == c
                else:
                    self.cluster_class_[j, c] = CCW if mu[c] > mu[s] else CW
                    self.moving_[j] = True
            self.stationary_mean_[j] = v[still].mean()
            self.stationary_std_[j] = max(v[still].std(), self.sigma_floor)
        self.n_features_in_ = J
        self.eta_ = float(DEFAULT_ETA if self.eta is None else self.eta)
        if not self.eta_ > 0:
            raise ValueError(f"eta must be a positive density, got {self.eta_}")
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
        cls[:, ~self.moving_] = STATIONARY
        return cls.astype(np.int8)

    def fit_predict(self, V: np.ndarray, y: None = None) -> np.ndarray:
        return self.fit(V).predict(V)


def _log_gauss(v: np.ndarray, mu: np.ndarray | float, sigma: np.ndarray | float) -> np.ndarray:
    z = (v - mu) / sigma
    return -0.5 * z * z - np.log(np.asarray(sigma) * _SQRT_2PI)
