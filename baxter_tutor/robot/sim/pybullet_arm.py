"""Baxter's arm in headless PyBullet: the simulator implementation of :class:`ports.Arm`.

The arm is driven kinematically: every control period the joint angles are written with
``resetJointState``. That is exact and deterministic (no controller lag, no integration
drift), which is what a tutor replaying a demonstration needs; the physics engine is used
for forward kinematics, the self-collision distance queries and the pictures.

Collision rule (docs/baxter-model.md): the links of the moving arm from ``upper_forearm`` on
(forearm, wrist, hand, gripper) must stay more than :data:`MARGIN` away from the head's two
self-collision spheres, the torso boxes and the pedestal column. A jog step or a playback
frame that would break the rule is refused before the pose is committed.

Every PyBullet call names this object's own ``physicsClientId``, so several arms can live in
one process (a tutor and a test, two sessions) without seeing each other.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from baxter_tutor.common.errors import BaxterTutorError
from baxter_tutor.robot.joints import (
    ARMS,
    CONTROL_DT,
    LOWER,
    POSES,
    SHORT_NAMES,
    UPPER,
    Side,
    joint_names,
)
from baxter_tutor.robot.ports import JogResult, PlaybackFrame
from baxter_tutor.robot.sim.urdf import default_urdf_path
from baxter_tutor.robot.teleop import jog_step


def _import_pybullet():
    """Import pybullet with its C-level start-up banner sent nowhere.

    pybullet prints "pybullet build time: ..." with printf on import. It is noise to every
    front end: in a transcript stdout carries only the dialogue, the app draws on the
    terminal, and ``play`` reports on stderr. This is the one place that silences it: both
    descriptors point at /dev/null for the import, and C's buffered streams are flushed
    there before they are restored.
    """
    import os
    import sys

    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError, AttributeError):
            pass
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:  # a closed descriptor: nothing to protect
        import pybullet

        return pybullet
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        os.dup2(null, 2)
        import pybullet

        _flush_c_streams()  # /dev/null is not a terminal, so C stdio buffered the banner
        return pybullet
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, null):
            os.close(fd)


def _flush_c_streams() -> None:
    try:
        import ctypes

        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # no C library to ask: nothing was buffered by it
        pass


from baxter_tutor.robot.trajectory import Trajectory  # noqa: E402

p = _import_pybullet()

#: Distance (m) under which an arm link counts as touching head, torso or pedestal.
MARGIN = 0.01

#: Links of each arm (without the ``left_``/``right_`` prefix) that are checked, and the
#: word used for them in messages.
CHECKED_LINKS: dict[str, str] = {
    "upper_forearm": "forearm",
    "upper_forearm_visual": "forearm",
    "lower_forearm": "wrist",
    "wrist": "wrist",
    "hand": "hand",
    "gripper_base": "hand",
    "gripper_l_finger": "hand",
    "gripper_r_finger": "hand",
}

#: Obstacle links and the word used for them in messages.
OBSTACLE_LINKS: dict[str, str] = {"head": "head", "torso": "torso", "pedestal": "pedestal"}

#: Finger travel of the electric gripper (m), from closed (0) to open (100 in SDK files).
FINGER_TRAVEL = 0.020833

#: Floor height in the base frame: the base is the top of the pedestal, 0.93 m up.
FLOOR_Z = -0.93


@dataclass(frozen=True)
class Camera:
    """A fixed pinhole camera: where it is, what it looks at, its vertical field of view."""

    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    fov: float = 45.0
    near: float = 0.05
    far: float = 10.0


#: Named views. ``front`` stands in front of the robot, a little to its left, and sees the
#: head, torso and the whole left arm; ``left`` looks at the left arm from the robot's side.
VIEWS: dict[str, Camera] = {
    "front": Camera(eye=(1.8, 0.45, 0.7), target=(0.25, 0.1, 0.3), fov=45.0),
    "left": Camera(eye=(0.55, 2.4, 0.55), target=(0.2, 0.15, 0.25), fov=42.0),
    "full": Camera(eye=(2.6, 1.0, 0.35), target=(0.05, 0.05, -0.1), fov=42.0),
}

_BACKGROUND = (0.93, 0.94, 0.96)


def _resolve_camera(camera: str | Camera) -> Camera:
    if isinstance(camera, Camera):
        return camera
    try:
        return VIEWS[camera]
    except KeyError:
        raise BaxterTutorError(
            f"unknown camera view {camera!r}", hint=f"use one of {', '.join(VIEWS)}"
        ) from None


class PyBulletArm:
    """One Baxter arm (``side``) of a whole simulated Baxter, in its own PyBullet client.

    The other arm holds the untuck pose unless :meth:`set_other_arm` or a two-arm
    trajectory moves it. Attributes: ``side``, ``control_dt`` (0.01 s), ``client_id`` (the
    PyBullet client), ``robot_id`` (the body), ``urdf_path``.
    """

    def __init__(
        self,
        side: Side = "left",
        *,
        urdf_path: str | Path | None = None,
        gui: bool = False,
        camera: str | Camera = "front",
        floor: bool = True,
    ) -> None:
        if side not in ARMS:
            raise BaxterTutorError(f"unknown arm {side!r}", hint="use 'left' or 'right'")
        self.side: Side = side
        self.other: Side = "right" if side == "left" else "left"
        self.control_dt: float = CONTROL_DT
        self.urdf_path = Path(urdf_path) if urdf_path is not None else default_urdf_path()
        if not self.urdf_path.is_file():
            raise BaxterTutorError(f"{self.urdf_path}: no such URDF file")
        self.camera = _resolve_camera(camera)
        self.client_id: int = p.connect(p.GUI if gui else p.DIRECT)
        if self.client_id < 0:
            raise BaxterTutorError("could not start a PyBullet client")
        self._closed = False
        cid = self.client_id
        p.setGravity(0, 0, -9.81, physicsClientId=cid)
        p.setTimeStep(self.control_dt, physicsClientId=cid)
        # Self-collision stays off: we only ask for distances, never let contacts act.
        self.robot_id: int = p.loadURDF(
            str(self.urdf_path),
            basePosition=(0.0, 0.0, 0.0),
            useFixedBase=True,
            flags=p.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=cid,
        )
        self._link: dict[str, int] = {}
        self._joint: dict[str, int] = {}
        for i in range(p.getNumJoints(self.robot_id, physicsClientId=cid)):
            info = p.getJointInfo(self.robot_id, i, physicsClientId=cid)
            self._joint[info[1].decode()] = i
            self._link[info[12].decode()] = i
        self._link["base"] = -1
        self._arm_joints: dict[Side, list[int]] = {
            s: [self._joint[n] for n in joint_names(s)] for s in ARMS
        }
        self._fingers: dict[Side, tuple[int, int]] = {
            s: (
                self._joint[f"{s}_gripper_l_finger_joint"],
                self._joint[f"{s}_gripper_r_finger_joint"],
            )
            for s in ARMS
        }
        with_shape = {
            i for i in self._link.values() if self._has_collision_shape(i)
        }  # links without collision geometry cannot touch anything
        self._checked: dict[Side, list[tuple[int, str]]] = {
            s: [
                (self._link[f"{s}_{name}"], word)
                for name, word in CHECKED_LINKS.items()
                if self._link[f"{s}_{name}"] in with_shape
            ]
            for s in ARMS
        }
        self._obstacles = [(self._link[n], w) for n, w in OBSTACLE_LINKS.items()]
        if floor:
            vis = p.createVisualShape(
                p.GEOM_BOX,
                halfExtents=(2.0, 2.0, 0.005),
                rgbaColor=(0.80, 0.78, 0.74, 1.0),
                physicsClientId=cid,
            )
            p.createMultiBody(
                baseMass=0,
                baseCollisionShapeIndex=-1,
                baseVisualShapeIndex=vis,
                basePosition=(0.0, 0.0, FLOOR_Z - 0.005),
                physicsClientId=cid,
            )
        self._q: dict[Side, np.ndarray] = {s: POSES["untuck"][s].copy() for s in ARMS}
        self._gripper: dict[Side, float] = {s: 100.0 for s in ARMS}
        for s in ARMS:
            self._apply(s, self._q[s])
            self._apply_gripper(s, self._gripper[s])

    # ------------------------------------------------------------------ plumbing
    def _has_collision_shape(self, link: int) -> bool:
        data = p.getCollisionShapeData(self.robot_id, link, physicsClientId=self.client_id)
        return len(data) > 0

    def _apply(self, side: Side, q: np.ndarray) -> None:
        for j, v in zip(self._arm_joints[side], q, strict=True):
            p.resetJointState(self.robot_id, j, float(v), physicsClientId=self.client_id)

    def _apply_gripper(self, side: Side, value: float) -> None:
        opening = float(np.clip(value, 0.0, 100.0)) / 100.0 * FINGER_TRAVEL
        left_finger, right_finger = self._fingers[side]
        p.resetJointState(self.robot_id, left_finger, opening, physicsClientId=self.client_id)
        p.resetJointState(self.robot_id, right_finger, -opening, physicsClientId=self.client_id)

    def _check_open(self) -> None:
        if self._closed:
            raise BaxterTutorError("this simulated arm has been closed")

    @staticmethod
    def _vector(q: np.ndarray | Sequence[float], what: str) -> np.ndarray:
        arr = np.asarray(q, dtype=float).reshape(-1)
        if arr.shape != (7,):
            raise BaxterTutorError(f"{what} needs 7 joint angles (s0..w2), got {arr.size}")
        if not np.all(np.isfinite(arr)):
            raise BaxterTutorError(f"{what} got a NaN or infinite joint angle")
        return arr

    def _contact(self, sides: Sequence[Side]) -> tuple[float, str] | None:
        """Closest contact within MARGIN for the current pose: (distance, sentence) or None."""
        best: tuple[float, str] | None = None
        cid, body = self.client_id, self.robot_id
        for s in sides:
            for link_a, part in self._checked[s]:
                for link_b, obstacle in self._obstacles:
                    points = p.getClosestPoints(
                        body, body, MARGIN, link_a, link_b, physicsClientId=cid
                    )
                    for pt in points:
                        d = pt[8]
                        if best is None or d < best[0]:
                            best = (d, f"{s} {part} would touch the {obstacle}")
        return best

    def _contact_at(
        self, poses: dict[Side, np.ndarray], *, commit: bool = False
    ) -> tuple[float, str] | None:
        """Contact for a candidate pose of one or both arms.

        The committed pose is restored afterwards, unless ``commit`` is true and there is no
        contact, in which case the candidate becomes the committed pose (one reset, not two).
        """
        for s, q in poses.items():
            self._apply(s, q)
        hit = self._contact(list(poses))
        if commit and hit is None:
            for s, q in poses.items():
                self._q[s] = q
        else:
            for s in poses:
                self._apply(s, self._q[s])
        return hit

    # ------------------------------------------------------------------ Arm protocol
    @property
    def joint_names(self) -> list[str]:
        """Full SDK names of this arm's joints, ``left_s0`` ... ``left_w2``."""
        return joint_names(self.side)

    def get_positions(self) -> np.ndarray:
        """Current angles of this arm, shape ``(7,)`` (a copy)."""
        return self._q[self.side].copy()

    def set_positions(self, q: np.ndarray) -> None:
        """Put this arm at ``q`` (shape ``(7,)``) at once, clipped to the joint limits.

        No collision check: this is how a session restores a saved pose.
        """
        self._check_open()
        q = np.clip(self._vector(q, "set_positions"), LOWER, UPPER)
        self._q[self.side] = q
        self._apply(self.side, q)

    def get_other_positions(self) -> np.ndarray:
        """Current angles of the other arm, shape ``(7,)``."""
        return self._q[self.other].copy()

    def set_other_arm(self, q: np.ndarray) -> None:
        """Put the other arm (which otherwise holds untuck) at ``q``, shape ``(7,)``, clipped."""
        self._check_open()
        q = np.clip(self._vector(q, "set_other_arm"), LOWER, UPPER)
        self._q[self.other] = q
        self._apply(self.other, q)

    def set_gripper(self, value: float, side: Side | None = None) -> None:
        """Open the gripper to ``value`` on the SDK scale, 0 closed to 100 open (default arm)."""
        self._check_open()
        s = side or self.side
        self._gripper[s] = float(np.clip(value, 0.0, 100.0))
        self._apply_gripper(s, self._gripper[s])

    def check_collision(self, q: np.ndarray) -> str | None:
        """A sentence such as ``"left hand would touch the head"`` if this arm at ``q`` (clipped
        to the limits) comes within :data:`MARGIN` of head, torso or pedestal, else None.

        The arm's committed pose is not changed.
        """
        self._check_open()
        q = np.clip(self._vector(q, "check_collision"), LOWER, UPPER)
        hit = self._contact_at({self.side: q})
        return None if hit is None else hit[1]

    def jog(self, velocities: np.ndarray) -> JogResult:
        """One control period of teleoperation at ``velocities`` (shape ``(7,)``, rad/s).

        Integration is :func:`baxter_tutor.robot.teleop.jog_step`, so no position or velocity limit
        is ever passed. A step that would bring the forearm, wrist or hand into contact is
        refused: the arm stays where it was and ``blocked`` says why. If the arm already
        touches (it was put there with :meth:`set_positions`), steps that move it away are
        allowed, so it can never be trapped.
        """
        self._check_open()
        v = np.asarray(velocities, dtype=float).reshape(-1)
        if v.shape != (7,):
            raise BaxterTutorError(f"jog needs 7 joint velocities (s0..w2), got {v.size}")
        q = self._q[self.side]
        q_new, _applied, limited = jog_step(q, v, self.control_dt)
        if np.array_equal(q_new, q):
            return JogResult(positions=q.copy(), limited=limited)
        hit = self._contact_at({self.side: q_new}, commit=True)
        if hit is not None:
            now = self._contact([self.side])
            if now is None or hit[0] < now[0]:
                return JogResult(positions=q.copy(), limited=limited, blocked=f"{hit[1]}; stopped")
            self._q[self.side] = q_new  # already touching and moving away: allowed
            self._apply(self.side, q_new)
        return JogResult(positions=q_new.copy(), limited=limited)

    def _columns(self, trajectory: Trajectory) -> dict[Side, tuple[list[int], list[int]]]:
        """For each side the trajectory moves: (trajectory columns, joint indices 0..6)."""
        out: dict[Side, tuple[list[int], list[int]]] = {}
        for col, name in enumerate(trajectory.joint_names):
            prefix, _, rest = name.partition("_")
            if prefix in ARMS and rest in SHORT_NAMES:
                side: Side = prefix
                idx = SHORT_NAMES.index(rest)
            elif name in SHORT_NAMES:
                side, idx = self.side, SHORT_NAMES.index(name)
            else:
                raise BaxterTutorError(
                    f"the trajectory has a joint named {name!r}, which is not a Baxter arm joint",
                    hint="joint names look like left_s0 ... left_w2 or right_s0 ... right_w2",
                )
            cols, idxs = out.setdefault(side, ([], []))
            cols.append(col)
            idxs.append(idx)
        if self.side not in out:
            moved = " and ".join(f"the {s} arm" for s in out) or "no arm joint"
            raise BaxterTutorError(
                f"this trajectory moves {moved}, but the simulated arm is the {self.side} one",
                hint=f"play it with the {self.other} arm (--arm {self.other})"
                if self.other in out
                else None,
            )
        return out

    def play(self, trajectory: Trajectory, speed: float = 1.0) -> Iterator[PlaybackFrame]:
        """Play ``trajectory`` kinematically, one frame per control period of simulated time.

        Frame ``k`` has ``sim_time = k * control_dt`` and ``traj_time = start + sim_time *
        speed`` (the last frame is clipped to the trajectory's end, so the final pose is its
        last sample). Positions are interpolated with :meth:`Trajectory.at`; joints of this
        arm the trajectory lacks hold their angle. Columns of the other arm, if any, move it
        too. The pose is set before the frame is yielded. A pose that would touch head,
        torso or pedestal is not set: a last frame with ``stopped`` is yielded instead, with
        the arm where it was. The generator is lazy: nothing moves until it is iterated.
        """
        self._check_open()
        if not (isinstance(speed, int | float) and math.isfinite(speed) and speed > 0):
            raise BaxterTutorError(f"playback speed must be a positive number, got {speed!r}")
        columns = self._columns(trajectory)
        if not np.all(np.isfinite(trajectory.positions)):
            raise BaxterTutorError("the trajectory has a NaN or infinite joint angle")
        return self._play(trajectory, float(speed), columns)

    def _play(
        self,
        trajectory: Trajectory,
        speed: float,
        columns: dict[Side, tuple[list[int], list[int]]],
    ) -> Iterator[PlaybackFrame]:
        dt = self.control_dt
        n_periods = max(0, math.ceil(trajectory.duration / (speed * dt) - 1e-9))
        gripper = trajectory.grippers.get(self.side)
        for k in range(n_periods + 1):
            self._check_open()
            sim_time = k * dt
            traj_time = min(trajectory.start + sim_time * speed, trajectory.end)
            row = trajectory.at(traj_time)
            poses: dict[Side, np.ndarray] = {}
            for s, (cols, idxs) in columns.items():
                q = self._q[s].copy()
                q[idxs] = row[cols]
                poses[s] = np.clip(q, LOWER, UPPER)
            hit = self._contact_at(poses, commit=True)
            if hit is not None:
                yield PlaybackFrame(
                    sim_time=sim_time,
                    traj_time=traj_time,
                    positions=self._q[self.side].copy(),
                    stopped=f"{hit[1]}; stopped",
                )
                return
            if gripper is not None:
                self.set_gripper(float(np.interp(traj_time, trajectory.times, gripper)))
            yield PlaybackFrame(
                sim_time=sim_time, traj_time=traj_time, positions=self._q[self.side].copy()
            )

    def render(
        self, width: int = 320, height: int = 240, camera: str | Camera | None = None
    ) -> np.ndarray:
        """RGB picture of the whole robot from a fixed camera, shape ``(height, width, 3)`` uint8.

        Uses PyBullet's software ``ER_TINY_RENDERER`` (no display, no GPU). ``camera`` is a
        name from :data:`VIEWS` or a :class:`Camera`; default the one given at construction.
        """
        self._check_open()
        if width < 1 or height < 1:
            raise BaxterTutorError(f"picture size must be positive, got {width}x{height}")
        cam = self.camera if camera is None else _resolve_camera(camera)
        cid = self.client_id
        view = p.computeViewMatrix(cam.eye, cam.target, cam.up, physicsClientId=cid)
        proj = p.computeProjectionMatrixFOV(
            cam.fov, width / height, cam.near, cam.far, physicsClientId=cid
        )
        _, _, rgba, _, _ = p.getCameraImage(
            width,
            height,
            viewMatrix=view,
            projectionMatrix=proj,
            renderer=p.ER_TINY_RENDERER,
            flags=p.ER_NO_SEGMENTATION_MASK,
            lightDirection=(1.5, 1.0, 2.5),
            lightColor=(1.0, 1.0, 1.0),
            lightAmbientCoeff=0.55,
            lightDiffuseCoeff=0.5,
            lightSpecularCoeff=0.05,
            shadow=0,
            physicsClientId=cid,
        )
        img = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]
        return np.ascontiguousarray(img)

    def close(self) -> None:
        """Disconnect this arm's PyBullet client (idempotent)."""
        if not self._closed:
            self._closed = True
            p.disconnect(physicsClientId=self.client_id)

    def __enter__(self) -> PyBulletArm:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover - best effort at interpreter exit
        try:
            self.close()
        except Exception:
            pass

    # ------------------------------------------------------------------ extras
    def link_index(self, name: str) -> int:
        """PyBullet link index of a URDF link name (``base`` is -1)."""
        try:
            return self._link[name]
        except KeyError:
            raise BaxterTutorError(f"the Baxter model has no link {name!r}") from None

    def link_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World (= base frame) position ``(3,)`` and xyzw quaternion ``(4,)`` of a URDF link."""
        self._check_open()
        idx = self.link_index(name)
        if idx < 0:
            return np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0])
        state = p.getLinkState(
            self.robot_id, idx, computeForwardKinematics=True, physicsClientId=self.client_id
        )
        return np.array(state[4]), np.array(state[5])

    def hand_position(self, side: Side | None = None) -> np.ndarray:
        """Position of the ``<side>_hand`` frame in the base frame, shape ``(3,)`` (m)."""
        return self.link_pose(f"{side or self.side}_hand")[0]
