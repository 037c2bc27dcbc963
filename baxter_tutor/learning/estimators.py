"""The learning's estimators with scikit-learn's ``BaseEstimator``: for scikit-learn's tools.

:class:`ActionPrimitives` and :class:`DBA` here are the classes of ``primitives.py`` and
``dba.py`` with ``sklearn.base.BaseEstimator`` as a second base: the same parameters,
``fit``, ``predict`` and fitted attributes, plus ``get_params``, ``set_params``, the repr, and
so ``sklearn.base.clone``, pipelines and grid searches (an eta or a band radius searched with
``GridSearchCV``, say).

Why two homes: importing ``sklearn.base`` loads scipy.stats, scipy.sparse and, when it is
installed, pandas (``sklearn/utils/fixes.py``): more than everything else ``segment`` or
``learn`` does in a fresh process (measured in docs/performance.md, "First call: imports and
BaseEstimator"). The commands, the sessions
and the app therefore use the classes without this base, and only this module imports
scikit-learn (``tests/test_layers.py``, ``LIBRARY_HOMES``).
"""

from __future__ import annotations

from sklearn.base import BaseEstimator

from baxter_tutor.learning import dba, primitives


class ActionPrimitives(primitives.ActionPrimitives, BaseEstimator):
    """:class:`baxter_tutor.learning.primitives.ActionPrimitives` as a scikit-learn estimator.

    Parameters, attributes and array shapes: those of the base class.
    """


class DBA(dba.DBA, BaseEstimator):
    """:class:`baxter_tutor.learning.dba.DBA` as a scikit-learn estimator.

    Parameters, attributes and array shapes: those of the base class.
    """
