"""A second, independent simulated expert: joystick demonstrations of Baxter's left arm.

Written from its own spec (docs/joystick-gen.md), apart from the project's first generator
(``baxter_tutor.experts``), so that it can serve as test data not written in the same breath
as the learning code. It depends on numpy and the standard library only.

The pieces:

* a :class:`Motion` is a task description, an ordered tuple of intended :class:`Input` s; each
  input pushes the stick for one or more joints, each with a direction and a stick fraction,
  for a nominal duration or until a target displacement;
* a simulated expert (a ``skill`` in (0, 1] and a ``seed``) turns a motion into the stick
  signals actually commanded at 100 Hz: analog speed that varies within an input, timing and
  reaction-time jitter, hesitations, overshoot-and-correct, inputs that start before the
  previous one ends;
* the arm answers each joint's commanded velocity with a first-order lag, then an
  acceleration limit and the velocity limit, integrated to positions that stop at the joint
  limits; the recording adds sensor noise and lies on the 2*pi/16384 rad encoder grid;
* the truth of a demonstration is the list of command :class:`Span` s (stick leaves zero,
  stick back at zero), and :func:`truth_boundaries` turns them into change points.

Public API: :class:`Demo`, :class:`Span`, :class:`Input`, :class:`Motion`, :data:`MOTIONS`,
:func:`simulate`, :func:`cohort`, :func:`gold`, :func:`truth_boundaries`, :func:`respond`,
:func:`command_spans`, :class:`ExpertParams`, :func:`random_motion`.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import cast

import numpy as np

# --------------------------------------------------------------------------------------------
# Robot constants. Position and velocity limits of the LEFT arm, copied as numbers from
# /work/shared/reference/baxter.md, section 1a (baxter_base.urdf.xacro of baxter_common 1.2.0).
# --------------------------------------------------------------------------------------------

JOINTS: tuple[str, ...] = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")


def _frozen(values: Sequence[float]) -> np.ndarray:
    a = np.array(values, dtype=float)
    a.setflags(write=False)
    return a


#: lower position limits, rad (baxter.md §1a)
LOWER = _frozen([-1.70167993878, -2.147, -3.05417993878, -0.05, -3.059, -1.57079632679, -3.059])
#: upper position limits, rad (baxter.md §1a)
UPPER = _frozen([1.70167993878, 1.047, 3.05417993878, 2.618, 3.059, 2.094, 3.059])
#: velocity limits, rad/s (baxter.md §1a: 1.5 for s0..e1, 4.0 for w0..w2)
VEL_LIMIT = _frozen([1.5, 1.5, 1.5, 1.5, 4.0, 4.0, 4.0])

# Modelling choices of this generator (not from the reference): the response lag and the
# acceleration limit per joint; the shoulders are slowest, the wrist fastest.
#: first-order lag time constant per joint, s
TAU = _frozen([0.15, 0.14, 0.12, 0.11, 0.08, 0.07, 0.06])
#: acceleration limit per joint, rad/s^2
ACCEL_LIMIT = _frozen([3.0, 3.0, 4.0, 4.0, 8.0, 8.0, 8.0])

RATE = 100  # Hz, the joint_recorder / joystick loop rate
DT = 1.0 / RATE
#: Baxter's encoder resolution: recorded positions are multiples of it
ENCODER_STEP = 2.0 * math.pi / 16384
#: the neutral pose (baxter.md §1c), the default start
NEUTRAL: tuple[float, ...] = (0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0)

_INDEX = {name: i for i, name in enumerate(JOINTS)}
_SHAPES = ("ramp", "sine")

RAMP_NOMINAL = 0.15  # s, the stick's ramp-up and ramp-down time in the gold
MIN_SPAN = 0.08  # s, the shortest stick push the generator emits
MIN_ZERO = 0.05  # s, stick at rest between two same-direction pushes of one joint
LEAD_IN_GOLD = 0.5  # s of rest before the first input in the gold
TAIL_GOLD = 1.0  # s of rest after the last input in the gold


def joint_index(name: str) -> int:
    """0..6 for "s0".."w2" (a ``left_`` prefix is accepted)."""
    return _INDEX[name.removeprefix("left_")]


# --------------------------------------------------------------------------------------------
# Task descriptions
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Input:
    """One intended stick push: joints, their directions (+1/-1) and stick fractions (0..1].

    Exactly one of ``duration`` (s, the stick's time away from zero) and ``displacement``
    (rad moved by the FIRST joint; the others move in proportion to their speed, i.e. stick
    fraction times velocity limit) is given.
    ``gap`` is the nominal time from the end of the previous input to the start of this one
    (negative: this input starts before the previous ends, by design). ``shape`` is the
    stick profile: "ramp" (ramp up, hold, ramp down) or "sine" (a half sine, as when the
    stick traces a circle or swings side to side). A ``rhythmic`` input is part of an
    oscillation: the expert neither corrects it nor pauses inside it.
    """

    joints: tuple[str, ...]
    directions: tuple[int, ...]
    speeds: tuple[float, ...]
    duration: float | None = None
    displacement: float | None = None
    gap: float = 0.4
    shape: str = "ramp"
    rhythmic: bool = False

    def __post_init__(self) -> None:
        n = len(self.joints)
        if n == 0 or len(self.directions) != n or len(self.speeds) != n:
            raise ValueError("an input needs as many directions and speeds as joints")
        if len(set(self.joints)) != n or any(j not in _INDEX for j in self.joints):
            raise ValueError(f"bad joints {self.joints}")
        if any(d not in (-1, 1) for d in self.directions):
            raise ValueError("directions are +1 or -1")
        if any(not 0.0 < s <= 1.0 for s in self.speeds):
            raise ValueError("stick fractions lie in (0, 1]")
        if (self.duration is None) == (self.displacement is None):
            raise ValueError("give exactly one of duration and displacement")
        if (self.duration is not None and self.duration <= 0) or (
            self.displacement is not None and self.displacement <= 0
        ):
            raise ValueError("duration and displacement are positive")
        if self.shape not in _SHAPES:
            raise ValueError(f"shape is one of {_SHAPES}")

    @classmethod
    def of(
        cls,
        spec: str,
        speed: float | Sequence[float],
        *,
        disp: float | None = None,
        dur: float | None = None,
        gap: float = 0.4,
        shape: str = "ramp",
        rhythmic: bool = False,
    ) -> Input:
        """Shorthand: ``Input.of("s1+ e1-", 0.4, disp=0.3)``."""
        parts = spec.split()
        joints = tuple(p[:-1] for p in parts)
        dirs = tuple(1 if p[-1] == "+" else -1 for p in parts)
        if any(p[-1] not in "+-" for p in parts):
            raise ValueError(f"bad input spec {spec!r}")
        speeds = (
            (float(speed),) * len(parts)
            if isinstance(speed, int | float)
            else tuple(float(s) for s in speed)
        )
        return cls(joints, dirs, speeds, dur, disp, gap, shape, rhythmic)

    def label(self) -> str:
        return " ".join(
            f"{j}{'+' if d > 0 else '-'}" for j, d in zip(self.joints, self.directions, strict=True)
        )

    def push_time(self, speed: float, ramp: float) -> float:
        """Stick time away from zero for this input, given the lead joint's stick fraction."""
        if self.duration is not None:
            return self.duration
        if self.displacement is None:
            raise ValueError(f"input {self.label()} has neither a duration nor a displacement")
        v = speed * VEL_LIMIT[_INDEX[self.joints[0]]]
        if self.shape == "sine":
            return self.displacement * math.pi / (2.0 * v)
        return self.displacement / v + ramp


@dataclass(frozen=True)
class Motion:
    """A named task: the ordered inputs and the start pose. ``draw``, when set, gives the
    variant of the motion for one demonstration (e.g. a wave whose cycle count is drawn)."""

    name: str
    inputs: tuple[Input, ...]
    start: tuple[float, ...] = NEUTRAL
    draw: Callable[[np.random.Generator], Motion] | None = field(
        default=None, compare=False, repr=False
    )

    def realise(self, rng: np.random.Generator) -> Motion:
        return self.draw(rng) if self.draw is not None else self

    def nominal_positions(self) -> np.ndarray:
        """The pose after each input, as intended (len(inputs) + 1, 7)."""
        q = np.array(self.start, dtype=float)
        out = [q.copy()]
        for inp in self.inputs:
            lead = inp.speeds[0] * VEL_LIMIT[_INDEX[inp.joints[0]]]
            t = inp.push_time(inp.speeds[0], RAMP_NOMINAL)
            for j, d, s in zip(inp.joints, inp.directions, inp.speeds, strict=True):
                k = _INDEX[j]
                if inp.displacement is not None:
                    q[k] += d * inp.displacement * s * VEL_LIMIT[k] / lead
                else:
                    mean = 2 / math.pi if inp.shape == "sine" else max(0.0, 1 - RAMP_NOMINAL / t)
                    q[k] += d * s * VEL_LIMIT[k] * t * mean
            out.append(q.copy())
        return np.array(out)


def reach_and_place() -> Motion:
    """Lift, swing out, reach (s1+e1), pitch the hand, grasp pause, lift (s1+e1), swing
    across, lower, turn the wrist, retreat: 9 inputs, four of them on two joints."""
    i = Input.of
    return Motion(
        "reach_and_place",
        (
            i("s1-", 0.5, disp=0.35, gap=0.0),
            i("s0+", 0.5, disp=0.5),
            i("s1+ e1-", 0.4, disp=0.4),
            i("w1+", 0.25, disp=0.3, gap=0.3),
            i("s1- e1+", 0.4, disp=0.35, gap=0.8),
            i("s0-", 0.5, disp=0.8),
            i("s1+", 0.4, disp=0.35),
            i("w2+", 0.3, disp=0.6, gap=0.3),
            i("s1- w1-", (0.4, 0.15), disp=0.3, gap=0.8),
        ),
    )


_WAVE = {"w0": (0.5, 0.3), "e0": (0.4, 0.5)}  # joint: (half-cycle amplitude rad, stick)


def wave(cycles: int | None = 3, *, joint: str = "w0") -> Motion:
    """Raise the arm (s1-, then e1+), wave ``cycles`` times on ``joint`` (w0 or e0; each
    half-cycle an input reversing the previous one), lower (e1-, then s1+).

    ``cycles=None`` draws 2-4 cycles per demonstration (its nominal inputs have 3;
    ``gold(..., seed=s)`` draws its count from ``s``).
    """
    if joint not in _WAVE:
        raise ValueError("the wave is on w0 or e0")
    if cycles is None:
        base = wave(3, joint=joint)
        return Motion(
            "wave",
            base.inputs,
            base.start,
            draw=lambda rng: wave(int(rng.integers(2, 5)), joint=joint),
        )
    if cycles < 1:
        raise ValueError("at least one cycle")
    amp, speed = _WAVE[joint]
    half = [
        Input.of(
            f"{joint}{'+' if k % 2 == 0 else '-'}",
            speed,
            disp=amp,
            gap=0.35 if k == 0 else 0.0,
            shape="sine",
            rhythmic=True,
        )
        for k in range(2 * cycles)
    ]
    i = Input.of
    return Motion(
        "wave",
        (
            i("s1-", 0.6, disp=0.7, gap=0.0),
            i("e1+", 0.5, disp=0.6),
            *half,
            i("e1-", 0.5, disp=0.6, gap=0.5),
            i("s1+", 0.6, disp=0.7),
        ),
    )


def circle(
    cycles: int = 2,
    *,
    joints: tuple[str, str] = ("s0", "s1"),
    radius: float = 0.2,
    speed: float = 0.4,
) -> Motion:
    """Approach (two inputs on other joints), trace ``cycles`` circles with two joints a
    quarter-cycle apart, retreat. The circle is 4*cycles half-sine inputs alternating
    between the two joints; each starts a quarter period after the previous one started,
    so consecutive inputs overlap by a quarter period by design."""
    a, b = joints
    if a == b or a not in _INDEX or b not in _INDEX or cycles < 1:
        raise ValueError("two different joints and at least one cycle")
    v = speed * min(VEL_LIMIT[_INDEX[a]], VEL_LIMIT[_INDEX[b]])
    half_period = 2 * radius * math.pi / (2 * v)  # push time of one half-sine of 2*radius
    quarter = half_period / 2
    speeds = {j: v / VEL_LIMIT[_INDEX[j]] for j in joints}
    ring = []
    for k in range(4 * cycles):
        j = a if k % 2 == 0 else b
        sign = "+" if (k // 2) % 2 == 0 else "-"
        ring.append(
            Input.of(
                f"{j}{sign}",
                speeds[j],
                disp=2 * radius,
                gap=0.4 if k == 0 else -quarter,
                shape="sine",
                rhythmic=True,
            )
        )
    lift = "s1-" if "s1" not in joints else "e1+"
    hand = "w1-" if "w1" not in joints else "w2+"
    back = {"s1-": "s1+", "e1+": "e1-", "w1-": "w1+", "w2+": "w2-"}
    i = Input.of
    return Motion(
        "circle",
        (
            i(lift, 0.5, disp=0.35, gap=0.0),
            i(hand, 0.25, disp=0.3, gap=0.3),
            *ring,
            i(back[hand], 0.25, disp=0.3, gap=0.5),
            i(back[lift], 0.5, disp=0.35, gap=0.3),
        ),
    )


def random_motion(seed: int = 0, n_inputs: int | None = None) -> Motion:
    """A random task: 5-10 inputs (or ``n_inputs``), about 30 % on two joints, directions
    chosen so that the intended path stays 0.15 rad inside the limits, occasional designed
    overlaps. Deterministic in ``seed``."""
    rng = np.random.default_rng([int(seed), 0x5EED])
    n = int(rng.integers(5, 11)) if n_inputs is None else int(n_inputs)
    q = np.array(NEUTRAL)
    margin = 0.15
    inputs: list[Input] = []
    prev: Input | None = None
    prev_t = 0.0
    for _ in range(n):
        k = 2 if rng.random() < 0.3 else 1
        idx = [int(x) for x in rng.choice(7, size=k, replace=False)]
        dirs, speeds, rooms = [], [], []
        for j in idx:
            up, dn = UPPER[j] - margin - q[j], q[j] - (LOWER[j] + margin)
            d = 1 if rng.random() < max(up, 0.0) / max(up + dn, 1e-9) else -1
            dirs.append(d)
            rooms.append(up if d > 0 else dn)
            speeds.append(float(rng.uniform(0.25, 0.7) if j < 4 else rng.uniform(0.15, 0.45)))
        rate = [
            s * VEL_LIMIT[j] / (speeds[0] * VEL_LIMIT[idx[0]])
            for j, s in zip(idx, speeds, strict=True)
        ]
        disp = float(rng.uniform(0.15, 0.6))
        for room, r in zip(rooms, rate, strict=True):
            disp = min(disp, 0.8 * max(room, 0.0) / r)
        disp = max(disp, 0.05)
        gap = float(rng.uniform(0.15, 0.8))
        cand = Input(tuple(JOINTS[j] for j in idx), tuple(dirs), tuple(speeds), None, disp, gap)
        t = cand.push_time(speeds[0], RAMP_NOMINAL)
        if prev is not None and not set(prev.joints) & set(cand.joints) and rng.random() < 0.15:
            gap = -float(rng.uniform(0.15, 0.4)) * min(prev_t, t)
            cand = Input(cand.joints, cand.directions, cand.speeds, None, disp, gap)
        if not inputs:
            cand = Input(cand.joints, cand.directions, cand.speeds, None, disp, 0.0)
        for j, d, r in zip(idx, dirs, rate, strict=True):
            q[j] += d * disp * r
        inputs.append(cand)
        prev, prev_t = cand, t
    return Motion(f"random-{seed}", tuple(inputs))


MOTIONS: dict[str, Callable[..., Motion]] = {
    "reach_and_place": reach_and_place,
    "wave": wave,
    "circle": circle,
    "random": random_motion,
}


# --------------------------------------------------------------------------------------------
# Demonstrations and their truth
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Span:
    """One stick push as executed: the stick left zero at ``start`` and was back at zero at
    ``end`` (s, from the recording's start) for ``joints`` with ``directions``. ``kind`` is
    "input", "resume" (the rest of an input after a pause inside it) or "correction" (the
    short reverse push after an overshoot); ``input`` is the motion input it serves."""

    start: float
    end: float
    joints: tuple[str, ...]
    directions: tuple[int, ...]
    kind: str = "input"
    input: int = -1


@dataclass(frozen=True, eq=False)
class Demo:
    """One recorded demonstration of the left arm at 100 Hz.

    ``positions`` is what the recorder saw (noise, encoder grid); ``clean_positions`` and
    ``velocities`` are the noise-free response (``clean_positions[k+1] = clean_positions[k]
    + velocities[k] * DT``); ``command`` is the stick (-1..1) per joint. ``spans`` is the
    truth, sorted by start. ``expert`` is the expert's number in a cohort (-1: the gold),
    ``seed`` the expert's seed, ``index`` the demonstration's number for that expert.
    """

    times: np.ndarray
    positions: np.ndarray
    spans: tuple[Span, ...]
    motion: str
    expert: int
    seed: int
    index: int = 0
    skill: float = 1.0
    clean_positions: np.ndarray | None = None
    velocities: np.ndarray | None = None
    command: np.ndarray | None = None
    noise: float = 0.0

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0])

    def boundaries(self, min_gap: float = 0.2) -> np.ndarray:
        return truth_boundaries(self.spans, min_gap)


def truth_boundaries(spans: Sequence[Span], min_gap: float = 0.2) -> np.ndarray:
    """Sorted times where the set of active (joint, direction) commands changes.

    The first push and the final release count. A change that cancels out at one instant
    (a push ending as the same joint-direction starts again) is no change. Changes closer
    than ``min_gap`` to their neighbour are chained into one group, reported as its mean.
    """
    events: dict[float, dict[tuple[str, int], int]] = {}
    for s in spans:
        for j, d in zip(s.joints, s.directions, strict=True):
            for t, inc in ((round(s.start, 9), 1), (round(s.end, 9), -1)):
                slot = events.setdefault(t, {})
                slot[(j, d)] = slot.get((j, d), 0) + inc
    count: dict[tuple[str, int], int] = {}
    changes = []
    for t in sorted(events):
        before = {k for k, c in count.items() if c > 0}
        for k, inc in events[t].items():
            count[k] = count.get(k, 0) + inc
        if {k for k, c in count.items() if c > 0} != before:
            changes.append(t)
    if not changes:
        return np.zeros(0)
    groups = [[changes[0]]]
    for t in changes[1:]:
        if t - groups[-1][-1] < min_gap:
            groups[-1].append(t)
        else:
            groups.append([t])
    return np.array([float(np.mean(g)) for g in groups])


def command_spans(command: np.ndarray, dt: float = DT) -> list[tuple[str, float, float, int]]:
    """Per joint, the runs of constant nonzero stick sign in a (n, 7) stick array, as
    (joint, start, end, direction); a direct reading of the command, to check the truth."""
    out: list[tuple[str, float, float, int]] = []
    for k, name in enumerate(JOINTS):
        sign = np.sign(command[:, k]).astype(int)
        edges = np.flatnonzero(np.diff(np.concatenate(([0], sign, [0]))) != 0)
        for a, b in itertools.pairwise(edges):
            if sign[a] != 0:
                out.append((name, round(float(a) * dt, 9), round(float(b) * dt, 9), int(sign[a])))
    return out


# --------------------------------------------------------------------------------------------
# The simulated expert
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ExpertParams:
    """The skill-dependent knobs of the expert (u = 1 - skill)."""

    duration_sigma: float  # log-normal spread of each push's duration
    gap_sigma: float  # log-normal spread of each hold between pushes
    reaction_sd: float  # s, Gaussian jitter of each push's start
    speed_sigma: float  # log-normal spread of each push's stick fraction
    wobble_max: float  # the stick wobble amplitude is drawn in [0.10, wobble_max]
    p_hesitate: float  # per input: a pause inside it or before it
    hesitation: tuple[float, float]  # s, pause length range
    p_correct: float  # per input: overshoot, then a short reverse push
    overshoot: tuple[float, float]  # fraction of the push time overshot
    p_overlap: float  # per input: start before the previous (other joints) ends
    tempo_sigma: float  # log-normal spread of the whole demonstration's tempo

    @classmethod
    def for_skill(cls, skill: float) -> ExpertParams:
        if not 0.0 < skill <= 1.0:
            raise ValueError("skill lies in (0, 1]")
        u = 1.0 - skill
        return cls(
            duration_sigma=0.04 + 0.22 * u,
            gap_sigma=0.08 + 0.30 * u,
            reaction_sd=0.02 + 0.10 * u,
            speed_sigma=0.05 + 0.15 * u,
            wobble_max=0.12 + 0.18 * u,
            p_hesitate=0.03 + 0.37 * u,
            hesitation=(0.2, 0.45 + 0.5 * u),
            p_correct=0.03 + 0.32 * u,
            overshoot=(0.10, 0.20 + 0.25 * u),
            p_overlap=0.10 + 0.20 * skill,
            tempo_sigma=0.03 + 0.07 * u,
        )


@dataclass
class _Push:
    """A planned stick push (internal): sample indices [a, b) and how the stick moves."""

    a: int
    b: int
    joints: tuple[str, ...]
    dirs: tuple[int, ...]
    speeds: tuple[float, ...]
    shape: str
    ramp: float
    wobble: float
    kind: str
    input: int


class _NoDraws:
    """The generator of the gold demonstration: it must draw nothing, so any draw fails."""

    def __getattr__(self, name: str) -> object:
        raise AssertionError(f"the gold demonstration drew a random number ({name})")


def _lognormal(rng: np.random.Generator | None, sigma: float) -> float:
    return 1.0 if rng is None else float(np.exp(rng.normal(0.0, sigma)))


def _plan(
    motion: Motion, rng: np.random.Generator | None, skill: float, traits: dict[str, float]
) -> tuple[list[_Push], int]:
    """The pushes the expert makes (rng None: the gold) and the recording length."""
    p = ExpertParams.for_skill(skill)
    gold = rng is None
    tempo = traits["tempo"] * _lognormal(rng, p.tempo_sigma)
    if rng is None:  # the gold: every draw below sits behind `not gold`
        rng = cast(np.random.Generator, _NoDraws())

    def grid(t: float) -> int:
        return int(round(t / DT))

    def uniform(lo: float, hi: float) -> float:
        return float(rng.uniform(lo, hi))

    pushes: list[_Push] = []
    t_end = LEAD_IN_GOLD if gold else traits["reaction"] + uniform(0.2, 0.6)
    prev_joints: set[str] = set()
    prev_time = 0.0
    prev_corrected = False
    rhythm_speed: float | None = None
    f = 1.0
    for i, inp in enumerate(motion.inputs):
        if gold:
            speeds, ramp, wobble = inp.speeds, RAMP_NOMINAL, 0.0
        else:
            # An oscillation keeps one stick amplitude: its speed is drawn once per run.
            if not (inp.rhythmic and rhythm_speed is not None):
                f = traits["speed"] * _lognormal(rng, p.speed_sigma)
            rhythm_speed = f if inp.rhythmic else None
            speeds = tuple(min(1.0, max(0.05, s * f)) for s in inp.speeds)
            ramp = min(0.3, max(0.06, rng.normal(traits["ramp"], 0.03)))
            wobble = uniform(0.10, p.wobble_max)
        push = inp.push_time(speeds[0], ramp)
        if inp.duration is not None:
            push *= tempo
        if not gold:
            push *= _lognormal(rng, p.duration_sigma * (0.5 if inp.rhythmic else 1.0))
        push = max(push, MIN_SPAN)
        # When does the stick leave zero?
        shares = bool(prev_joints & set(inp.joints))
        if i == 0:
            gap = 0.0
        elif inp.gap >= 0:
            gap = inp.gap * tempo
            if not gold:
                gap = gap * _lognormal(rng, p.gap_sigma) + rng.normal(0.0, p.reaction_sd)
                if inp.gap > 0:
                    gap = max(gap, 0.08 if shares else 0.03)
                if not shares and not prev_corrected and rng.random() < p.p_overlap:
                    gap = -uniform(0.1, 0.4) * min(prev_time, push)
        else:
            gap = inp.gap * tempo
            if not gold:
                gap = gap * _lognormal(rng, p.duration_sigma) + rng.normal(0, p.reaction_sd / 2)
        hesitate_inside = False
        if not gold and rng.random() < p.p_hesitate * (0.5 if inp.rhythmic else 1.0):
            if not inp.rhythmic and push >= 0.4 and rng.random() < 0.5:
                hesitate_inside = True
            else:
                gap = max(gap, 0.0) + uniform(*p.hesitation)
        start = t_end + gap
        corrected = not gold and not inp.rhythmic and rng.random() < p.p_correct
        over = uniform(*p.overshoot) if corrected else 0.0
        total = push * (1.0 + over)

        def add(
            a: float,
            b: float,
            kind: str,
            joints=inp.joints,
            dirs=inp.directions,
            spd=speeds,
            rmp=ramp,
            wob=wobble,
            shape=inp.shape,
            index=i,
        ) -> None:
            pushes.append(
                _Push(
                    grid(a),
                    max(grid(b), grid(a) + grid(MIN_SPAN)),
                    joints,
                    dirs,
                    spd,
                    shape,
                    rmp,
                    wob,
                    kind,
                    index,
                )
            )

        if hesitate_inside:
            cut = uniform(0.3, 0.7) * push
            pause = uniform(*p.hesitation)
            add(start, start + cut, "input")
            rest = start + cut + pause
            add(rest, rest + total - cut + 0.5 * ramp, "resume")
            end = rest + total - cut + 0.5 * ramp
        else:
            add(start, start + total, "input")
            end = start + total
        if corrected:
            k = 0 if len(inp.joints) == 1 else int(rng.integers(len(inp.joints)))
            c_speed = speeds[k] * uniform(0.35, 0.6)
            c_ramp = 0.06
            c_push = max(MIN_SPAN + 0.04, over * push * speeds[k] / c_speed + c_ramp)
            c_start = end + uniform(0.12, 0.35) + abs(rng.normal(0.0, p.reaction_sd))
            add(
                c_start,
                c_start + c_push,
                "correction",
                (inp.joints[k],),
                (-inp.directions[k],),
                (c_speed,),
                c_ramp,
                wobble / 2,
                "ramp",
            )
            end = c_start + c_push
        t_end = end
        prev_joints, prev_time, prev_corrected = set(inp.joints), push, corrected
    _resolve(pushes)
    tail = TAIL_GOLD if gold else uniform(0.7, 1.3)
    n = max(q.b for q in pushes) + grid(tail) + 1
    return pushes, n


def _resolve(pushes: list[_Push]) -> None:
    """Make the pushes physically one stick: on each joint, one push at a time. A push that
    starts while the joint is still pushed in the other direction cuts the earlier one short
    (the expert reverses); in the same direction it waits for the stick to rest."""
    min_len, min_zero = int(round(MIN_SPAN / DT)), int(round(MIN_ZERO / DT))
    for _ in range(10_000):
        pushes.sort(key=lambda q: (q.a, q.b))
        conflict = False
        last: dict[str, _Push] = {}
        for cur in pushes:
            for j, d in zip(cur.joints, cur.dirs, strict=True):
                old = last.get(j)
                if old is None:
                    continue
                same = old.dirs[old.joints.index(j)] == d
                if cur.a >= old.b + (min_zero if same else 0):
                    continue
                conflict = True
                if same or cur.a < old.a + min_len:
                    shift = (old.b + min_zero if same else old.a + min_len) - cur.a
                    cur.a += shift
                    cur.b += shift
                if not same:
                    old.b = min(old.b, cur.a)
                break
            if conflict:
                break
            for j in cur.joints:
                last[j] = cur
        if not conflict:
            return
    raise RuntimeError("could not schedule the pushes")


def _envelope(n: int, shape: str, ramp: float) -> np.ndarray:
    """Stick magnitude profile over n samples, strictly positive, peak 1."""
    tau = (np.arange(n) + 0.5) * DT
    length = n * DT
    if shape == "sine":
        return np.sin(np.pi * tau / length)
    r = min(ramp, length / 3)
    env = np.ones(n)
    up, down = tau < r, tau > length - r
    env[up] = 0.5 * (1 - np.cos(np.pi * tau[up] / r))
    env[down] = 0.5 * (1 - np.cos(np.pi * (length - tau[down]) / r))
    return env


def _render(pushes: Sequence[_Push], n: int, rng: np.random.Generator | None) -> np.ndarray:
    stick = np.zeros((n, 7))
    for q in pushes:
        env = _envelope(q.b - q.a, q.shape, q.ramp)
        tau = (np.arange(q.b - q.a) + 0.5) * DT
        for j, d, s in zip(q.joints, q.dirs, q.speeds, strict=True):
            k = _INDEX[j]
            wob = np.zeros_like(tau)
            if rng is not None and q.wobble > 0:
                c = rng.uniform(0.3, 1.0, 3)
                c /= c.sum()
                f = rng.uniform(0.4, 2.5, 3)
                ph = rng.uniform(0, 2 * np.pi, 3)
                wob = q.wobble * (
                    c[:, None] * np.sin(2 * np.pi * f[:, None] * tau + ph[:, None])
                ).sum(axis=0)
            if np.any(stick[q.a : q.b, k] != 0):
                raise RuntimeError("two pushes on one joint at once")
            stick[q.a : q.b, k] = d * np.clip(s * env * (1 + wob), 1e-6, 1.0)
    return stick


def _brake(dist: np.ndarray, accel: np.ndarray) -> np.ndarray:
    """Largest speed toward a limit ``dist`` away from which the joint can still stop on or
    before it, braking at ``accel`` in DT steps (exact for the discrete integration)."""
    return np.maximum(0.0, (np.sqrt(8.0 * accel * np.maximum(dist, 0.0)) - accel * DT) / 2.0)


def respond(
    command: np.ndarray,
    start: Sequence[float] | np.ndarray = NEUTRAL,
    *,
    tau: Sequence[float] | np.ndarray = TAU,
    accel: Sequence[float] | np.ndarray = ACCEL_LIMIT,
) -> tuple[np.ndarray, np.ndarray]:
    """The arm's noise-free answer to a (n, 7) stick array (-1..1).

    Per joint: commanded velocity = stick * velocity limit; a first-order lag with time
    constant ``tau`` (exact discretisation); an acceleration limit (rate limit of
    ``accel * DT`` per step) and the velocity limit; integration at DT; a joint brakes to a
    stop at its position limit. Returns (positions (n, 7), velocities (n, 7)) with
    ``positions[k + 1] = positions[k] + velocities[k] * DT``.
    """
    cmd = np.asarray(command, dtype=float)
    u = cmd * VEL_LIMIT
    alpha = 1.0 - np.exp(-DT / np.asarray(tau, dtype=float))
    acc = np.asarray(accel, dtype=float)
    dv = acc * DT
    q = np.clip(np.array(start, dtype=float), LOWER, UPPER)
    y = np.zeros(7)
    v = np.zeros(7)
    qs = np.empty_like(u)
    vs = np.empty_like(u)
    for k in range(len(u)):
        qs[k] = q
        y = y + alpha * (u[k] - y)
        target = np.clip(y, -_brake(q - LOWER, acc), _brake(UPPER - q, acc))
        v = np.clip(np.clip(target, v - dv, v + dv), -VEL_LIMIT, VEL_LIMIT)
        vs[k] = v
        q = np.clip(q + v * DT, LOWER, UPPER)
    return qs, vs


def _traits(seed: int, skill: float) -> dict[str, float]:
    """The expert's own habits, fixed across their demonstrations."""
    rng = np.random.default_rng([int(seed), 1])
    u = 1.0 - skill
    return {
        "tempo": float(np.exp(rng.normal(0.0, 0.08))),
        "speed": float(np.exp(rng.normal(0.0, 0.08))),
        "reaction": 0.10 + 0.15 * u + float(rng.uniform(0.0, 0.05)),
        "ramp": float(rng.uniform(0.10, 0.20)),
    }


def _resolve_motion(motion: str | Motion) -> Motion:
    if isinstance(motion, Motion):
        return motion
    if motion not in MOTIONS:
        raise KeyError(f"unknown motion {motion!r}; known: {sorted(MOTIONS)}")
    return MOTIONS[motion]()


def _demo(
    m: Motion,
    rng: np.random.Generator | None,
    skill: float,
    traits: dict[str, float],
    *,
    expert: int,
    seed: int,
    index: int,
    noise: float | None,
) -> Demo:
    pushes, n = _plan(m, rng, skill, traits)
    stick = _render(pushes, n, rng)
    start = np.array(m.start, dtype=float)
    if rng is not None:
        start = np.clip(start + rng.normal(0.0, 0.02, 7), LOWER + 0.05, UPPER - 0.05)
    clean, vel = respond(stick, start)
    sd = (0.0 if rng is None else float(rng.uniform(0.0005, 0.002))) if noise is None else noise
    pos = clean + (rng.normal(0.0, sd, clean.shape) if sd > 0 and rng is not None else 0.0)
    pos = np.round(pos / ENCODER_STEP) * ENCODER_STEP
    pos = np.clip(
        pos,
        np.ceil(LOWER / ENCODER_STEP) * ENCODER_STEP,
        np.floor(UPPER / ENCODER_STEP) * ENCODER_STEP,
    )
    spans = tuple(
        Span(q.a / RATE, q.b / RATE, q.joints, q.dirs, q.kind, q.input)
        for q in sorted(pushes, key=lambda q: (q.a, q.b))
    )
    return Demo(
        np.arange(n) / RATE, pos, spans, m.name, expert, seed, index, skill, clean, vel, stick, sd
    )


def simulate(
    motion: str | Motion,
    *,
    skill: float,
    seed: int,
    n_demos: int = 4,
    expert: int = 0,
    noise: float | None = None,
) -> list[Demo]:
    """``n_demos`` demonstrations of ``motion`` by the expert (``skill``, ``seed``).

    Deterministic in the arguments; demonstration i does not depend on ``n_demos``.
    ``noise`` is the sensor noise sd in rad (default: drawn per demonstration in
    0.0005-0.002; 0 disables it; the encoder grid always applies)."""
    ExpertParams.for_skill(skill)
    m = _resolve_motion(motion)
    traits = _traits(seed, skill)
    out = []
    for i in range(n_demos):
        rng = np.random.default_rng([int(seed), 2, i])
        out.append(
            _demo(
                m.realise(rng), rng, skill, traits, expert=expert, seed=seed, index=i, noise=noise
            )
        )
    return out


def cohort_skills(n_experts: int = 9) -> np.ndarray:
    """The cohort's skills: evenly spread over 0.3-0.95."""
    return np.linspace(0.3, 0.95, n_experts) if n_experts > 1 else np.array([0.95])


def cohort(
    motion: str | Motion, *, n_experts: int = 9, n_demos: int = 4, seed: int = 0
) -> list[list[Demo]]:
    """Demonstrations by ``n_experts`` experts with skills spread over 0.3-0.95, each with
    its own seed derived from ``seed``."""
    out = []
    for e, skill in enumerate(cohort_skills(n_experts)):
        s = int(np.random.SeedSequence([int(seed), e]).generate_state(1)[0])
        out.append(simulate(motion, skill=float(skill), seed=s, n_demos=n_demos, expert=e))
    return out


def gold(motion: str | Motion, *, seed: int = 0) -> Demo:
    """The intended demonstration: skill 1 with nominal speeds and timings, no wobble,
    hesitation, correction or spontaneous overlap, the exact start pose, no sensor noise
    (positions still on the encoder grid). ``seed`` only picks the variant of a motion whose
    variants are drawn (e.g. ``wave(cycles=None)``)."""
    m = _resolve_motion(motion).realise(np.random.default_rng([int(seed)]))
    traits = {"tempo": 1.0, "speed": 1.0, "reaction": 0.0, "ramp": RAMP_NOMINAL}
    return _demo(m, None, 1.0, traits, expert=-1, seed=seed, index=0, noise=0.0)
