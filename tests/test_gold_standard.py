"""The bundled gold standard "Hello, please": its structure, its safety and its ASL shape.

Geometry is measured with the real PyBullet model (hand link poses and distance queries), so
a change to the URDF or to gold.ctl that breaks the salute, the circle or the clearance fails.
"""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from baxter_tutor.data import gold_script_path, gold_trajectory, load_gold_script
from baxter_tutor.robot.control_script import run_control_script
from baxter_tutor.robot.joints import LOWER, POSES, TASK_JOINTS, UPPER, hand_position
from baxter_tutor.robot.sim import PyBulletArm
from baxter_tutor.robot.sim.pybullet_arm import CHECKED_LINKS, OBSTACLE_LINKS


@pytest.fixture(scope="module")
def script():
    return load_gold_script()


@pytest.fixture(scope="module")
def arm():
    a = PyBulletArm("left")
    yield a
    a.close()


@pytest.fixture(scope="module")
def run(script, arm):
    """The gold standard played through the real arm's jog (collision-checked every step)."""
    traj, spans = run_control_script(script, arm=arm)
    return traj, spans


def _hand_path(arm: PyBulletArm, positions: np.ndarray) -> np.ndarray:
    out = np.empty((len(positions), 3))
    for k, q in enumerate(positions):
        arm.set_positions(q)
        out[k] = arm.hand_position()
    return out


def _index(traj, t: float) -> int:
    return int(np.argmin(np.abs(traj.times - t)))


def test_structure_nine_labelled_inputs_in_two_parts(script):
    assert gold_script_path().is_file()
    assert len(script.inputs) == 9
    assert script.parts == ("Hello", "Please")
    assert script.arm == "left"
    assert np.array_equal(script.start, POSES["untuck"]["left"])
    parts = [i.part for i in script.inputs]
    assert parts == sorted(parts, key=("Hello", "Please").index)  # Hello first, then Please
    assert parts.count("Hello") >= 2 and parts.count("Please") >= 2
    for inp in script.inputs:
        assert inp.label and len(inp.label) >= 5, inp
        assert 1 <= len(inp.rates) <= 2
        assert set(inp.rates) <= set(TASK_JOINTS)
        assert all(abs(r) > 0.1 for r in inp.rates.values())
    used = {j for inp in script.inputs for j in inp.rates}
    assert used == set(TASK_JOINTS)  # the paper's six joints, w2 untouched


def test_consecutive_inputs_differ_so_every_boundary_is_a_change(script):
    inputs = script.inputs
    for a, b in zip(inputs, inputs[1:], strict=False):
        sig_a = {j: np.sign(r) for j, r in a.rates.items()}
        sig_b = {j: np.sign(r) for j, r in b.rates.items()}
        assert sig_a != sig_b, (a.label, b.label)


def test_duration_and_limits(run):
    traj, _ = run
    assert 15.0 <= traj.duration <= 30.0
    assert traj.allclose(gold_trajectory(), atol=1e-12)
    q = traj.positions
    assert np.all(q >= LOWER + 0.05) and np.all(q <= UPPER - 0.05)


def test_collision_free_with_margin_at_every_sample(run, arm):
    traj, _ = run
    hits = [k for k, q in enumerate(traj.positions) if arm.check_collision(q) is not None]
    assert hits == []
    # and a real margin, not just "no contact": 3 cm from head and torso on every 2nd sample
    cid, body = arm.client_id, arm.robot_id
    links = [arm.link_index(f"left_{n}") for n in CHECKED_LINKS]
    obstacles = [arm.link_index(n) for n in OBSTACLE_LINKS]
    closest = np.inf
    for q in traj.positions[::2]:
        arm.set_positions(q)
        for a in links:
            for b in obstacles:
                for pt in p.getClosestPoints(body, body, 0.05, a, b, physicsClientId=cid):
                    closest = min(closest, pt[8])
    assert closest > 0.03


def test_hello_hand_at_head_height_beside_the_head_then_salutes_outward(run, arm):
    traj, spans = run
    hello = [s for s in spans if s.part == "Hello"]
    salute = hello[-1]
    assert "salute" in (salute.label or "")
    h0 = _hand_path(arm, traj.positions[[_index(traj, salute.start)]])[0]
    h1 = _hand_path(arm, traj.positions[[_index(traj, salute.end)]])[0]
    # at the head: head height, beside the head (its spheres span y -0.26..0.26), in front
    assert 0.6 <= h0[2] <= 0.8
    assert h0[1] > 0.3
    assert h0[0] > 0.15
    sweep = h1 - h0
    assert 0.20 <= np.linalg.norm(sweep) <= 0.30
    assert sweep[1] > 0.1 and sweep[0] > 0.05  # outward (+y) and forward (+x)
    assert abs(sweep[2]) < 0.08 and 0.55 <= h1[2] <= 0.8  # stays about at head height


def test_please_circle_in_front_of_the_chest(run, arm):
    traj, spans = run
    circle = [s for s in spans if s.label and s.label.startswith("circle")]
    assert len(circle) == 4
    i0, i1 = _index(traj, circle[0].start), _index(traj, circle[-1].end)
    path = _hand_path(arm, traj.positions[i0 : i1 + 1])
    assert np.linalg.norm(path[-1] - path[0]) < 0.01  # closed
    yz = path[:, 1:]
    diameter = max(np.linalg.norm(yz[:, None] - yz[None], axis=-1).max(), 0)
    assert 0.06 <= diameter <= 0.15
    centre = path.mean(axis=0)
    assert centre[0] > 0.25  # in front of the torso (its front face is at x = 0.12)
    assert abs(centre[1]) < 0.2  # in front of the body, not out to the side
    assert 0.15 <= centre[2] <= 0.45  # chest height, below the head
    # the numpy FK agrees with PyBullet on the circle's start (same robot)
    assert np.allclose(hand_position("left", traj.positions[i0]), path[0], atol=1e-6)
