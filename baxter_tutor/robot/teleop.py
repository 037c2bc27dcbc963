"""Jog integration: how a velocity command becomes joint angles, within Baxter's limits.

The gamepad, the keyboard, control scripts and the simulated experts all integrate
commands with :func:`jog_step`, so a recording made by any of them obeys the same rules:
velocity clipped to the joint's velocity limit, position clipped to its range (never past it).
"""

from __future__ import annotations

import numpy as np

from baxter_tutor.robot.joints import CONTROL_DT, LOWER, SHORT_NAMES, UPPER, VELOCITY


def jog_step(
    q: np.ndarray, velocities: np.ndarray, dt: float = CONTROL_DT
) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """Integrate one control period.

    Parameters
    ----------
    q : array, shape ``(7,)``
        Current angles (rad).
    velocities : array, shape ``(7,)``
        Commanded joint velocities (rad/s); NaN is treated as 0.
    dt : float
        Period (s).

    Returns
    -------
    q_new : array, shape ``(7,)``
    applied : array, shape ``(7,)``, the velocity actually applied.
    limited : names of joints whose command was clipped.
    """
    v = np.nan_to_num(np.asarray(velocities, dtype=float), nan=0.0, posinf=0.0, neginf=0.0)
    v_clipped = np.clip(v, -VELOCITY, VELOCITY)
    target = np.asarray(q, dtype=float) + v_clipped * dt
    q_new = np.clip(target, LOWER, UPPER)
    applied = (q_new - q) / dt
    limited_mask = (np.abs(v_clipped - v) > 1e-12) | (np.abs(q_new - target) > 1e-12)
    limited = tuple(SHORT_NAMES[i] for i in np.flatnonzero(limited_mask))
    return q_new, applied, limited
