"""Joining the kept pieces of the expert dialogue into one playable trajectory.

Why a module of its own: the state machine decides *which* pieces are kept (segments of the
learned motion, demonstrations, segments joined with ``continue``); how pieces that do not
meet are bridged within the arm's velocity limits is a separate, purely numerical decision,
used both for the whole semantic motion and for one subtask that ``continue`` extended.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from baxter_tutor.robot.joints import CONTROL_HZ
from baxter_tutor.robot.trajectory import Trajectory

#: Transitions inserted between pieces of the semantic motion move at most at this fraction
#: of each joint's velocity limit on average (the cosine profile peaks at pi/2 times that).
TRANSITION_SPEED_FRACTION = 0.5
#: Poses closer than this (rad, every joint) are the same sample when pieces are joined.
JOIN_TOLERANCE = 1e-9


def join_pieces(
    pieces: Sequence[Trajectory],
    names: Sequence[str],
    vmax: np.ndarray,
    gripper_defaults: Sequence[Mapping[str, float]],
    *,
    t0: float = 0.0,
) -> Trajectory:
    """The ``pieces`` (each over at least the joints ``names``) joined in order.

    Each piece is resampled to 100 Hz (never faster than recorded: ``ceil``); where one piece
    ends exactly where the next starts the shared sample is kept once; wherever one sample is
    farther from the next than a joint can move in one control period at its velocity limit
    ``vmax`` (shape ``(len(names),)``), a cosine-profile transition at
    :data:`TRANSITION_SPEED_FRACTION` of the limits is inserted. ``gripper_defaults[k]`` maps
    each gripper the result carries to the value held over piece ``k`` when that piece has no
    such column (its keys are the same for every piece). Times start at ``t0``. Shape
    ``(n_steps, len(names))``.
    """
    dt = 1.0 / CONTROL_HZ
    grip_keys = sorted(gripper_defaults[0]) if gripper_defaults else []
    nj = len(names)
    chunks: list[np.ndarray] = []
    for piece, defaults in zip(pieces, gripper_defaults, strict=True):
        n = max(2, math.ceil(piece.duration / dt - 1e-9) + 1)
        tt = np.linspace(piece.start, piece.end, n)
        cols = [piece.select(list(names)).at(tt)]
        for k in grip_keys:
            src = piece.grippers.get(k)
            if src is None:
                cols.append(np.full((n, 1), float(defaults[k])))
            else:
                cols.append(np.interp(tt, piece.times, src).reshape(-1, 1))
        block = np.hstack(cols)
        if chunks and np.all(np.abs(block[0, :nj] - chunks[-1][-1, :nj]) <= JOIN_TOLERANCE):
            block = block[1:]
        chunks.append(block)
    q = bridge(np.vstack(chunks), vmax, dt, nj)
    times = t0 + np.arange(q.shape[0]) * dt
    grippers = {k: q[:, nj + i] for i, k in enumerate(grip_keys)}
    return Trajectory(times, q[:, :nj], tuple(names), grippers)


def bridge(q: np.ndarray, vmax: np.ndarray, dt: float, nj: int) -> np.ndarray:
    """Insert velocity-limited transitions wherever a step between consecutive samples of
    ``q`` (shape ``(n, nj + extra)``; the first ``nj`` columns are joints with limits ``vmax``)
    exceeds what the joints can move in ``dt``. Extra columns are interpolated alongside."""
    if q.shape[0] < 2:
        return q
    step_lim = vmax * dt * (1.0 + 1e-9)
    steps = np.abs(np.diff(q[:, :nj], axis=0))
    bad = np.flatnonzero(np.any(steps > step_lim, axis=1))
    if bad.size == 0:
        return q
    out: list[np.ndarray] = []
    prev = 0
    for i in bad:
        out.append(q[prev : i + 1])
        a, b = q[i], q[i + 1]
        span = float(np.max(np.abs(b[:nj] - a[:nj]) / (TRANSITION_SPEED_FRACTION * vmax)))
        m = max(2, math.ceil(span / dt - 1e-9))
        tau = np.arange(1, m) / m
        s = (1.0 - np.cos(np.pi * tau)) / 2.0
        out.append(a + np.outer(s, b - a))
        prev = int(i) + 1
    out.append(q[prev:])
    return np.vstack(out)


__all__ = ["JOIN_TOLERANCE", "TRANSITION_SPEED_FRACTION", "bridge", "join_pieces"]
