"""Baxter's arm joints: names, limits, reference poses and a small numpy forward kinematics.

All numbers come from Rethink Robotics' ``baxter_description`` xacro (collected in
``docs/baxter-model.md``). This module is the single source of joint facts for the core;
``urdf/baxter.urdf`` carries the same numbers for PyBullet and a test checks they agree.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

Side = Literal["left", "right"]
ARMS: tuple[Side, Side] = ("left", "right")

#: Short joint names in the SDK's order (``Limb.joint_names()``).
SHORT_NAMES: tuple[str, ...] = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")

#: Human names used in descriptions and tutoring feedback.
JOINT_TITLES: dict[str, str] = {
    "s0": "shoulder s0 (swing)",
    "s1": "shoulder s1 (lift)",
    "e0": "elbow e0 (roll)",
    "e1": "elbow e1 (bend)",
    "w0": "wrist w0 (roll)",
    "w1": "wrist w1 (pitch)",
    "w2": "wrist w2 (roll)",
}

#: Joint position limits (rad), identical for both arms.
LOWER = np.array([-1.70167993878, -2.147, -3.05417993878, -0.05, -3.059, -1.57079632679, -3.059])
UPPER = np.array([1.70167993878, 1.047, 3.05417993878, 2.618, 3.059, 2.094, 3.059])
#: Joint velocity limits (rad/s).
VELOCITY = np.array([1.5, 1.5, 1.5, 1.5, 4.0, 4.0, 4.0])
#: Joint effort limits (N m), xacro values.
EFFORT = np.array([50.0, 50.0, 50.0, 50.0, 15.0, 15.0, 15.0])

#: Control period of the SDK examples and of our simulation (100 Hz).
CONTROL_HZ = 100
CONTROL_DT = 1.0 / CONTROL_HZ


#: The six joints the paper's sign language task uses (w2 is not used).
TASK_JOINTS: tuple[str, ...] = ("s0", "s1", "e0", "e1", "w0", "w1")

POSES: dict[str, dict[Side, np.ndarray]] = {
    "zero": {"left": np.zeros(7), "right": np.zeros(7)},
    "neutral": {
        "left": np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]),
        "right": np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]),
    },
    "untuck": {
        "left": np.array([-0.08, -1.0, -1.19, 1.94, 0.67, 1.03, -0.50]),
        "right": np.array([0.08, -1.0, 1.19, 1.94, -0.67, 1.03, 0.50]),
    },
    "tuck": {
        "left": np.array([-1.0, -2.07, 3.0, 2.55, 0.0, 0.01, 0.0]),
        "right": np.array([1.0, -2.07, -3.0, 2.55, -0.0, 0.01, 0.0]),
    },
}

#: Sign that maps a left-arm joint value to the mirrored right-arm value.
MIRROR = np.array([-1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0])


def joint_names(arm: Side) -> list[str]:
    """Full SDK joint names of one arm, e.g. ``left_s0`` ... ``left_w2``."""
    return [f"{arm}_{j}" for j in SHORT_NAMES]


def short_name(name: str) -> str:
    """``left_s1`` -> ``s1``; short names pass through."""
    return name.split("_", 1)[1] if "_" in name else name


def joint_index(name: str) -> int:
    """Index 0..6 of a joint given by its short or full name."""
    return SHORT_NAMES.index(short_name(name))


def velocity_for(names: list[str] | tuple[str, ...]) -> np.ndarray:
    """Velocity limits, shape ``(len(names),)``, for joints given by name."""
    return VELOCITY[[joint_index(n) for n in names]].copy()


# --------------------------------------------------------------------------------------
# Forward kinematics, from the xacro joint table (torso/base frame).


@dataclass(frozen=True)
class _Link:
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    revolute: bool


_H = 1.57079632679
#: Chain from the torso to the hand for the left arm: mount, 7 revolute joints, hand.
_LEFT_CHAIN: tuple[_Link, ...] = (
    _Link((0.024645, 0.219645, 0.118588), (0.0, 0.0, 0.7854), False),  # left_torso_arm_mount
    _Link((0.055695, 0.0, 0.011038), (0.0, 0.0, 0.0), True),  # s0
    _Link((0.069, 0.0, 0.27035), (-_H, 0.0, 0.0), True),  # s1
    _Link((0.102, 0.0, 0.0), (_H, 0.0, _H), True),  # e0
    _Link((0.069, 0.0, 0.26242), (-_H, -_H, 0.0), True),  # e1
    _Link((0.10359, 0.0, 0.0), (_H, 0.0, _H), True),  # w0
    _Link((0.01, 0.0, 0.2707), (-_H, -_H, 0.0), True),  # w1
    _Link((0.115975, 0.0, 0.0), (_H, 0.0, _H), True),  # w2
    _Link((0.0, 0.0, 0.11355), (0.0, 0.0, 0.0), False),  # left_hand
)


def _rpy(r: float, p: float, y: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _chain(arm: Side) -> tuple[_Link, ...]:
    if arm == "left":
        return _LEFT_CHAIN
    mount = _LEFT_CHAIN[0]
    right_mount = _Link((mount.xyz[0], -mount.xyz[1], mount.xyz[2]), (0.0, 0.0, -0.7854), False)
    return (right_mount, *_LEFT_CHAIN[1:])


def frames(arm: Side, q: np.ndarray) -> np.ndarray:
    """Homogeneous transforms of every chain frame in the base frame.

    Parameters
    ----------
    q : array, shape ``(7,)``
        Joint angles s0..w2 (rad).

    Returns
    -------
    array, shape ``(9, 4, 4)``: arm mount, the 7 joint child frames, the hand.
    """
    q = np.asarray(q, dtype=float)
    out = np.empty((len(_chain(arm)), 4, 4))
    t = np.eye(4)
    k = 0
    for i, link in enumerate(_chain(arm)):
        step = np.eye(4)
        step[:3, :3] = _rpy(*link.rpy)
        step[:3, 3] = link.xyz
        t = t @ step
        if link.revolute:
            c, s = np.cos(q[k]), np.sin(q[k])
            rz = np.eye(4)
            rz[:2, :2] = [[c, -s], [s, c]]
            t = t @ rz
            k += 1
        out[i] = t
    return out


def hand_position(arm: Side, q: np.ndarray) -> np.ndarray:
    """Position of the hand frame in the base frame, shape ``(3,)`` (m)."""
    return frames(arm, q)[-1, :3, 3].copy()
