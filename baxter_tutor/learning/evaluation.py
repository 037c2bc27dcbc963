"""Change-point quality: precision, recall and F1 with a time tolerance.

A predicted boundary counts as correct when it is matched one-to-one to a true boundary at
most ``tolerance`` seconds away. On a line, matching the sorted lists greedily from the left
(two pointers) gives a maximum matching, so the score is the best possible pairing.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class F1Score:
    precision: float
    recall: float
    f1: float
    n_pred: int
    n_true: int
    n_matched: int

    def to_json(self) -> dict[str, float | int]:
        return {
            "precision": self.precision,
            "recall": self.recall,
            "f1": self.f1,
            "n_pred": self.n_pred,
            "n_true": self.n_true,
            "n_matched": self.n_matched,
        }


def match_boundaries(
    pred: Sequence[float] | np.ndarray, true: Sequence[float] | np.ndarray, tolerance: float = 0.2
) -> list[tuple[int, int]]:
    """Index pairs ``(i_pred, i_true)`` of a maximum one-to-one matching within ``tolerance``.

    Indices refer to the sorted inputs.
    """
    p = np.sort(np.asarray(pred, dtype=float))
    t = np.sort(np.asarray(true, dtype=float))
    i = j = 0
    pairs = []
    while i < p.size and j < t.size:
        if abs(p[i] - t[j]) <= tolerance + 1e-12:
            pairs.append((i, j))
            i += 1
            j += 1
        elif p[i] < t[j]:
            i += 1
        else:
            j += 1
    return pairs


def change_point_f1(
    pred: Sequence[float] | np.ndarray, true: Sequence[float] | np.ndarray, tolerance: float = 0.2
) -> F1Score:
    """Precision, recall and F1 of predicted boundary times against true ones (s).

    No prediction and no truth is a perfect score; otherwise an empty side scores 0.
    """
    n_p, n_t = len(pred), len(true)
    if n_p == 0 and n_t == 0:
        return F1Score(1.0, 1.0, 1.0, 0, 0, 0)
    m = len(match_boundaries(pred, true, tolerance))
    prec = m / n_p if n_p else 0.0
    rec = m / n_t if n_t else 0.0
    f1 = 2 * prec * rec / (prec + rec) if prec + rec > 0 else 0.0
    return F1Score(prec, rec, f1, n_p, n_t, m)


def interior(times: Sequence[float] | np.ndarray, start: float, end: float) -> np.ndarray:
    """The boundary ``times`` strictly inside ``(start, end)`` (a recording cannot show others)."""
    t = np.asarray(times, dtype=float)
    return t[(t > start + 1e-9) & (t < end - 1e-9)]
