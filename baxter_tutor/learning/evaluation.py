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


def map_boundaries(
    source: np.ndarray,
    target: np.ndarray,
    starts: Sequence[int],
    ends: Sequence[int],
    *,
    velocity_weight: float = 3.0,
    hz: float = 100.0,
    pad: float = 1.0,
) -> np.ndarray:
    """Boundaries of ``source`` (n, J) mapped onto ``target`` (m, J), as target times (s).

    Used to score the learned motion L against the gold script's true input boundaries: the
    gold is aligned to L by exact DTW on ``[q, velocity_weight * v]`` (the same cost the
    averaging uses, so motion onsets meet onsets rather than positions that merely look
    alike; ``v`` the Savitzky-Golay velocity). ``starts`` are sample indices where an input
    starts in ``source`` (the last still sample before it moves), ``ends`` where one ends
    (the first still sample after it). A start maps to the *last* target sample aligned with
    it (a longer hold in the target is still a hold), an end to the *first*. Sorted result.

    ``source`` is padded with ``pad`` seconds of its first and last pose before aligning: the
    gold script starts moving at its first sample and stops at its last, while every
    demonstration (and so L) holds still around the motion; without the padding DTW must
    match L's final hold to the gold's last (moving) sample and pulls the last inputs out of
    place.
    """
    from baxter_tutor.learning.dtw import dtw_path
    from baxter_tutor.learning.segmentation import estimate_velocity

    a = np.asarray(target, dtype=float)
    b = np.asarray(source, dtype=float)
    k = int(round(pad * hz))
    b = np.vstack([np.repeat(b[:1], k, axis=0), b, np.repeat(b[-1:], k, axis=0)])
    starts = [int(i) + k for i in starts]
    ends = [int(i) + k for i in ends]
    if velocity_weight > 0:
        a = np.hstack([a, velocity_weight * estimate_velocity(a, hz)])
        b = np.hstack([b, velocity_weight * estimate_velocity(b, hz)])
    path, _ = dtw_path(a, b)
    out = []
    for idx in starts:
        out.append(path[path[:, 1] == idx, 0].max())
    for idx in ends:
        out.append(path[path[:, 1] == idx, 0].min())
    return np.sort(np.asarray(out, dtype=float)) / hz
