"""The PyBullet arm backend against the real PyBullet and the real Baxter model."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from baxter_tutor.common.errors import BaxterTutorError
from baxter_tutor.robot import joints
from baxter_tutor.robot.ports import Arm
from baxter_tutor.robot.sim import PyBulletArm, default_urdf_path, save_png, save_strip
from baxter_tutor.robot.trajectory import Trajectory

UNTUCK = joints.POSES["untuck"]["left"]


@pytest.fixture(scope="module")
def shared() -> Iterator[PyBulletArm]:
    arm = PyBulletArm("left")
    yield arm
    arm.close()


@pytest.fixture
def arm(shared: PyBulletArm) -> PyBulletArm:
    shared.set_positions(UNTUCK)
    shared.set_other_arm(joints.POSES["untuck"]["right"])
    return shared


def touching(arm: PyBulletArm) -> bool:
    """True if any checked link is at or inside contact with head, torso or pedestal."""
    return any(
        p.getClosestPoints(arm.robot_id, arm.robot_id, 0.0, a, b, physicsClientId=arm.client_id)
        for a, _ in arm._checked[arm.side]
        for b, _ in arm._obstacles
    )


def line(q0: np.ndarray, q1: np.ndarray, duration: float, start: float = 0.0) -> Trajectory:
    times = start + np.linspace(0.0, duration, int(round(duration * 100)) + 1)
    s = np.linspace(0.0, 1.0, times.size)[:, None]
    return Trajectory(times, q0 + s * (q1 - q0), tuple(joints.joint_names("left")))


def test_implements_the_arm_protocol(arm: PyBulletArm) -> None:
    assert isinstance(arm, Arm)
    assert arm.control_dt == pytest.approx(0.01)
    assert arm.joint_names == [f"left_{j}" for j in joints.SHORT_NAMES]
    assert default_urdf_path() == arm.urdf_path
    assert default_urdf_path().is_file()


def test_starts_at_untuck_and_other_arm_holds_untuck() -> None:
    with PyBulletArm("right") as right:
        np.testing.assert_allclose(right.get_positions(), joints.POSES["untuck"]["right"])
        np.testing.assert_allclose(right.get_other_positions(), UNTUCK)
        np.testing.assert_allclose(
            right.hand_position("right"), joints.hand_position("right", right.get_positions()),
            atol=1e-6,
        )  # fmt: skip
        before = right.hand_position("left")
        right.jog(np.full(7, 0.5))
        np.testing.assert_allclose(right.hand_position("left"), before)
        right.set_other_arm(joints.POSES["neutral"]["left"])
        expected = joints.hand_position("left", joints.POSES["neutral"]["left"])
        np.testing.assert_allclose(right.hand_position("left"), expected, atol=1e-6)


def test_set_positions_clips_to_limits(arm: PyBulletArm) -> None:
    arm.set_positions(np.full(7, 10.0))
    np.testing.assert_array_equal(arm.get_positions(), joints.UPPER)


@pytest.mark.parametrize(("joint", "direction"), [("w0", 1.0), ("w1", -1.0), ("e1", 1.0)])
def test_jog_never_passes_position_or_velocity_limits(
    arm: PyBulletArm, joint: str, direction: float
) -> None:
    k = joints.joint_index(joint)
    v = np.zeros(7)
    v[k] = direction * 50.0  # far above the velocity limit
    previous = arm.get_positions()
    for _ in range(400):
        result = arm.jog(v)
        q = result.positions
        assert result.blocked is None
        assert np.all(q >= joints.LOWER) and np.all(q <= joints.UPPER)
        step = np.abs(q - previous)
        assert np.all(step <= joints.VELOCITY * arm.control_dt + 1e-12)
        assert joint in result.limited
        previous = q
    limit = joints.UPPER[k] if direction > 0 else joints.LOWER[k]
    assert arm.get_positions()[k] == limit
    np.testing.assert_array_equal(np.delete(arm.get_positions(), k), np.delete(UNTUCK, k))


def test_jog_toward_head_is_blocked_before_contact(arm: PyBulletArm) -> None:
    v = np.zeros(7)
    v[joints.joint_index("s1")] = -1.5  # raise the arm: the forearm swings toward the head
    blocked = None
    steps = 0
    while blocked is None and steps < 300:
        result = arm.jog(v)
        steps += 1
        assert not touching(arm)
        if result.blocked:
            blocked = result
    assert blocked is not None and steps > 5
    assert blocked.blocked == "left forearm would touch the head; stopped"
    held = arm.get_positions()
    np.testing.assert_array_equal(blocked.positions, held)
    assert arm.check_collision(held) is None
    # keeps refusing, the arm does not creep
    for _ in range(20):
        assert arm.jog(v).blocked
    np.testing.assert_array_equal(arm.get_positions(), held)
    # moving away is allowed
    back = arm.jog(-v)
    assert back.blocked is None and back.positions[1] > held[1]


def test_jog_toward_torso_is_blocked(arm: PyBulletArm) -> None:
    v = np.zeros(7)
    v[joints.joint_index("s1")] = 1.5  # lower the arm: the hand swings into the chest
    for _ in range(300):
        result = arm.jog(v)
        if result.blocked:
            break
    assert result.blocked == "left hand would touch the torso; stopped"


def test_check_collision_does_not_move_the_arm(arm: PyBulletArm) -> None:
    q = UNTUCK.copy()
    q[1] = -1.9
    hand = arm.hand_position()
    assert arm.check_collision(q) == "left forearm would touch the head"
    assert arm.check_collision(joints.POSES["neutral"]["left"]) is None
    np.testing.assert_array_equal(arm.get_positions(), UNTUCK)
    np.testing.assert_array_equal(arm.hand_position(), hand)


def test_jog_can_leave_a_contact_it_was_put_in(arm: PyBulletArm) -> None:
    q = UNTUCK.copy()
    q[1] = -1.9
    arm.set_positions(q)
    assert arm.check_collision(q) is not None
    v = np.zeros(7)
    v[1] = 1.5
    assert arm.jog(v).blocked is None
    assert arm.jog(-v).blocked is not None


@pytest.mark.parametrize(("speed", "frames"), [(1.0, 201), (2.0, 101), (3.0, 68)])
def test_playback_frames_and_times(arm: PyBulletArm, speed: float, frames: int) -> None:
    q1 = UNTUCK + np.array([0.3, 0.2, 0.0, -0.3, 0.2, -0.3, 0.4])
    traj = line(UNTUCK, q1, 2.0, start=0.41)
    out = list(arm.play(traj, speed=speed))
    assert len(out) == frames
    sim = np.array([f.sim_time for f in out])
    np.testing.assert_allclose(sim, np.arange(frames) * 0.01, atol=1e-12)
    expected_traj_time = np.minimum(0.41 + sim * speed, traj.end)
    np.testing.assert_allclose([f.traj_time for f in out], expected_traj_time, atol=1e-12)
    np.testing.assert_allclose(out[0].positions, traj.positions[0], atol=1e-12)
    np.testing.assert_allclose(out[-1].positions, traj.positions[-1], atol=1e-12)
    np.testing.assert_allclose(arm.get_positions(), traj.positions[-1], atol=1e-12)
    np.testing.assert_allclose(out[frames // 2].positions, traj.at(out[frames // 2].traj_time))
    assert all(f.stopped is None for f in out)
    np.testing.assert_allclose(
        arm.hand_position(), joints.hand_position("left", traj.positions[-1]), atol=1e-6
    )


def test_playback_is_lazy_and_sets_pose_before_each_frame(arm: PyBulletArm) -> None:
    q1 = UNTUCK + 0.2
    frames = arm.play(line(UNTUCK, q1, 1.0), speed=1.0)
    np.testing.assert_array_equal(arm.get_positions(), UNTUCK)
    for frame in frames:
        np.testing.assert_array_equal(arm.get_positions(), frame.positions)


def test_playback_that_would_collide_stops(arm: PyBulletArm) -> None:
    q1 = UNTUCK.copy()
    q1[1] = -2.0
    out = list(arm.play(line(UNTUCK, q1, 2.0), speed=1.0))
    last = out[-1]
    assert len(out) < 201
    assert last.stopped is not None and "head" in last.stopped and "stopped" in last.stopped
    assert all(f.stopped is None for f in out[:-1])
    np.testing.assert_array_equal(last.positions, out[-2].positions)
    np.testing.assert_array_equal(arm.get_positions(), out[-2].positions)
    assert arm.check_collision(arm.get_positions()) is None


def test_playback_of_the_other_arm_is_an_error(arm: PyBulletArm) -> None:
    right = Trajectory(np.array([0.0, 1.0]), np.zeros((2, 7)), tuple(joints.joint_names("right")))
    with pytest.raises(BaxterTutorError, match="moves the right arm.*left one"):
        arm.play(right)
    with pytest.raises(BaxterTutorError, match="speed"):
        arm.play(line(UNTUCK, UNTUCK + 0.1, 1.0), speed=0.0)


def test_two_arm_file_moves_the_other_arm(arm: PyBulletArm) -> None:
    left = line(UNTUCK, UNTUCK + 0.1, 0.5)
    right_q = joints.POSES["neutral"]["right"]
    both = Trajectory(
        left.times,
        np.hstack([left.positions, np.tile(right_q, (left.n_steps, 1))]),
        left.joint_names + tuple(joints.joint_names("right")),
        {"left": np.zeros(left.n_steps)},
    )
    list(arm.play(both))
    np.testing.assert_allclose(arm.get_other_positions(), right_q)


def test_render_shape_and_content(arm: PyBulletArm, tmp_path: Path) -> None:
    img = arm.render(160, 96)
    assert img.shape == (96, 160, 3) and img.dtype == np.uint8
    background = img[0, 0]
    differs = np.any(img != background, axis=2).mean()
    assert differs > 0.2
    red = (img[:, :, 0] > 120) & (img[:, :, 1] < 60) & (img[:, :, 2] < 60)
    assert red.mean() > 0.01  # Baxter's red arms are in the picture
    side = arm.render(64, 48, camera="left")
    assert side.shape == (48, 64, 3)
    # moving the arm changes the picture
    arm.set_positions(joints.POSES["zero"]["left"])
    assert np.any(arm.render(160, 96) != img)
    png = save_png(tmp_path / "one.png", img)
    strip_path = save_strip(tmp_path / "strip.png", [img, img, img], columns=2)
    from PIL import Image

    assert Image.open(png).size == (160, 96)
    assert Image.open(strip_path).size == (2 * 160 + 4, 2 * 96 + 4)


def test_two_arms_have_their_own_clients(arm: PyBulletArm) -> None:
    other = PyBulletArm("left")
    try:
        assert other.client_id != arm.client_id
        other.set_positions(joints.POSES["zero"]["left"])
        np.testing.assert_allclose(
            arm.hand_position(), joints.hand_position("left", UNTUCK), atol=1e-6
        )
        np.testing.assert_allclose(
            other.hand_position(), joints.hand_position("left", np.zeros(7)), atol=1e-6
        )
    finally:
        other.close()
    # the first arm still works after the second disconnected
    assert arm.jog(np.full(7, 0.1)).blocked is None
    assert arm.render(32, 24).shape == (24, 32, 3)
    with pytest.raises(BaxterTutorError, match="closed"):
        other.set_positions(UNTUCK)
