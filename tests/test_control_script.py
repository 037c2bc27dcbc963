"""Control scripts: the agreed format, one clear error per mistake, exact round trip through
format_control_script, and integration through the same jog_step the gamepad uses."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from baxter_tutor.common.errors import (
    BaxterTutorError,
    CollisionError,
    ControlScriptError,
    ExitCode,
)
from baxter_tutor.robot.control_script import (
    DEFAULT_RATE,
    ControlInput,
    ControlScript,
    Wait,
    format_control_script,
    load_control_script,
    parse_control_script,
    run_control_script,
)
from baxter_tutor.robot.joints import LOWER, POSES, SHORT_NAMES, UPPER, VELOCITY, joint_names
from baxter_tutor.robot.ports import JogResult
from baxter_tutor.robot.teleop import jog_step

BAD = Path(__file__).parent / "data" / "bad"

EXAMPLE = """\
# Hello, please: the gold standard
arm left
start untuck
rate 0.5
part Hello
s1- e1+ 1.2s   # raise the arm
s1-0.4 e1+0.3 1.5s  # lift and bend
wait 0.5s
part Please
w1+ 800ms
e0- 2   # bare seconds
"""


# ------------------------------------------------------------------ parsing
def test_parses_the_agreed_example():
    s = parse_control_script(EXAMPLE, "hello.ctl")
    assert s.arm == "left" and s.path == "hello.ctl"
    assert np.array_equal(s.start, POSES["untuck"]["left"])
    assert not s.start.flags.writeable
    assert s.parts == ("Hello", "Please")
    kinds = [type(x).__name__ for x in s.steps]
    assert kinds == ["ControlInput", "ControlInput", "Wait", "ControlInput", "ControlInput"]
    a, b, w, c, d = s.steps
    assert (a.line, a.rates, a.duration, a.label, a.part) == (
        6,
        {"s1": -0.5, "e1": 0.5},
        1.2,
        "raise the arm",
        "Hello",
    )
    assert (b.rates, b.duration, b.label) == ({"s1": -0.4, "e1": 0.3}, 1.5, "lift and bend")
    assert (w.line, w.duration) == (8, 0.5)
    assert (c.rates, c.duration, c.label, c.part) == ({"w1": 0.5}, 0.8, None, "Please")
    assert (d.rates, d.duration, d.label) == ({"e0": -0.5}, 2.0, "bare seconds")
    assert s.inputs == (a, b, c, d)
    assert s.duration == pytest.approx(6.0)


def test_defaults_and_free_forms():
    s = parse_control_script("start neutral\n\n  # comment\ns1+ 1.2 s\ne1+ w1- 1\n")
    assert s.arm == "left" and s.parts == ()
    assert s.steps[0].rates == {"s1": DEFAULT_RATE} and s.steps[0].duration == 1.2
    assert s.steps[0].part is None and s.steps[0].label is None
    assert s.steps[1].rates == {"e1": DEFAULT_RATE, "w1": -DEFAULT_RATE}


def test_right_arm_and_numeric_start():
    s = parse_control_script("arm right\nstart 0.1, -0.5, 0, 1.0, 0, 1.2, -0.3\nw0+3.9 0.1s\n")
    assert s.arm == "right"
    assert np.array_equal(s.start, [0.1, -0.5, 0, 1.0, 0, 1.2, -0.3])
    assert s.inputs[0].rates == {"w0": 3.9}  # wrist joints allow 4 rad/s
    assert np.array_equal(
        parse_control_script("arm right\nstart untuck\ns0+ 1s").start, POSES["untuck"]["right"]
    )


def test_more_than_two_joints_are_allowed():
    s = parse_control_script("start untuck\ns0+ s1- e0+ e1+ 1s\n")
    assert list(s.inputs[0].rates) == ["s0", "s1", "e0", "e1"]


BAD_SCRIPTS = {
    "empty.ctl": (None, "empty script"),
    "no_inputs.ctl": (None, "no control inputs"),
    "bad_joint.ctl": (4, "unknown joint 'x3'"),
    "bad_direction.ctl": (2, "bad direction in 's1'"),
    "bad_duration.ctl": (2, "bad duration '1.2 sec'"),
    "zero_duration.ctl": (2, "bad duration '0s': it must be more than 0"),
    "missing_start.ctl": (2, "missing start"),
    "unknown_pose.ctl": (1, "unknown pose name 'home'"),
    "start_count.ctl": (1, "wrong number of start values: 6, expected 7"),
    "start_limits.ctl": (1, "start outside limits: e1 = 90.0 rad"),
    "rate_too_high.ctl": (3, "s1 at 2.5 rad/s; s1 allows at most 1.5 rad/s"),
    "unknown_directive.ctl": (2, "unknown directive 'speed'"),
    "duplicate_joint.ctl": (2, "joint s1 appears twice on one line"),
    "non_utf8.ctl": (2, "is not UTF-8 text (byte 0xe9"),
    "binary.ctl": (2, "is a binary file"),
}


@pytest.mark.parametrize("name", sorted(BAD_SCRIPTS))
def test_bad_script_file_names_file_line_and_problem(name):
    line, problem = BAD_SCRIPTS[name]
    path = BAD / name
    with pytest.raises(ControlScriptError) as info:
        load_control_script(path)
    err = info.value
    where = f"{path}, line {line}: " if line is not None else f"{path}: "
    assert str(err).startswith(where), str(err)
    assert problem in str(err)
    assert err.line == line and err.hint
    assert err.exit_code == ExitCode.BAD_INPUT


INLINE_ERRORS = [
    ("arm left\narm left\nstart untuck\ns1- 1s", 2, "'arm' given twice (first on line 1)"),
    ("arm up\nstart untuck\ns1- 1s", 1, "bad arm 'up'"),
    ("start untuck\nstart tuck\ns1- 1s", 2, "'start' given twice"),
    ("start untuck\ns1- 1s\narm right", 3, "'arm' must come before the first control input"),
    ("start untuck\nrate 0\ns1- 1s", 2, "bad rate 0"),
    ("start untuck\nrate -1\ns1- 1s", 2, "bad rate '-1'"),
    ("start untuck\nrate 2\ns1- 1s", 3, "(the rate set on line 2)"),
    ("start untuck\npart\ns1- 1s", 2, "'part' needs a name"),
    ("start untuck\nwait\ns1- 1s", 2, "bad wait ''"),
    ("start untuck\nwait 1s 2s\ns1- 1s", 2, "bad wait '1s 2s'"),
    ("start untuck\ns1+0 1s", 2, "bad rate in 's1+0'"),
    ("start untuck\ns1+x 1s", 2, "bad direction or rate in 's1+x'"),
    ("start untuck\ns1- 5000s", 2, "longer than 3600 s"),
    ("start untuck\ns1-", 2, "missing duration after 's1-'"),
    ("start untuck\ns1- 1s e1+", 2, "missing duration: the line ends with 'e1+'"),
    ("start untuck\ns1- 1s e1+ 2s", 2, "duration '1s' in the middle"),
    ("start untuck\n1.5s", 2, "no joint before the duration"),
    ("start untuck\nleft_s1+ 1s", 2, "unknown joint 'left_s1'"),
    ("start untuck\nS1+ 1s", 2, "unknown joint 'S1'"),
    ("start 0 0 0 0 0 x 0\ns1- 1s", 1, "bad start value 'x'"),
    ("start untuck\r\n\r\ns1- 1s\r\nfoo", 4, "unknown directive 'foo'"),
]


@pytest.mark.parametrize(("text", "line", "problem"), INLINE_ERRORS)
def test_inline_errors_name_the_line(text, line, problem):
    with pytest.raises(ControlScriptError) as info:
        parse_control_script(text, "inline.ctl")
    assert info.value.line == line
    assert str(info.value).startswith(f"inline.ctl, line {line}: ")
    assert problem in str(info.value), str(info.value)


def test_the_arms_joint_name_hint():
    with pytest.raises(ControlScriptError) as info:
        parse_control_script("start untuck\nleft_s1+ 1s")
    assert "'arm' line" in info.value.hint


def test_missing_script_file_is_not_found(tmp_path):
    with pytest.raises(ControlScriptError) as info:
        load_control_script(tmp_path / "absent.ctl")
    assert info.value.exit_code == ExitCode.NOT_FOUND and "absent.ctl" in str(info.value)


# ------------------------------------------------------------------ format round trip
def test_format_round_trips_the_example():
    s = parse_control_script(EXAMPLE, "hello.ctl")
    text = format_control_script(s)
    assert parse_control_script(text) == s
    assert "rate 0.5" in text and "s1- e1+ 1.2s  # raise the arm" in text
    assert format_control_script(parse_control_script(text)) == text


def test_equality_ignores_source_location_only():
    s = parse_control_script(EXAMPLE)
    moved = parse_control_script("\n\n" + EXAMPLE, "other.ctl")
    assert moved == s
    assert parse_control_script(EXAMPLE.replace("1.2s", "1.3s")) != s
    assert parse_control_script(EXAMPLE.replace("start untuck", "start neutral")) != s


def test_format_writes_numeric_start_and_refuses_unwritable_parts():
    s = ControlScript(
        "left",
        np.array([0.1, -0.2, 0.3, 0.4, 0.5, 0.6, 0.7]),
        (
            ControlInput(1, {"s0": 0.25}, 1.0, None, "A"),
            ControlInput(2, {"s0": -0.3}, 1, None, None),
        ),
        ("A",),
    )
    with pytest.raises(ValueError, match="part None"):
        format_control_script(s)
    ok = ControlScript(s.arm, s.start, s.steps[:1], s.parts)
    assert parse_control_script(format_control_script(ok)) == ok


_rate = st.floats(0.01, 1.5).map(lambda r: round(r, 3))
_duration = st.floats(0.01, 30.0)
_label = st.one_of(
    st.none(), st.text(alphabet="abcdefghij #,.", min_size=1, max_size=12).map(str.strip)
).map(lambda s: s or None)
_part = st.one_of(st.none(), st.sampled_from(["Hello", "Please", "part two"]))


@st.composite
def _scripts(draw):
    arm = draw(st.sampled_from(["left", "right"]))
    if draw(st.booleans()):
        start = POSES[draw(st.sampled_from(sorted(POSES)))][arm]
    else:
        start = np.array([draw(st.floats(lo, hi)) for lo, hi in zip(LOWER, UPPER, strict=True)])
    steps = []
    part = None
    for line in range(draw(st.integers(1, 8))):
        if draw(st.integers(0, 3)) == 0:
            steps.append(Wait(line, draw(_duration)))
            continue
        joints = draw(st.lists(st.sampled_from(SHORT_NAMES), min_size=1, max_size=3, unique=True))
        rates = {j: draw(_rate) * draw(st.sampled_from([-1, 1])) for j in joints}
        new_part = draw(_part)
        if new_part is not None:
            part = new_part
        steps.append(ControlInput(line, rates, draw(_duration), draw(_label), part))
    if not any(isinstance(s, ControlInput) for s in steps):
        steps.append(ControlInput(99, {"s1": -0.5}, 1.0, None, part))
    parts = []
    for s in steps:
        if isinstance(s, ControlInput) and s.part and s.part not in parts:
            parts.append(s.part)
    return ControlScript(arm, start, tuple(steps), tuple(parts))


@settings(max_examples=80, deadline=None)
@given(_scripts())
def test_parse_format_round_trip_property(script):
    assert parse_control_script(format_control_script(script)) == script


# ------------------------------------------------------------------ running
def test_run_integrates_with_jog_step_at_100_hz():
    s = parse_control_script("start untuck\ns1- e1+ 1.2s  # raise\nwait 0.5s\nw1+0.3 0.25s")
    traj, spans = run_control_script(s)
    assert traj.joint_names == tuple(joint_names("left"))
    assert traj.n_steps == 1 + 120 + 50 + 25
    assert np.allclose(np.diff(traj.times), 0.01) and traj.times[0] == 0.0
    assert np.array_equal(traj.positions[0], POSES["untuck"]["left"])
    assert np.all(traj.grippers["left"] == 100.0)
    # the same loop by hand, with jog_step, gives the very same numbers
    q = POSES["untuck"]["left"].copy()
    expected = [q]
    for v, count in (((0, -0.5, 0, 0.5, 0, 0, 0), 120), ((0,) * 7, 50), ((0,) * 5 + (0.3, 0), 25)):
        for _ in range(count):
            q, _, _ = jog_step(q, np.array(v, dtype=float), 0.01)
            expected.append(q)
    assert np.array_equal(traj.positions, np.array(expected))
    assert traj.column("s1")[120] == pytest.approx(-1.0 - 0.6)
    assert [(sp.index, sp.label, sp.joints) for sp in spans] == [
        (0, "raise", ("s1", "e1")),
        (1, None, ("w1",)),
    ]
    assert spans[0].start == 0.0 and spans[0].end == pytest.approx(1.2)
    assert spans[1].start == pytest.approx(1.7) and spans[1].end == pytest.approx(1.95)


def test_run_respects_t0_hz_and_the_arm():
    s = parse_control_script("arm right\nstart untuck\npart P\ns0+ 1s # out")
    traj, spans = run_control_script(s, hz=50, t0=0.413201)
    assert traj.joint_names == tuple(joint_names("right"))
    assert traj.n_steps == 51 and traj.start == 0.413201
    assert traj.end == pytest.approx(1.413201)
    assert spans[0].part == "P" and spans[0].start == 0.413201
    assert set(traj.grippers) == {"right"}


def test_run_stops_at_the_position_limit():
    s = parse_control_script("start untuck\ne1+1.5 5s")
    traj, _ = run_control_script(s)
    e1 = traj.column("e1")
    assert e1.max() == UPPER[3] and np.all(e1 <= UPPER[3])
    assert np.all(np.abs(np.diff(e1)) <= VELOCITY[3] * 0.01 + 1e-12)


def test_durations_round_cumulatively_and_never_vanish():
    s = parse_control_script("start untuck\ns1- 0.004s\ns1+ 0.013s\ns1- 0.013s")
    traj, spans = run_control_script(s)
    assert [round((sp.end - sp.start) * 100) for sp in spans] == [1, 1, 1]
    long = parse_control_script("start untuck\n" + "s1- 0.015s\n" * 20)
    traj, _ = run_control_script(long)
    assert traj.n_steps - 1 == 30  # 20 * 1.5 periods, total kept


class FakeArm:
    """Records calls; blocks the jog number ``block_at`` (0-based) as a collision would."""

    side = "left"
    control_dt = 0.01

    def __init__(self, block_at: int | None = None) -> None:
        self.block_at = block_at
        self.q = np.zeros(7)
        self.calls: list[str] = []
        self.jogs = 0

    @property
    def joint_names(self) -> list[str]:
        return joint_names("left")

    def get_positions(self) -> np.ndarray:
        return self.q.copy()

    def set_positions(self, q: np.ndarray) -> None:
        self.calls.append("set")
        self.q = np.clip(np.asarray(q, dtype=float), LOWER, UPPER)

    def jog(self, velocities: np.ndarray) -> JogResult:
        self.calls.append("jog")
        if self.jogs == self.block_at:
            return JogResult(self.q.copy(), blocked="left hand would touch the head")
        self.jogs += 1
        self.q, _, limited = jog_step(self.q, velocities, self.control_dt)
        return JogResult(self.q.copy(), limited)


def test_run_through_an_arm_sets_the_start_then_jogs():
    s = parse_control_script("start untuck\ns1- 0.5s\nwait 0.1s")
    arm = FakeArm()
    traj, _ = run_control_script(s, arm=arm)
    assert arm.calls[0] == "set" and arm.calls.count("jog") == 60
    assert np.array_equal(traj.positions, run_control_script(s)[0].positions)


def test_blocked_step_raises_collision_naming_the_line():
    s = parse_control_script("start untuck\ns1- 0.5s\ne1+ 1s  # towards the head", "gold.ctl")
    with pytest.raises(CollisionError) as info:
        run_control_script(s, arm=FakeArm(block_at=70))
    assert str(info.value).startswith("gold.ctl, line 3: left hand would touch the head")
    assert info.value.exit_code == ExitCode.COLLISION


def test_run_rejects_a_mismatched_arm():
    s = parse_control_script("arm right\nstart untuck\ns1- 1s")
    with pytest.raises(ValueError, match="right arm"):
        run_control_script(s, arm=FakeArm())


# ------------------------------------------------------------------ fuzzing
@settings(max_examples=200, deadline=None)
@given(st.text(max_size=300))
def test_fuzz_text_raises_only_project_errors(text):
    try:
        parse_control_script(text, "fuzz.ctl")
    except BaxterTutorError:
        pass


_TOKENS = st.sampled_from(
    [
        "arm", "left", "right", "start", "untuck", "rate", "part", "wait", "s1-", "e1+", "w0+3",
        "s0+0.4", "s1", "x1+", "1.2s", "800ms", "0", "-1", "1e400", "nan", "#", "# label", "s",
        "ms", "1,2", "0.5", "\t", "\r", "1e-400s", "s1+1e-9", "9" * 30,
    ]
)  # fmt: skip


@settings(max_examples=200, deadline=None)
@given(st.lists(st.lists(_TOKENS, max_size=6).map(" ".join), max_size=8))
def test_fuzz_grammar_like_lines_raise_only_project_errors(lines):
    text = "\n".join(lines)
    try:
        s = parse_control_script(text, "fuzz.ctl")
    except BaxterTutorError as err:
        assert isinstance(err, ControlScriptError)
    else:
        assert s.inputs and all(st.duration > 0 for st in s.steps)
        assert parse_control_script(format_control_script(s)) == s
