"""``learning/estimators.py``: the learning's classes with scikit-learn's ``BaseEstimator``.

They must be the very classes the commands use, plus the base: the same results, and
scikit-learn's tools (``clone``, ``get_params``/``set_params``, the repr) working on them."""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, clone

from baxter_tutor.learning import dba, estimators, primitives


def test_the_estimators_are_the_core_classes_with_base_estimator():
    for est, core in (
        (estimators.ActionPrimitives, primitives.ActionPrimitives),
        (estimators.DBA, dba.DBA),
    ):
        assert issubclass(est, core) and issubclass(est, BaseEstimator)
        assert not issubclass(core, BaseEstimator)  # the commands' path stays free of sklearn


def test_params_clone_and_repr():
    a = estimators.ActionPrimitives(eta=0.25, sigma_floor=2e-3)
    assert a.get_params() == {"eta": 0.25, "n_clusters": 3, "sigma_floor": 2e-3}
    b = clone(a).set_params(eta=0.5)
    assert b.eta == 0.5 and a.eta == 0.25 and type(b) is estimators.ActionPrimitives
    assert repr(a) == "ActionPrimitives(eta=0.25, sigma_floor=0.002)"
    d = estimators.DBA(radius=0.2, n_iter=3)
    assert clone(d).get_params()["radius"] == 0.2 and repr(d) == "DBA(n_iter=3, radius=0.2)"


def test_same_results_as_the_core_classes():
    rng = np.random.default_rng(3)
    V = np.concatenate([rng.normal(0, 0.01, (200, 2)), rng.normal(0.5, 0.05, (80, 2))])
    fitted = estimators.ActionPrimitives().fit(V)
    assert isinstance(fitted, estimators.ActionPrimitives)
    np.testing.assert_array_equal(fitted.predict(V), primitives.ActionPrimitives().fit_predict(V))
    X = [np.cumsum(rng.normal(size=(n, 2)), axis=0) for n in (60, 64, 58)]
    np.testing.assert_array_equal(estimators.DBA().fit(X).barycenter_, dba.DBA().fit(X).barycenter_)
