"""The URDF against an independent forward kinematics and the published reference numbers.

The joint table below is written out here from docs/baxter-model.md (Rethink's xacro), not
imported from baxter_tutor.robot.joints, so a typo in either the URDF or joints.py shows up.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterator

import numpy as np
import pybullet as p
import pytest

from baxter_tutor.robot import joints
from baxter_tutor.robot.sim import default_urdf_path

HALF_PI = 1.57079632679

# (joint name without side, parent, child, xyz, rpy, revolute) from the torso to the hand.
LEFT_TABLE = [
    ("torso_arm_mount", "torso", "arm_mount", (0.024645, 0.219645, 0.118588), (0, 0, 0.7854), 0),
    ("s0", "arm_mount", "upper_shoulder", (0.055695, 0, 0.011038), (0, 0, 0), 1),
    ("s1", "upper_shoulder", "lower_shoulder", (0.069, 0, 0.27035), (-HALF_PI, 0, 0), 1),
    ("e0", "lower_shoulder", "upper_elbow", (0.102, 0, 0), (HALF_PI, 0, HALF_PI), 1),
    ("e1", "upper_elbow", "lower_elbow", (0.069, 0, 0.26242), (-HALF_PI, -HALF_PI, 0), 1),
    ("w0", "lower_elbow", "upper_forearm", (0.10359, 0, 0), (HALF_PI, 0, HALF_PI), 1),
    ("w1", "upper_forearm", "lower_forearm", (0.01, 0, 0.2707), (-HALF_PI, -HALF_PI, 0), 1),
    ("w2", "lower_forearm", "wrist", (0.115975, 0, 0), (HALF_PI, 0, HALF_PI), 1),
    ("hand", "wrist", "hand", (0, 0, 0.11355), (0, 0, 0), 0),
]

# Fixed joints off the chain that must exist too: (joint, parent, child) without side prefix.
SIDE_JOINTS = [
    ("e0_fixed", "lower_shoulder", "upper_elbow_visual"),
    ("w0_fixed", "lower_elbow", "upper_forearm_visual"),
    ("w0_to_itb_fixed", "upper_forearm", "arm_itb"),
    ("hand_camera", "hand", "hand_camera"),
    ("hand_range", "hand", "hand_range"),
    ("hand_accelerometer", "hand", "hand_accelerometer"),
    ("torso_itb_fixed", "torso", "torso_itb"),
]

LIMITS = {  # lower, upper, effort, velocity (xacro values)
    "s0": (-1.70167993878, 1.70167993878, 50.0, 1.5),
    "s1": (-2.147, 1.047, 50.0, 1.5),
    "e0": (-3.05417993878, 3.05417993878, 50.0, 1.5),
    "e1": (-0.05, 2.618, 50.0, 1.5),
    "w0": (-3.059, 3.059, 15.0, 4.0),
    "w1": (-1.57079632679, 2.094, 15.0, 4.0),
    "w2": (-3.059, 3.059, 15.0, 4.0),
}
ARM_JOINTS = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")


def table(side: str) -> list[tuple]:
    if side == "left":
        return LEFT_TABLE
    name, parent, child, (x, y, z), _, rev = LEFT_TABLE[0]
    return [(name, parent, child, (x, -y, z), (0, 0, -0.7854), rev), *LEFT_TABLE[1:]]


def rot_rpy(r: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""

    def rx(a):
        return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])

    def ry(a):
        return np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])

    def rz(a):
        return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])

    return rz(yaw) @ ry(pitch) @ rx(r)


def fk(side: str, q: np.ndarray) -> dict[str, np.ndarray]:
    """4x4 pose in the base frame of every chain link, by homogeneous transforms."""
    out: dict[str, np.ndarray] = {}
    t = np.eye(4)
    k = 0
    for _name, _parent, child, xyz, rpy, revolute in table(side):
        step = np.eye(4)
        step[:3, :3] = rot_rpy(*rpy)
        step[:3, 3] = xyz
        t = t @ step
        if revolute:
            turn = np.eye(4)
            turn[:3, :3] = rot_rpy(0, 0, q[k])  # rotation about the joint's z axis
            t = t @ turn
            k += 1
        out[child] = t.copy()
    return out


@pytest.fixture(scope="module")
def world() -> Iterator[tuple[int, int, dict[str, int]]]:
    cid = p.connect(p.DIRECT)
    body = p.loadURDF(str(default_urdf_path()), useFixedBase=True, physicsClientId=cid)
    index = {}
    for i in range(p.getNumJoints(body, physicsClientId=cid)):
        info = p.getJointInfo(body, i, physicsClientId=cid)
        index[info[1].decode()] = i
        index["link:" + info[12].decode()] = i
    yield cid, body, index
    p.disconnect(physicsClientId=cid)


@pytest.fixture(scope="module")
def urdf() -> ET.Element:
    return ET.parse(default_urdf_path()).getroot()


def set_arm(world, side: str, q: np.ndarray) -> None:
    cid, body, index = world
    for name, v in zip(ARM_JOINTS, q, strict=True):
        p.resetJointState(body, index[f"{side}_{name}"], float(v), physicsClientId=cid)


def link_position(world, link: str) -> np.ndarray:
    cid, body, index = world
    state = p.getLinkState(
        body, index["link:" + link], computeForwardKinematics=True, physicsClientId=cid
    )
    return np.array(state[4])


def test_random_configurations_match_independent_fk(world) -> None:
    rng = np.random.default_rng(20240607)
    lower = np.array([LIMITS[j][0] for j in ARM_JOINTS])
    upper = np.array([LIMITS[j][1] for j in ARM_JOINTS])
    worst = 0.0
    for _ in range(120):
        for side in ("left", "right"):
            q = rng.uniform(lower, upper)
            set_arm(world, side, q)
            expected = fk(side, q)
            for link in ("hand", "lower_elbow", "lower_forearm"):
                got = link_position(world, f"{side}_{link}")
                err = float(np.max(np.abs(got - expected[link][:3, 3])))
                worst = max(worst, err)
                assert err < 1e-6, (side, link, q, got, expected[link][:3, 3])
    assert worst < 1e-6


REFERENCE = {  # baxter.md §1c, positions in base (m)
    "zero": {"lower_elbow": (0.371, 0.566, 0.331), "lower_forearm": (0.635, 0.830, 0.321),
             "hand": (0.797, 0.992, 0.321)},
    "neutral": {"lower_elbow": (0.358, 0.553, 0.532), "lower_forearm": (0.616, 0.811, 0.447),
                "hand": (0.634, 0.829, 0.219)},
    "untuck": {"lower_elbow": (0.324, 0.397, 0.693), "lower_forearm": (0.559, 0.177, 0.500),
               "hand": (0.571, 0.181, 0.271)},
}  # fmt: skip
POSE_Q = {
    "zero": np.zeros(7),
    "neutral": np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]),
    "untuck": np.array([-0.08, -1.0, -1.19, 1.94, 0.67, 1.03, -0.50]),
}


@pytest.mark.parametrize("pose", sorted(REFERENCE))
def test_left_arm_matches_reference_table(world, pose: str) -> None:
    set_arm(world, "left", POSE_Q[pose])
    for link, expected in REFERENCE[pose].items():
        got = link_position(world, f"left_{link}")
        assert np.max(np.abs(got - np.array(expected))) < 0.002, (pose, link, got)


def test_right_arm_mirrors_left(world) -> None:
    """Mirror rule: right = (-s0, s1, -e0, e1, -w0, w1, -w2) of left gives y -> -y."""
    q = POSE_Q["untuck"]
    set_arm(world, "left", q)
    set_arm(world, "right", q * np.array([-1, 1, -1, 1, -1, 1, -1]))
    left = link_position(world, "left_hand")
    right = link_position(world, "right_hand")
    np.testing.assert_allclose(right, left * np.array([1, -1, 1]), atol=1e-6)


def test_joint_limits_equal_joints_module(world, urdf) -> None:
    cid, body, index = world
    for side in ("left", "right"):
        for k, name in enumerate(ARM_JOINTS):
            info = p.getJointInfo(body, index[f"{side}_{name}"], physicsClientId=cid)
            assert info[2] == p.JOINT_REVOLUTE
            lower, upper, effort, velocity = info[8], info[9], info[10], info[11]
            assert lower == joints.LOWER[k] and upper == joints.UPPER[k], name
            assert effort == joints.EFFORT[k] and velocity == joints.VELOCITY[k], name
            assert (lower, upper, effort, velocity) == LIMITS[name]
            assert info[6] == pytest.approx(0.7)  # damping
            assert tuple(info[13]) == (0.0, 0.0, 1.0)  # axis
    head = next(j for j in urdf.iter("joint") if j.get("name") == "head_pan")
    assert float(head.find("limit").get("lower")) == -1.3963
    assert float(head.find("limit").get("upper")) == 1.3963


def test_every_arm_joint_present_with_parent_and_child(urdf) -> None:
    found = {
        j.get("name"): (j.get("type"), j.find("parent").get("link"), j.find("child").get("link"))
        for j in urdf.iter("joint")
    }
    for side in ("left", "right"):
        for name, parent, child, xyz, rpy, revolute in table(side):
            full = f"{side}_{name}"
            parent_link = parent if parent == "torso" else f"{side}_{parent}"
            assert found[full] == (
                "revolute" if revolute else "fixed",
                parent_link,
                f"{side}_{child}",
            ), full
            origin = next(j for j in urdf.iter("joint") if j.get("name") == full).find("origin")
            assert np.allclose([float(v) for v in origin.get("xyz").split()], xyz, atol=1e-9)
            assert np.allclose([float(v) for v in origin.get("rpy").split()], rpy, atol=1e-9)
        for name, parent, child in SIDE_JOINTS:
            parent_link = parent if parent == "torso" else f"{side}_{parent}"
            assert found[f"{side}_{name}"] == ("fixed", parent_link, f"{side}_{child}")
        # a two-finger gripper whose fingers slide along y within the published travel
        for finger in ("l", "r"):
            kind, parent, _ = found[f"{side}_gripper_{finger}_finger_joint"]
            assert (kind, parent) == ("prismatic", f"{side}_gripper_base")
    assert found["torso_t0"] == ("fixed", "base", "torso")
    assert found["pedestal_fixed"] == ("fixed", "torso", "pedestal")
    assert found["head_pan"] == ("revolute", "torso", "head")


def test_published_masses(urdf) -> None:
    mass = {
        link.get("name"): float(link.find("inertial/mass").get("value"))
        for link in urdf.iter("link")
        if link.find("inertial") is not None
    }
    assert mass["torso"] == 35.336455
    assert mass["pedestal"] == 60.864
    assert mass["left_upper_shoulder"] == mass["right_upper_shoulder"] == 5.70044
    assert mass["left_hand"] == 0.19125
    total_arm = sum(mass[f"left_{n}"] for n in (
        "upper_shoulder", "lower_shoulder", "upper_elbow", "lower_elbow", "upper_forearm",
        "lower_forearm", "wrist", "hand"))  # fmt: skip
    assert total_arm == pytest.approx(19.71082, abs=1e-5)


def test_only_primitive_geometry(urdf) -> None:
    for geometry in urdf.iter("geometry"):
        kinds = {child.tag for child in geometry}
        assert kinds <= {"box", "cylinder", "sphere"}, kinds
