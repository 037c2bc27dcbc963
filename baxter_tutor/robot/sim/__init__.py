"""The PyBullet backend: a simulated Baxter implementing :class:`baxter_tutor.robot.ports.Arm`.

``default_urdf_path`` and the image helpers import no PyBullet; :class:`PyBulletArm` is
loaded on first use, so ``from baxter_tutor.robot.sim import default_urdf_path`` stays light.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from baxter_tutor.robot.sim.images import save_png, save_strip, strip
from baxter_tutor.robot.sim.urdf import default_urdf_path

if TYPE_CHECKING:
    from baxter_tutor.robot.sim.pybullet_arm import VIEWS, Camera, PyBulletArm

__all__ = ["VIEWS", "Camera", "PyBulletArm", "default_urdf_path", "save_png", "save_strip", "strip"]


def __getattr__(name: str) -> Any:
    if name in {"PyBulletArm", "Camera", "VIEWS"}:
        from baxter_tutor.robot.sim import pybullet_arm

        return getattr(pybullet_arm, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
