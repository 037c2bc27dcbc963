"""scikit-learn's parameter protocol without importing scikit-learn.

The hyperparameters are the keyword arguments of ``__init__`` (stored unchanged under the
same names), so they are read from its signature instead of being listed a second time.
Importing scikit-learn here would add about 1.4 s to the first ``learn`` call.
"""

from __future__ import annotations

import inspect
from typing import Any


class ParamsMixin:
    """``get_params`` / ``set_params`` / ``repr`` from the ``__init__`` signature."""

    @classmethod
    def _param_names(cls) -> tuple[str, ...]:
        sig = inspect.signature(cls.__init__)
        return tuple(
            n for n, p in sig.parameters.items() if n != "self" and p.kind != p.VAR_KEYWORD
        )

    def get_params(self, deep: bool = True) -> dict[str, object]:
        return {k: getattr(self, k) for k in self._param_names()}

    def set_params(self, **params: object) -> Any:
        names = self._param_names()
        for k, v in params.items():
            if k not in names:
                raise ValueError(f"unknown parameter {k!r}")
            setattr(self, k, v)
        return self

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"{type(self).__name__}({args})"
