"""Simulated experts: seeded, realistic gamepad demonstrations of any control script.

A person who knows a motion still does not reproduce a control script exactly. This module
plays a :class:`~baxter_tutor.robot.control_script.ControlScript` the way a person with a given
``skill`` (0 = clumsy, 1 = machine-like) would on the SDK gamepad, and records the result the
way the Baxter SDK's ``joint_recorder`` does. Every control input the simulated person really
made is returned with its true start and end, so change-point detection can be scored against
the truth (``docs/experts.md``).

The behaviour model, per scripted input (all numbers scale with ``1 - skill``):

* a reaction pause before it (gamma distributed, longer for low skill), on top of a part of
  the script's own ``wait``;
* sometimes a wrong joint nudged first (short, ``kind="nudge"``), then a pause;
* the stick is not pushed fully: each joint's rate is the scripted rate times a gain (a
  per-expert habit plus per-input variation), and the person holds it until the target seems
  reached, so the held time varies (the learned motion must average it);
* sometimes an overshoot (held too long) followed by a short correction in the opposite
  direction (``kind="correction"``);
* a 40 ms velocity ramp at the start and end of every input (the arm's controller);
* Gaussian sensor noise on the recorded angles (Baxter's encoders are good: 0.4 mrad);
* the SDK recorder's quirks: the first time is 0.4 to 3.6 s, the first two rows are 0.1 ms
  apart, times carry a little scheduling jitter.

Motion is integrated at 100 Hz with :func:`baxter_tutor.robot.teleop.jog_step`, the same rule the
gamepad uses, so no joint limit is ever passed. A demonstration that would bring the arm into
contact (checked with an optional ``collision_check``) is re-drawn with the next attempt seed.

This is domain core: no PyBullet import; the CLI hands :func:`write_bundle` a collision check.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, Literal

import numpy as np

from baxter_tutor import data
from baxter_tutor.common.errors import BaxterTutorError
from baxter_tutor.robot.control_script import ControlInput, ControlScript, Wait
from baxter_tutor.robot.joints import (
    CONTROL_HZ,
    LOWER,
    SHORT_NAMES,
    TASK_JOINTS,
    UPPER,
    VELOCITY,
    Side,
    frames,
    joint_names,
)
from baxter_tutor.robot.teleop import jog_step
from baxter_tutor.robot.trajectory import Trajectory

InputKind = Literal["intended", "nudge", "correction", "extra"]

#: Version of the truth JSON written by :func:`write_bundle`.
TRUTH_SCHEMA = 1
#: Boundaries closer than this (s) count as one (:func:`true_boundaries`).
MERGE_BOUNDARIES = 0.05
#: Shortest real control input (s) the simulated person makes.
MIN_INPUT = 0.15
#: Shortest pause (s) between two real control inputs, so every boundary is well defined.
MIN_GAP = 0.25
#: Velocity ramp (s) at the start and end of every input.
RAMP = 0.04
#: Standard deviation (rad) of the recorded angles' sensor noise.
SENSOR_NOISE = 0.0004
#: Angles are recorded to this many decimals (1 µrad, far below the noise), which keeps files small.
DECIMALS = 6
#: Skill of the bundled default expert.
DEFAULT_SKILL = 0.8
#: How many times a demonstration is re-drawn when it would collide.
MAX_ATTEMPTS = 25


@dataclass(frozen=True)
class TrueInput:
    """One control input the simulated person really made.

    ``start`` and ``end`` are trajectory times (s) at which the stick was pushed and released;
    ``rates`` the signed commanded rates (rad/s) of the moved ``joints`` (short names);
    ``kind`` says why it happened; ``intended_index`` indexes ``script.inputs`` (None for
    nothing, never the case today: a nudge and a correction name the input they belong to).
    """

    start: float
    end: float
    joints: tuple[str, ...]
    rates: dict[str, float]
    kind: InputKind
    intended_index: int | None

    @property
    def duration(self) -> float:
        return self.end - self.start

    def to_json(self) -> dict[str, Any]:
        return {
            "start": round(self.start, 6),
            "end": round(self.end, 6),
            "joints": list(self.joints),
            "rates": {k: round(v, 6) for k, v in self.rates.items()},
            "kind": self.kind,
            "intended_index": self.intended_index,
        }

    @classmethod
    def from_json(cls, obj: dict[str, Any]) -> TrueInput:
        return cls(
            start=float(obj["start"]),
            end=float(obj["end"]),
            joints=tuple(obj["joints"]),
            rates={str(k): float(v) for k, v in obj["rates"].items()},
            kind=obj["kind"],
            intended_index=None if obj["intended_index"] is None else int(obj["intended_index"]),
        )


@dataclass(frozen=True)
class Demonstration:
    """One simulated recording and the truth about it.

    ``trajectory``: the arm's 7 joints (full names) and its gripper, SDK-like times.
    ``inputs``: every real control input in time order.
    """

    trajectory: Trajectory
    inputs: tuple[TrueInput, ...]
    skill: float
    seed: int
    attempt: int = 0

    def boundaries(self, merge: float = MERGE_BOUNDARIES) -> np.ndarray:
        """:func:`true_boundaries` of this demonstration, shape ``(n_boundaries,)``."""
        return true_boundaries(self, merge=merge)

    def truth_json(self) -> dict[str, Any]:
        return {
            "skill": self.skill,
            "seed": self.seed,
            "attempt": self.attempt,
            "start": self.trajectory.start,
            "end": self.trajectory.end,
            "inputs": [i.to_json() for i in self.inputs],
            "boundaries": [round(float(b), 6) for b in self.boundaries()],
        }


@dataclass(frozen=True)
class ExpertRecord:
    """One simulated expert: an id, a skill, a seed and their demonstrations."""

    expert_id: str
    skill: float
    seed: int
    demos: tuple[Demonstration, ...] = field(default_factory=tuple)

    @property
    def trajectories(self) -> list[Trajectory]:
        return [d.trajectory for d in self.demos]


def true_boundaries(
    demo: Demonstration | Sequence[TrueInput], *, merge: float = MERGE_BOUNDARIES
) -> np.ndarray:
    """The true change points of a demonstration, shape ``(n,)``, sorted (s).

    Rule: the start and the end of every real control input (intended, nudge or correction)
    is a boundary; the sorted list is made unique by merging boundaries closer than ``merge``
    seconds into their mean. With :data:`MIN_GAP` between inputs no merge happens in the data
    we generate; the rule exists for hand-made truth files.
    """
    inputs = demo.inputs if isinstance(demo, Demonstration) else demo
    times = np.sort(np.array([t for i in inputs for t in (i.start, i.end)], dtype=float))
    if times.size == 0:
        return times
    groups: list[list[float]] = [[float(times[0])]]
    for t in times[1:]:
        if t - groups[-1][-1] < merge:
            groups[-1].append(float(t))
        else:
            groups.append([float(t)])
    return np.array([float(np.mean(g)) for g in groups])


# ------------------------------------------------------------------------------ geometry
#: Clearance (m) the fast geometric guard demands; the PyBullet check's margin is 0.01 m.
GUARD_CLEARANCE = 0.025
# Obstacles, from urdf/baxter.urdf (base frame): head spheres, torso boxes, pedestal column.
_HEAD_SPHERES = np.array([[0.04, 0.04, 0.75], [0.04, -0.04, 0.75]])
_HEAD_RADIUS = 0.22
_TORSO_BOXES = (
    (np.array([-0.20, -0.16, -0.03]), np.array([0.12, 0.16, 0.47])),
    (np.array([-0.29, -0.13, -0.02]), np.array([-0.15, 0.13, 0.38])),
)
_PEDESTAL = (0.16, -0.84, 0.0)  # radius, z range


def _steps(arm: Side) -> np.ndarray:
    """The chain's fixed step transforms, shape ``(9, 4, 4)``, recovered from
    :func:`baxter_tutor.robot.joints.frames` at q = 0 (where every joint rotation is the
    identity)."""
    f0 = frames(arm, np.zeros(7))
    out = np.empty_like(f0)
    out[0] = f0[0]
    for i in range(1, f0.shape[0]):
        out[i] = np.linalg.solve(f0[i - 1], f0[i])
    return out


def _batch_frames(arm: Side, q: np.ndarray) -> np.ndarray:
    """:func:`baxter_tutor.robot.joints.frames` for many poses: ``(n, 7)`` -> ``(n, 9, 4, 4)``."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    n = q.shape[0]
    steps = _steps(arm)
    t = np.broadcast_to(steps[0], (n, 4, 4)).copy()
    out = np.empty((n, steps.shape[0], 4, 4))
    out[:, 0] = t
    for i in range(1, 8):  # the 7 revolute joints
        rz = np.zeros((n, 4, 4))
        c, s = np.cos(q[:, i - 1]), np.sin(q[:, i - 1])
        rz[:, 0, 0], rz[:, 0, 1], rz[:, 1, 0], rz[:, 1, 1] = c, -s, s, c
        rz[:, 2, 2] = rz[:, 3, 3] = 1.0
        t = t @ steps[i] @ rz
        out[:, i] = t
    out[:, 8] = t @ steps[8]
    return out


def approx_clearance(positions: np.ndarray, arm: Side = "left") -> np.ndarray:
    """Conservative distance (m) of the forearm, wrist, hand and fingers to head, torso and
    pedestal, shape ``(n,)`` for positions ``(n, 7)``.

    The moving links are capsules around the chain (radius 6.5 cm; the fingers 5.5 cm, reaching
    14 cm past the hand frame), sampled every 2 cm or so, against the URDF's head spheres,
    torso boxes and pedestal column. It is a fast guard for the simulated experts (a whole
    demonstration in milliseconds, no PyBullet); a test checks that it never misses a contact
    the PyBullet check sees.
    """
    f = _batch_frames(arm, positions)
    pos, zax = f[:, :, :3, 3], f[:, :, :3, 2]
    segs = [
        (pos[:, 5] - 0.09 * zax[:, 5], pos[:, 6], 0.065),  # forearm
        (pos[:, 6], pos[:, 7] - 0.085 * zax[:, 7], 0.065),
        (pos[:, 7] - 0.085 * zax[:, 7], pos[:, 8], 0.065),  # wrist
        (pos[:, 8], pos[:, 8] + 0.14 * zax[:, 8], 0.055),  # hand, gripper, fingers
    ]
    best = np.full(pos.shape[0], np.inf)
    for a, b, r in segs:
        s = np.linspace(0.0, 1.0, 16)[None, :, None]
        pts = a[:, None, :] + s * (b - a)[:, None, :]  # (n, 16, 3)
        d_head = np.linalg.norm(pts[:, :, None, :] - _HEAD_SPHERES[None, None], axis=-1)
        best = np.minimum(best, d_head.min(axis=(1, 2)) - _HEAD_RADIUS - r)
        for lo, hi in _TORSO_BOXES:
            gap = np.maximum(lo - pts, 0.0) + np.maximum(pts - hi, 0.0)
            best = np.minimum(best, np.linalg.norm(gap, axis=-1).min(axis=1) - r)
        rad, z0, z1 = _PEDESTAL
        dr = np.maximum(np.linalg.norm(pts[..., :2], axis=-1) - rad, 0.0)
        dz = np.maximum(z0 - pts[..., 2], 0.0) + np.maximum(pts[..., 2] - z1, 0.0)
        best = np.minimum(best, np.hypot(dr, dz).min(axis=1) - r)
    return best


# ------------------------------------------------------------------------------ the model
@dataclass(frozen=True)
class _Style:
    """An expert's persistent habits (drawn once per expert)."""

    gain: float  # how far they push the stick, on average (1 = as scripted)
    tempo: float  # multiplies the script's own waits
    noise: float  # sensor noise (rad)


def _draw_style(rng: np.random.Generator, skill: float) -> _Style:
    u = 1.0 - skill
    return _Style(
        gain=float(np.clip(rng.normal(1.0 - 0.12 * u, 0.04 + 0.08 * u), 0.6, 1.15)),
        tempo=float(rng.uniform(0.6, 1.0 + 0.6 * u)),
        noise=SENSOR_NOISE,
    )


@dataclass
class _Command:
    start: int  # sample index where the stick is pushed
    n: int  # periods held
    v: np.ndarray  # (7,) commanded rates
    kind: InputKind
    index: int


def _nudge_joint(rng: np.random.Generator, inp: ControlInput) -> str:
    """A wrong joint next to the intended ones in the SDK cycle (a bumper pressed once too often
    or too few), restricted to the task joints."""
    own = set(inp.rates)
    cand = []
    for j in inp.rates:
        k = SHORT_NAMES.index(j)
        for d in (-1, 1, 2):
            c = SHORT_NAMES[(k + d) % 7]
            if c not in own and c in TASK_JOINTS:
                cand.append(c)
    return str(rng.choice(sorted(set(cand)))) if cand else TASK_JOINTS[0]


@dataclass(frozen=True)
class ErrorRates:
    """A simulated expert's error model: what goes wrong per scripted input, at what rate.

    Every rate is ``base + slope * (1 - skill)`` (``(base, slope)`` pairs), so skill 1 is a
    machine-like expert and skill 0 a clumsy one. One set is used for whole-sequence
    demonstrations (:data:`WHOLE_SEQUENCE`) and one for a single subtask shown again on the
    dialogue's request (:data:`REDEMONSTRATION`), as the paper's experts did both.

    - ``wrong_joint``: a short push of a neighbouring joint in the gamepad cycle comes first
      (a bumper pressed once too often or too few), not undone;
    - ``overshoot``: the input is held 12-30 % too long, then corrected in the opposite
      direction at 40-60 % of the rate;
    - ``skip``: the input is left out;
    - ``extra``: an extra input follows it: the same joints pushed again briefly (15-40 % of
      its time, either direction), as when the expert is unsure the input was finished;
    - ``hesitation``: the scale of the reaction pause before each input, 0.1 s +
      Gamma(2, rate) s;
    - ``stick_sd``, ``joint_sd``, ``hold_sd``: relative spread of the stick deflection per
      input and per joint, and of the holding time.

    Skip and extra decisions come from their own random stream, so rates of 0 give exactly
    the demonstrations of a model without them (the bundled files).
    """

    wrong_joint: tuple[float, float] = (0.03, 0.3)
    overshoot: tuple[float, float] = (0.08, 0.4)
    skip: tuple[float, float] = (0.0, 0.0)
    extra: tuple[float, float] = (0.0, 0.0)
    hesitation: tuple[float, float] = (0.06, 0.22)
    stick_sd: tuple[float, float] = (0.03, 0.12)
    joint_sd: tuple[float, float] = (0.02, 0.08)
    hold_sd: tuple[float, float] = (0.02, 0.1)

    def at(self, name: str, skill: float) -> float:
        base, slope = getattr(self, name)
        return float(base + slope * (1.0 - skill))

    def scaled(self, factor: float) -> ErrorRates:
        """The same model with every error probability (wrong joint, overshoot, skip,
        extra) multiplied by ``factor`` (capped at 1); spreads and hesitation unchanged."""
        from dataclasses import replace

        def sc(pair: tuple[float, float]) -> tuple[float, float]:
            return (pair[0] * factor, pair[1] * factor)

        return replace(
            self,
            wrong_joint=sc(self.wrong_joint),
            overshoot=sc(self.overshoot),
            skip=sc(self.skip),
            extra=sc(self.extra),
        )


#: Whole-sequence demonstrations by the paper's practised experts ("at least 40 minutes"
#: of supervised practice): no input left out or added. The bundled demonstrations and the
#: cohort are made with these rates.
WHOLE_SEQUENCE = ErrorRates()
#: Whole-sequence demonstrations by experts "not well acquainted with robotic motions or
#: with the control inputs" (the paper, section 4): they also leave inputs out and add
#: some. Used by the learning sweep. The slopes (0.1 at skill 0) are an assumption.
NAIVE_WHOLE_SEQUENCE = ErrorRates(skip=(0.0, 0.1), extra=(0.0, 0.1))
#: One subtask shown again on request: short, with the attention on one input. Assumption:
#: half the whole-sequence rates of wrong joints, overshoots and extra inputs, never a skip
#: (the expert is showing that one input).
REDEMONSTRATION = ErrorRates(
    wrong_joint=(0.015, 0.15), overshoot=(0.04, 0.2), skip=(0.0, 0.0), extra=(0.0, 0.05)
)


def _plan(
    script: ControlScript,
    rng: np.random.Generator,
    skill: float,
    style: _Style,
    hz: int,
    rates: ErrorRates = WHOLE_SEQUENCE,
    lapses: np.random.Generator | None = None,
    *,
    lead_in: bool = True,
) -> tuple[list[_Command], int, int]:
    """The commands of one demonstration: (commands, lead-in samples, total samples).

    ``lapses``: the random stream of skip and extra decisions, separate from ``rng`` so that
    they never shift the other draws. ``lead_in``: the still second at both ends of a
    recording (False for a re-demonstration, which starts at once).
    """
    cmds: list[_Command] = []
    t = int(round(rng.uniform(0.5, 1.5) * hz)) if lead_in else 0  # still before moving
    lead = t
    pending_wait = 0.0
    n_input = 0
    lapse = lapses if lapses is not None else np.random.default_rng([0x1A95E])
    p_wrong = rates.at("wrong_joint", skill)
    p_over = rates.at("overshoot", skill)
    p_skip = rates.at("skip", skill)
    p_extra = rates.at("extra", skill)
    hes = rates.at("hesitation", skill)

    def periods(seconds: float) -> int:
        return max(int(round(seconds * hz)), 1)

    def pause(extra: float = 0.0) -> int:
        react = 0.1 + rng.gamma(2.0, hes)
        return max(periods(react + extra), int(round(MIN_GAP * hz)))

    first = True
    for step in script.steps:
        if isinstance(step, Wait):
            pending_wait += step.duration
            continue
        inp: ControlInput = step
        skipped = p_skip > 0 and lapse.random() < p_skip
        mark = len(cmds), t
        if not first:
            t += pause(pending_wait * style.tempo * rng.uniform(0.5, 1.0))
        first = False
        pending_wait = 0.0
        # a wrong joint nudged first
        if rng.random() < p_wrong:
            j = _nudge_joint(rng, inp)
            v = np.zeros(7)
            v[SHORT_NAMES.index(j)] = rng.choice([-1.0, 1.0]) * rng.uniform(0.15, 0.35)
            n = periods(rng.uniform(MIN_INPUT, 0.3))
            cmds.append(_Command(t, n, v, "nudge", n_input))
            t += n + pause(0.1)
        # the intended input: partial stick, held until the target seems reached
        common = style.gain * float(np.clip(rng.normal(1.0, rates.at("stick_sd", skill)), 0.6, 1.4))
        gains = {
            j: common * float(np.clip(rng.normal(1.0, rates.at("joint_sd", skill)), 0.7, 1.3))
            for j in inp.rates
        }
        v = np.zeros(7)
        for j, r in inp.rates.items():
            v[SHORT_NAMES.index(j)] = r * gains[j]
        main = max(inp.rates, key=lambda j: abs(inp.rates[j]))
        hold = inp.duration / gains[main] * (1.0 + rng.normal(0.0, rates.at("hold_sd", skill)))
        overshoot = rng.random() < p_over
        extra = hold * rng.uniform(0.12, 0.3) if overshoot else 0.0
        n = periods(max(hold + extra, MIN_INPUT))
        cmds.append(_Command(t, n, v, "intended", n_input))
        t += n
        if overshoot:
            t += pause(0.05)
            back = rng.uniform(0.4, 0.6)
            nc = periods(max(extra * rng.uniform(0.6, 1.0) / back, MIN_INPUT))
            cmds.append(_Command(t, nc, -v * back, "correction", n_input))
            t += nc
        if skipped:  # the same draws were made, so later inputs are unchanged by the skip
            del cmds[mark[0] :]
            t = mark[1]
        elif p_extra > 0 and lapse.random() < p_extra:
            # its pause from the lapse stream too, so the other draws stay where they were
            react = 0.2 + lapse.gamma(2.0, hes)
            t += max(periods(react), int(round(MIN_GAP * hz)))
            sign = lapse.choice([-1.0, 1.0])
            ne = periods(max(hold * lapse.uniform(0.15, 0.4), MIN_INPUT))
            cmds.append(_Command(t, ne, sign * v, "extra", n_input))
            t += ne
        n_input += 1
    t += int(round(rng.uniform(0.5, 1.5) * hz)) if lead_in else periods(0.3)
    return cmds, lead, t


def _velocity_profile(cmds: list[_Command], total: int, hz: int) -> np.ndarray:
    """Commanded velocity per period, shape ``(total, 7)``, with a short ramp at both ends."""
    out = np.zeros((total, 7))
    ramp = max(int(round(RAMP * hz)), 1)
    for c in cmds:
        k = np.arange(c.n)
        f = np.minimum(1.0, np.minimum((k + 1) / ramp, (c.n - k) / ramp))
        out[c.start : c.start + c.n] += f[:, None] * c.v[None, :]
    return out


def _integrate(start: np.ndarray, vel: np.ndarray, hz: int) -> np.ndarray:
    """Angles, shape ``(total + 1, 7)``, integrated with :func:`jog_step`.

    The commands are known in advance, so while no joint limit is touched the result is a
    running sum (``np.cumsum`` adds sequentially, exactly as period-by-period stepping does);
    only when a limit would be reached is the loop over :func:`jog_step` run. A test checks
    the two agree.
    """
    q = np.clip(np.asarray(start, dtype=float), LOWER, UPPER)
    dt = 1.0 / hz
    v = np.clip(vel, -VELOCITY, VELOCITY)
    steps = np.vstack([q[None, :], v * dt])
    fast = np.cumsum(steps, axis=0)
    if np.all(fast >= LOWER) and np.all(fast <= UPPER):
        return fast
    out = np.empty((vel.shape[0] + 1, 7))
    out[0] = q
    for k in range(vel.shape[0]):
        q, _, _ = jog_step(q, vel[k], dt)
        out[k + 1] = q
    return out


def _recorder_times(rng: np.random.Generator, n: int, hz: int) -> np.ndarray:
    """SDK ``joint_recorder`` times, shape ``(n,)``: first 0.4-3.6 s, second 0.1 ms later,
    then the ``hz`` grid with a little scheduling jitter (kept strictly increasing)."""
    t0 = float(np.round(rng.uniform(0.4, 3.6), 6))
    times = np.empty(n)
    times[0] = t0
    if n > 1:
        times[1] = t0 + 1e-4
        k = np.arange(1, n - 1)
        jitter = np.clip(rng.normal(0.0, 2e-4, n - 2), -1e-3, 1e-3)
        times[2:] = times[1] + k / hz + jitter
    return np.round(times, 6)


def _first_collision(
    positions: np.ndarray, check: Callable[[np.ndarray], str | None], every: int
) -> str | None:
    idx = list(range(0, positions.shape[0], max(1, every)))
    if idx[-1] != positions.shape[0] - 1:
        idx.append(positions.shape[0] - 1)
    for k in idx:
        hit = check(positions[k])
        if hit:
            return f"sample {k}: {hit}"
    return None


def simulate_demonstration(
    script: ControlScript,
    *,
    skill: float = DEFAULT_SKILL,
    seed: int = 0,
    collision_check: Callable[[np.ndarray], str | None] | None = None,
    check_every: int = 1,
    hz: int = CONTROL_HZ,
    rates: ErrorRates = WHOLE_SEQUENCE,
    _style: _Style | None = None,
) -> Demonstration:
    """One demonstration of ``script`` by a simulated person of ``skill`` in [0, 1], with the
    whole-sequence error model ``rates`` (:class:`ErrorRates`).

    Deterministic for a given ``(script, skill, seed)``. ``collision_check(q)`` (e.g.
    ``PyBulletArm.check_collision``) is asked every ``check_every`` samples (and at the last);
    a colliding draw is replaced by the next attempt (``attempt`` in the result), up to
    :data:`MAX_ATTEMPTS`.

    Returns
    -------
    Demonstration
        ``trajectory``: times ``(n,)`` SDK-like, positions ``(n, 7)`` of ``script.arm``,
        gripper 100; ``inputs``: the true control inputs.
    """
    if not 0.0 <= float(skill) <= 1.0:
        raise ValueError(f"skill must be in [0, 1], got {skill!r}")
    if not script.inputs:
        raise BaxterTutorError("the control script has no control input to demonstrate")
    skill = float(skill)
    last = ""
    for attempt in range(MAX_ATTEMPTS):
        rng = np.random.default_rng([int(seed), attempt, 0x5EED])
        style = _style if _style is not None else _draw_style(rng, skill)
        lapses = np.random.default_rng([int(seed), attempt, 0x1A95E])
        cmds, _lead, total = _plan(script, rng, skill, style, hz, rates, lapses)
        vel = _velocity_profile(cmds, total, hz)
        clean = _integrate(script.start, vel, hz)
        low = approx_clearance(clean, script.arm)
        if low.min() < GUARD_CLEARANCE:
            k = int(np.argmin(low))
            last = f"sample {k}: within {low[k] * 100:.1f} cm of head or torso"
            continue
        if collision_check is not None:
            hit = _first_collision(clean, collision_check, check_every)
            if hit:
                last = hit
                continue
        times = _recorder_times(rng, clean.shape[0], hz)
        noisy = clean + rng.normal(0.0, style.noise, clean.shape)
        scale = 10.0**DECIMALS  # round, staying inside the limits after rounding
        noisy = np.clip(
            np.round(noisy, DECIMALS),
            np.ceil(LOWER * scale) / scale,
            np.floor(UPPER * scale) / scale,
        )
        traj = Trajectory(
            times=times,
            positions=noisy,
            joint_names=tuple(joint_names(script.arm)),
            grippers={script.arm: np.full(clean.shape[0], 100.0)},
        )
        # Sample k is the pose after k periods, so a command over periods [s, s + n) moves
        # the arm between samples s and s + n.
        inputs = tuple(
            TrueInput(
                start=float(times[c.start]),
                end=float(times[c.start + c.n]),
                joints=tuple(SHORT_NAMES[i] for i in np.flatnonzero(c.v)),
                rates={SHORT_NAMES[i]: float(c.v[i]) for i in np.flatnonzero(c.v)},
                kind=c.kind,
                intended_index=c.index,
            )
            for c in cmds
        )
        return Demonstration(traj, inputs, skill, int(seed), attempt)
    raise BaxterTutorError(
        f"could not simulate a collision-free demonstration in {MAX_ATTEMPTS} attempts "
        f"(last: {last})",
        hint="check that the control script itself is collision free",
    )


def simulate_expert(
    script: ControlScript,
    *,
    n_demos: int = 4,
    skill: float = DEFAULT_SKILL,
    seed: int = 0,
    collision_check: Callable[[np.ndarray], str | None] | None = None,
    check_every: int = 1,
    rates: ErrorRates = WHOLE_SEQUENCE,
) -> list[Demonstration]:
    """``n_demos`` demonstrations by one expert: shared habits (gain, tempo), fresh variation
    per demonstration. Demonstration ``d`` uses seed ``seed * 100 + d``."""
    style = _draw_style(np.random.default_rng([int(seed), 0xE7]), float(skill))
    return [
        simulate_demonstration(
            script,
            skill=skill,
            seed=int(seed) * 100 + d,
            collision_check=collision_check,
            check_every=check_every,
            rates=rates,
            _style=style,
        )
        for d in range(n_demos)
    ]


def habit_gain(seed: int, skill: float) -> float:
    """The habitual stick deflection of the expert :func:`simulate_expert` makes with this
    ``seed`` and ``skill`` (so their re-demonstrations push the stick as their demos did)."""
    return _draw_style(np.random.default_rng([int(seed), 0xE7]), float(skill)).gain


def redemonstration_lines(
    script: ControlScript,
    *,
    skill: float,
    seed: int = 0,
    rates: ErrorRates = REDEMONSTRATION,
    gain: float | None = None,
    hz: int = CONTROL_HZ,
) -> list[str]:
    """A single-subtask re-demonstration of ``script`` (the inputs the expert means, from
    ``script.start``) as the expert of ``skill`` makes it: the control-script lines of what
    they actually pushed (``wait`` pauses and ``joint+rate ... Ns`` inputs), with the error
    model ``rates``. ``gain``: the expert's habitual stick deflection (default drawn from
    the skill, as for their demonstrations). The 40 ms ramps of the arm's controller are
    left out (a control script has none). Deterministic for a given seed.
    """
    rng = np.random.default_rng([int(seed), 0xD0])
    style = _draw_style(np.random.default_rng([int(seed), 0xE7]), float(skill))
    if gain is not None:
        style = _Style(gain=float(gain), tempo=style.tempo, noise=style.noise)
    cmds, _, _ = _plan(
        script,
        rng,
        float(skill),
        style,
        hz,
        rates,
        np.random.default_rng([int(seed), 0xD1]),
        lead_in=False,
    )
    lines: list[str] = []
    end = 0
    for c in sorted(cmds, key=lambda c: c.start):
        if c.start > end:
            lines.append(f"wait {(c.start - end) / hz:.6g}s")
        tokens = []
        for i in np.flatnonzero(c.v):
            r = float(np.clip(c.v[i], -0.999 * VELOCITY[i], 0.999 * VELOCITY[i]))
            tokens.append(f"{SHORT_NAMES[i]}{'+' if r > 0 else '-'}{abs(r):.6g}")
        if tokens:
            lines.append(f"{' '.join(tokens)} {c.n / hz:.6g}s")
        end = max(end, c.start + c.n)
    return lines or ["wait 0.3s"]


def cohort_skills(n_experts: int, seed: int) -> np.ndarray:
    """Skills of a cohort, shape ``(n_experts,)``: spread evenly over 0.5..0.95 and shuffled
    (the paper's experts practised for 40 minutes: none is a novice, none is perfect)."""
    rng = np.random.default_rng([int(seed), 0xC0])
    skills = np.linspace(0.5, 0.95, n_experts) if n_experts > 1 else np.array([DEFAULT_SKILL])
    return np.round(rng.permutation(skills), 4)


def simulate_cohort(
    script: ControlScript,
    *,
    n_experts: int = 9,
    n_demos: int = 4,
    seed: int = 0,
    collision_check: Callable[[np.ndarray], str | None] | None = None,
    check_every: int = 1,
) -> list[ExpertRecord]:
    """A cohort of ``n_experts`` experts (ids ``E01``...) with ``n_demos`` demonstrations each.

    Expert ``k`` (0-based) has seed ``seed * 1000 + k + 1`` and skill ``cohort_skills(...)[k]``.
    """
    skills = cohort_skills(n_experts, seed)
    out = []
    for k in range(n_experts):
        s = int(seed) * 1000 + k + 1
        demos = simulate_expert(
            script,
            n_demos=n_demos,
            skill=float(skills[k]),
            seed=s,
            collision_check=collision_check,
            check_every=check_every,
        )
        out.append(ExpertRecord(f"E{k + 1:02d}", float(skills[k]), s, tuple(demos)))
    return out


# ------------------------------------------------------------------------------ files
def read_truth(path: str | Path) -> dict[str, Any]:
    """The truth JSON written by :func:`write_bundle` (shape in ``docs/experts.md``)."""
    from baxter_tutor.common.errors import InputFileError

    p = Path(path)
    try:
        obj = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputFileError(p, f"cannot be read as JSON ({exc})") from None
    if not isinstance(obj, dict) or obj.get("schema") != TRUTH_SCHEMA:
        raise InputFileError(p, f"is not a truth file of schema {TRUTH_SCHEMA}")
    return obj


def write_bundle(
    out_dir: str | Path,
    *,
    script: ControlScript | None = None,
    seed: int = 0,
    experts: int = 1,
    demos: int = 4,
    skill: float | None = None,
    collision_check: Callable[[np.ndarray], str | None] | None = None,
) -> list[Path]:
    """Write simulated demonstrations as Baxter SDK CSVs plus ``truth.json``.

    One expert (``experts == 1``) gets skill ``skill`` (default :data:`DEFAULT_SKILL`), seed
    ``seed`` and files ``demo1.csv``...; several experts get :func:`simulate_cohort` skills and
    files ``E01/demo1.csv``.... The other arm is written at untuck. ``collision_check`` (for
    example a :class:`~baxter_tutor.robot.ports.Arm`'s ``check_collision``, which the CLI
    passes from the PyBullet model) vets every sample. Returns the paths written, truth file
    last.
    """
    from baxter_tutor.robot.sdk_csv import write_sdk_csv

    if script is None:
        script = data.load_gold_script()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if experts == 1:
        sk = DEFAULT_SKILL if skill is None else float(skill)
        records = [
            ExpertRecord(
                "E01",
                sk,
                int(seed),
                tuple(
                    simulate_expert(
                        script, n_demos=demos, skill=sk, seed=seed, collision_check=collision_check
                    )
                ),
            )
        ]
    else:
        records = simulate_cohort(
            script, n_experts=experts, n_demos=demos, seed=seed, collision_check=collision_check
        )
    written: list[Path] = []
    truth: dict[str, Any] = {
        "schema": TRUTH_SCHEMA,
        "generator": "baxter_tutor.study.experts",
        "script": Path(script.path).name if script.path else None,
        "arm": script.arm,
        "seed": int(seed),
        "merge_boundaries": MERGE_BOUNDARIES,
        "experts": [],
    }
    for rec in records:
        folder = out if experts == 1 else out / rec.expert_id
        folder.mkdir(parents=True, exist_ok=True)
        entry: dict[str, Any] = {
            "id": rec.expert_id,
            "skill": rec.skill,
            "seed": rec.seed,
            "demos": [],
        }
        for d, demo in enumerate(rec.demos, start=1):
            path = folder / f"demo{d}.csv"
            write_sdk_csv(path, demo.trajectory)
            written.append(path)
            rel = path.relative_to(out).as_posix()
            entry["demos"].append({"file": rel, **demo.truth_json()})
        truth["experts"].append(entry)
    truth_path = out / "truth.json"
    from baxter_tutor.common.files import atomic_write_text

    atomic_write_text(truth_path, json.dumps(truth, indent=1) + "\n")
    written.append(truth_path)
    return written


# --------------------------------------------------- the bundled demonstrations' truth, the cohort
#: Seed of the cohort returned by :func:`cohort`.
COHORT_SEED = 2024
#: The paper's n = 9 experts per condition.
N_EXPERTS = 9


def default_truth() -> dict[str, Any]:
    """The bundled ``data/demos/truth.json`` (shape in ``docs/experts.md``)."""
    return read_truth(data.default_truth_path())


def default_true_inputs() -> list[list[TrueInput]]:
    """The true control inputs of each bundled demonstration, in file order."""
    demos = default_truth()["experts"][0]["demos"]
    return [[TrueInput.from_json(i) for i in d["inputs"]] for d in demos]


@lru_cache(maxsize=1)
def _cohort() -> tuple[ExpertRecord, ...]:
    return tuple(
        simulate_cohort(
            data.load_gold_script(), n_experts=N_EXPERTS, n_demos=data.N_DEMOS, seed=COHORT_SEED
        )
    )


def cohort() -> list[ExpertRecord]:
    """9 simulated experts x 4 demonstrations of the gold standard, with their truth.

    The cohort is not shipped as files (as SDK CSVs it would be about 11 MB): it is generated
    deterministically (seed :data:`COHORT_SEED`) and cached for the process; a test checks
    every demonstration is collision free on the PyBullet model.
    """
    return list(_cohort())
