"""Unit tests of the pure teleoperation mapping, the keyboard fallback and the recorder."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import threading

import numpy as np
import pytest

from baxter_tutor.common.errors import InputFileError, SessionError
from baxter_tutor.robot.gamepad import (
    KeyboardMapper,
    TeleopCommand,
    TeleopMapper,
    TeleopRecorder,
    detect_controller,
    load_mapping,
    mapping_from_dict,
)
from baxter_tutor.robot.gamepad.mapping import GRIPPER_CLOSED, GRIPPER_OPEN, Binding
from baxter_tutor.robot.joints import POSES, SHORT_NAMES, VELOCITY
from baxter_tutor.robot.ports import GamepadState, JogResult
from baxter_tutor.robot.teleop import jog_step

XBOX = "Xbox 360 Controller"


def pad(
    axes: dict[int, float] | None = None, buttons: set[int] = frozenset(), **kw
) -> GamepadState:
    """An Xbox-shaped state: 6 axes (triggers a2, a5 at rest -1), 11 buttons."""
    a = [0.0, 0.0, -1.0, 0.0, 0.0, -1.0]
    for i, v in (axes or {}).items():
        a[i] = v
    b = tuple(i in buttons for i in range(11))
    kw.setdefault("name", XBOX)
    return GamepadState(axes=tuple(a), buttons=b, hats=((0, 0),), **kw)


def j(name: str) -> int:
    return SHORT_NAMES.index(name)


# ----------------------------------------------------------------------------- detection, table
@pytest.mark.parametrize(
    ("name", "kind"),
    [
        ("Xbox 360 Controller", "xbox"),
        ("Microsoft X-Box One pad", "xbox"),
        ("Logitech Gamepad F310", "logitech"),
        ("Logitech Logitech Dual Action", "logitech"),
        ("Sony PLAYSTATION(R)3 Controller", "ps3"),
        ("Virtual Controller", "xbox"),
        ("", "xbox"),
    ],
)
def test_detect_controller(name: str, kind: str) -> None:
    assert detect_controller(name) == kind


def test_default_layouts_follow_the_sdk_index_maps() -> None:
    cfg = load_mapping()
    xb, lg, ps = (cfg.controllers[k].bindings for k in ("xbox", "logitech", "ps3"))
    assert (xb["rightStickHorz"].index, xb["rightStickVert"].index) == (3, 4)
    assert (lg["rightStickHorz"].index, lg["rightStickVert"].index) == (3, 4)
    assert (ps["rightStickHorz"].index, ps["rightStickVert"].index) == (2, 3)
    assert (xb["rightBumper"].text, lg["rightBumper"].text, ps["rightBumper"].text) == (
        "b5",
        "b5",
        "b11",
    )
    # SDK: rightTrigger is "a5 < 0" in ROS joy's sign, i.e. a5 > 0 in pygame's; PS3: b9.
    assert xb["rightTrigger"].text == "a5>0" and ps["rightTrigger"].text == "b9"
    assert (xb["function2"].text, lg["function2"].text) == ("b10", "b7")
    assert cfg.controllers["logitech"].deadband == 0.1
    assert cfg.controllers["ps3"].deadband == 0.1
    assert cfg.controllers["xbox"].deadband == 0.2  # the SDK's 0.5 is available as "sdk"


# ----------------------------------------------------------------------------- sticks
def test_right_stick_up_lowers_s1_velocity_and_right_raises_s0() -> None:
    m = TeleopMapper()
    up = m.update(pad({4: -1.0}))
    assert up.velocities[j("s1")] == pytest.approx(-0.5)  # s1 decreasing lifts the arm
    assert np.count_nonzero(up.velocities) == 1
    right = m.update(pad({3: 1.0}))
    assert right.velocities[j("s0")] == pytest.approx(0.5)
    assert np.count_nonzero(right.velocities) == 1
    assert right.pair == ("s0", "s1")


def test_deadband_and_proportional_scaling() -> None:
    m = TeleopMapper()
    assert not m.update(pad({3: 0.19, 4: -0.2})).velocities.any()
    # xbox deadband 0.2: 0.6 is (0.6 - 0.2) / 0.8 = half deflection -> half of 0.5 rad/s.
    assert m.update(pad({3: 0.6})).velocities[j("s0")] == pytest.approx(0.25)
    logi = TeleopMapper()
    assert logi.update(pad({3: 0.15}, name="Logitech Gamepad F310")).velocities[j("s0")] > 0
    sdk = TeleopMapper(mapping_from_dict({"controllers": {"xbox": {"deadband": "sdk"}}}))
    assert not sdk.update(pad({3: 0.45})).velocities.any()


def test_drive_with_jog_step_for_one_second_raises_the_arm() -> None:
    m = TeleopMapper()
    q = POSES["neutral"]["left"].copy()
    for _ in range(100):
        q, _applied, _lim = jog_step(q, m.update(pad({4: -1.0})).velocities, 0.01)
    assert q[j("s1")] == pytest.approx(POSES["neutral"]["left"][j("s1")] - 0.5)
    assert np.allclose(np.delete(q, j("s1")), np.delete(POSES["neutral"]["left"], j("s1")))


def test_max_speed_is_clipped_to_each_joints_velocity_limit() -> None:
    cfg = mapping_from_dict({"max_speed": 3.0})
    assert np.allclose(cfg.max_speed, np.minimum(3.0, VELOCITY))
    per = mapping_from_dict({"max_speed": {"s1": 1.0}})
    assert per.max_speed[j("s1")] == 1.0 and per.max_speed[j("s0")] == 0.5


# ----------------------------------------------------------------------------- buttons
def test_right_bumper_cycles_pairs_on_edges_only() -> None:
    m = TeleopMapper()
    seen = [m.pair]
    for _ in range(7):
        cmd = m.update(pad(buttons={5}))
        held = m.update(pad(buttons={5}))  # still held: no second cycle
        assert held.pair == cmd.pair
        m.update(pad())
        seen.append(cmd.pair)
        assert f"right stick now drives {cmd.pair[0]} and {cmd.pair[1]}" in cmd.events
    assert seen == [
        ("s0", "s1"),
        ("s1", "e0"),
        ("e0", "e1"),
        ("e1", "w0"),
        ("w0", "w1"),
        ("w1", "w2"),
        ("w2", "s0"),
        ("s0", "s1"),
    ]


def test_pair_moves_the_stick_to_other_joints() -> None:
    m = TeleopMapper()
    m.update(pad(buttons={5}))
    cmd = m.update(pad({3: 1.0, 4: 1.0}))
    assert cmd.pair == ("s1", "e0")
    assert cmd.velocities[j("s1")] > 0 and cmd.velocities[j("e0")] > 0
    assert cmd.velocities[j("s0")] == 0


def test_right_trigger_closes_while_held_and_opens_on_release() -> None:
    m = TeleopMapper()
    assert m.update(pad()).gripper is None
    assert m.update(pad({5: 1.0})).gripper == GRIPPER_CLOSED
    assert m.update(pad({5: 1.0})).gripper is None
    assert m.update(pad({5: -1.0})).gripper == GRIPPER_OPEN
    ps3 = TeleopMapper()
    name = "Sony PLAYSTATION(R)3 Controller"
    state = GamepadState(axes=(0.0,) * 4, buttons=tuple(i == 9 for i in range(17)), name=name)
    assert ps3.update(state).gripper == GRIPPER_CLOSED


def test_help_button_explains_the_current_pair() -> None:
    cmd = TeleopMapper().update(pad(buttons={6}))
    assert any("right bumper" in e and "s0" in e for e in cmd.events)


# ----------------------------------------------------------------------------- bad devices
def test_nan_axis_is_ignored_and_reported_once() -> None:
    m = TeleopMapper()
    first = m.update(pad({3: math.nan, 4: -1.0}))
    assert "axis 3 sent NaN; ignored" in first.events
    assert first.velocities[j("s0")] == 0 and first.velocities[j("s1")] < 0
    again = m.update(pad({3: math.nan}))
    assert not again.events and not again.velocities.any()
    inf = m.update(pad({4: math.inf}))
    assert "axis 4 sent inf; ignored" in inf.events and not inf.velocities.any()


def test_out_of_range_axis_is_clipped_and_reported_once() -> None:
    m = TeleopMapper()
    cmd = m.update(pad({3: 7.5}))
    assert cmd.velocities[j("s0")] == pytest.approx(0.5)
    assert any("axis 3 sent 7.5" in e and "clipped" in e for e in cmd.events)
    assert not m.update(pad({3: 7.5})).events
    # pygame reports a raw -32768 as -1.00003: normal, silently clipped.
    assert not TeleopMapper().update(pad({4: -1.0000305})).events


def test_missing_axis_on_a_small_pad_is_reported_not_raised() -> None:
    state = GamepadState(axes=(0.0, 0.0), buttons=(False,) * 4, name="Tiny pad")
    cmd = TeleopMapper().update(state)
    assert not cmd.velocities.any()
    assert any("has no axis 3" in e for e in cmd.events)


def test_disconnected_state_stops_and_passes_events_on() -> None:
    m = TeleopMapper()
    m.update(pad({4: -1.0}))
    cmd = m.update(GamepadState(connected=False, events=("gamepad unplugged: X",)))
    assert not cmd.connected and not cmd.velocities.any()
    assert cmd.events == ["gamepad unplugged: X"]


# ----------------------------------------------------------------------------- config file
def test_remap_from_a_file(tmp_path) -> None:
    f = tmp_path / "pad.json"
    f.write_text(json.dumps({"controllers": {"xbox": {"bindings": {"rightStickVert": "-a1"}}}}))
    m = TeleopMapper(load_mapping(f))
    cmd = m.update(pad({1: 1.0}))  # inverted: pushing the left stick down now lifts the arm
    assert cmd.velocities[j("s1")] == pytest.approx(-0.5)


@pytest.mark.parametrize(
    ("data", "key", "problem"),
    [
        ({"contoller": "xbox"}, "contoller", "unknown key"),
        ({"controller": "gamecube"}, "controller", "gamecube"),
        ({"max_speed": -1}, "max_speed", "outside"),
        ({"max_speed": {"q9": 1}}, "max_speed.q9", "unknown key"),
        ({"controllers": {"xbox": {"deadband": 1.5}}}, "controllers.xbox.deadband", "outside"),
        (
            {"controllers": {"ps3": {"bindings": {"rightStickHorz": "b3"}}}},
            "controllers.ps3.bindings.rightStickHorz",
            "stick axis",
        ),
        (
            {"controllers": {"xbox": {"bindings": {"rightBumper": "z9"}}}},
            "controllers.xbox.bindings.rightBumper",
            "not a binding",
        ),
        ({"keyboard": {"keys": {"q": "s9+"}}}, "keyboard.keys.q", "not a joint direction"),
        ({"keyboard": {"hold": "long"}}, "keyboard.hold", "expected a number"),
        ({"version": 2}, "version", "unsupported"),
    ],
)
def test_bad_config_names_the_file_and_the_key(tmp_path, data, key, problem) -> None:
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(data))
    with pytest.raises(InputFileError) as info:
        load_mapping(f)
    msg = str(info.value)
    assert str(f) in msg and repr(key) in msg and problem in msg


def test_bad_json_and_missing_file(tmp_path) -> None:
    f = tmp_path / "broken.json"
    f.write_text('{\n  "controller": "xbox",\n  oops\n}')
    with pytest.raises(InputFileError) as info:
        load_mapping(f)
    assert info.value.line == 3 and str(f) in str(info.value)
    with pytest.raises(InputFileError, match="does not exist"):
        load_mapping(tmp_path / "none.json")


def test_binding_parser() -> None:
    assert Binding.parse("-a3").sign == -1.0
    t = Binding.parse("a2<-0.5")
    assert (t.kind, t.index, t.sign, t.threshold) == ("axis_threshold", 2, -1.0, -0.5)
    assert Binding.parse("h0up").direction == "up"
    with pytest.raises(ValueError):
        Binding.parse("a")


# ----------------------------------------------------------------------------- keyboard
class FakeClock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def test_keyboard_keys_are_the_sdk_ones() -> None:
    keys = load_mapping().keyboard.keys
    expect = {"9": "s0", "8": "s1", "o": "e0", "i": "e1", "l": "w0", "k": "w1", ".": "w2"}
    for key, joint in expect.items():
        assert keys[key] == (j(joint), 1.0)
    for key, joint in {"6": "s0", "7": "s1", "y": "e0", "u": "e1", "h": "w0", "j": "w1"}.items():
        assert keys[key] == (j(joint), -1.0)
    assert keys["n"] == (j("w2"), -1.0)
    assert keys[","] == "gripper_close" and keys["m"] == "gripper_open"


def test_keyboard_tap_moves_one_sdk_step() -> None:
    clock = FakeClock()
    kb = KeyboardMapper(clock=clock)
    q = np.zeros(7)
    first = kb.key("8")
    assert first.velocities[j("s1")] == pytest.approx(0.5)
    for _ in range(50):
        q, _a, _l = jog_step(q, kb.update().velocities, 0.01)
        clock.t += 0.01
    assert q[j("s1")] == pytest.approx(0.1, abs=0.006)
    assert not kb.update().velocities.any()


def test_keyboard_auto_repeat_moves_smoothly_and_stops_after_release() -> None:
    clock = FakeClock()
    kb = KeyboardMapper(clock=clock)
    q = np.zeros(7)
    speeds = []
    for step in range(100):  # 1 s held, terminal repeats every 40 ms
        if step % 4 == 0:
            kb.key("7")
        cmd = kb.update()
        speeds.append(cmd.velocities[j("s1")])
        q, _a, _l = jog_step(q, cmd.velocities, 0.01)
        clock.t += 0.01
    assert all(s == pytest.approx(-0.5) for s in speeds)  # never stutters
    clock.t += kb.config.keyboard.hold
    assert not kb.update().velocities.any()
    assert q[j("s1")] == pytest.approx(-0.5)


def test_keyboard_opposite_key_gripper_aliases_and_unbound_keys() -> None:
    kb = KeyboardMapper(clock=FakeClock())
    kb.key("9")
    assert kb.key("6").velocities[j("s0")] == pytest.approx(-0.5)
    assert kb.key("comma").gripper == GRIPPER_CLOSED
    assert kb.key("m").gripper == GRIPPER_OPEN
    assert kb.handles("full_stop") and not kb.handles("x")
    before = kb.update().velocities.copy()
    assert np.array_equal(kb.key("x").velocities, before)
    kb.release_all()
    assert not kb.update().velocities.any()


# ----------------------------------------------------------------------------- recorder
def cmd(v: float = 0.5, connected: bool = True, gripper: float | None = None) -> TeleopCommand:
    vel = np.zeros(7)
    vel[j("s0")] = v
    return TeleopCommand(vel, ("s0", "s1"), gripper, [], connected)


class ArmLike:
    def __init__(self) -> None:
        self.q = np.zeros(7)

    def jog(self, velocities: np.ndarray) -> JogResult:
        self.q, _a, limited = jog_step(self.q, velocities, 0.01)
        return JogResult(self.q.copy(), limited)


def test_recorder_pauses_on_unplug_without_losing_samples() -> None:
    arm = ArmLike()
    rec = TeleopRecorder(arm.jog, arm.q)
    for _ in range(30):
        rec.step(cmd())
    kept = rec.trajectory()
    events = rec.step(cmd(connected=False))
    assert rec.paused and "paused" in events[0] and "31 samples kept" in events[0]
    for _ in range(20):
        assert rec.step(cmd(connected=False)) == []
    assert rec.n_samples == 31
    assert "resumed" in rec.step(cmd())[0]
    for _ in range(9):
        rec.step(cmd())
    traj = rec.trajectory()
    assert traj.n_steps == 41
    assert np.allclose(traj.positions[:31], kept.positions)
    assert np.allclose(np.diff(traj.times), 0.01)
    assert traj.joint_names[0] == "left_s0" and traj.column("s0")[-1] == pytest.approx(0.2)


def test_recorder_manual_pause_is_not_undone_by_a_connected_pad() -> None:
    arm = ArmLike()
    rec = TeleopRecorder(arm.jog)
    rec.step(cmd(gripper=GRIPPER_CLOSED))
    rec.pause()
    rec.step(cmd())
    assert rec.n_samples == 1 and rec.paused
    rec.resume()
    rec.step(cmd())
    assert rec.n_samples == 2
    assert list(rec.trajectory().grippers["left"]) == [GRIPPER_CLOSED, GRIPPER_CLOSED]


def test_recorder_reports_a_blocked_step_and_refuses_empty() -> None:
    with pytest.raises(SessionError):
        TeleopRecorder(ArmLike().jog).trajectory()
    rec = TeleopRecorder(lambda v: JogResult(np.zeros(7), (), "the hand would touch the head"))
    assert rec.step(cmd()) == ["the hand would touch the head"]
    assert rec.step(cmd()) == []  # said once while it stays blocked


def test_mapping_and_recorder_do_not_import_pygame() -> None:
    code = (
        "import sys, baxter_tutor.robot.gamepad, baxter_tutor.robot.gamepad.mapping, "
        "baxter_tutor.robot.gamepad.recorder; print('pygame' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# ----------------------------------------------------------------------------- reader thread
class FakePad:
    """A Gamepad without pygame: counts polls."""

    def __init__(self) -> None:
        self.polls = 0
        self.closed = False

    def poll(self) -> GamepadState:
        self.polls += 1
        return GamepadState(axes=(0.0,) * 6, buttons=(False,) * 11, name=XBOX)

    def close(self) -> None:
        self.closed = True


def test_reader_reraises_callback_errors_and_closes_a_pad_it_made() -> None:
    from baxter_tutor.robot.gamepad.pygame_pad import GamepadReader

    made: list[FakePad] = []
    calls = threading.Event()

    def factory() -> FakePad:
        made.append(FakePad())
        return made[-1]

    def bad(_state: GamepadState) -> None:
        calls.set()
        raise RuntimeError("callback bug")

    reader = GamepadReader(factory, bad, hz=200).start()
    assert calls.wait(5.0)
    assert reader.running  # a bad callback does not kill the reader
    with pytest.raises(RuntimeError, match="callback bug"):
        reader.stop()
    assert made[0].closed


def test_reader_reports_a_pad_that_cannot_be_made() -> None:
    from baxter_tutor.common.errors import DeviceError
    from baxter_tutor.robot.gamepad.pygame_pad import GamepadReader

    def broken() -> FakePad:
        raise DeviceError("no SDL here")

    with pytest.raises(DeviceError, match="no SDL here"):
        GamepadReader(broken, lambda s: None).start()
    pad = FakePad()
    reader = GamepadReader(pad, lambda s: None, hz=200).start()
    reader.stop()
    assert pad.polls > 0 and not pad.closed  # a pad handed in stays the caller's to close
