"""Seeded joystick-like demonstrations with known control inputs, and perturbed copies of a
recording (noise, time warp, the other arm) for tests and the stability benchmark.

A small stand-in for the simulated experts (``baxter_tutor.study.experts``, which the benchmarks and
the cohort tests use) when a unit test needs a short motion whose every change point is known
by construction: a sequence of inputs (which joints, which direction, how fast, for how
long) separated by pauses; the arm follows each commanded velocity through a first-order lag
(as a position-controlled arm following a held stick does) and the encoder adds white noise.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from baxter_tutor.robot.joints import (
    CONTROL_HZ,
    LOWER,
    MIRROR,
    POSES,
    SHORT_NAMES,
    UPPER,
    Side,
    joint_names,
)
from baxter_tutor.robot.trajectory import Trajectory


@dataclass(frozen=True)
class SynthInput:
    """One held stick: ``rates`` (rad/s) per joint index from ``start`` to ``end`` (s)."""

    start: float
    end: float
    rates: tuple[float, ...]  # length = number of arm joints (7)

    @property
    def classes(self) -> tuple[int, ...]:
        return tuple(1 if r > 0 else 3 if r < 0 else 2 for r in self.rates)


def random_script(
    rng: np.random.Generator, n_inputs: int = 12, joints: Sequence[int] = (0, 1, 2, 3, 4, 5)
) -> list[tuple[tuple[int, ...], tuple[int, ...], float]]:
    """``n_inputs`` random (joint indices, signs, duration s) steps, one or two joints each."""
    steps = []
    for _ in range(n_inputs):
        k = 1 if rng.random() < 0.7 else 2
        js = tuple(int(j) for j in rng.choice(joints, size=k, replace=False))
        signs = tuple(int(s) for s in rng.choice([-1, 1], size=k))
        steps.append((js, signs, float(rng.uniform(0.6, 1.6))))
    return steps


def simulate(
    script: Sequence[tuple[tuple[int, ...], tuple[int, ...], float]],
    *,
    seed: int = 0,
    side: Side = "left",
    speed: float = 0.4,
    speed_jitter: float = 0.15,
    pause: tuple[float, float] = (0.4, 0.9),
    time_constant: float = 0.04,
    noise: float = 5e-4,
    hz: float = CONTROL_HZ,
) -> tuple[Trajectory, list[SynthInput]]:
    """Play ``script`` (joint indices, signs, duration) as a noisy 100 Hz recording.

    Returns the trajectory (the 7 joints of ``side``, starting at the untuck pose, times from
    0) and the true inputs. Same ``seed``, same result.
    """
    rng = np.random.default_rng(seed)
    inputs: list[SynthInput] = []
    t = float(rng.uniform(*pause))
    q = np.array(POSES["untuck"][side], dtype=float)
    for js, signs, dur in script:
        rates = [0.0] * 7
        d = dur * float(rng.uniform(0.85, 1.15))
        for j, s in zip(js, signs, strict=True):
            r = s * speed * float(rng.uniform(1 - speed_jitter, 1 + speed_jitter))
            if not LOWER[j] + 0.15 < q[j] + r * d < UPPER[j] - 0.15:
                r = -r  # steer away from the joint limit
            rates[j] = r
            q[j] += r * d
        inputs.append(SynthInput(t, t + d, tuple(rates)))
        t += d + float(rng.uniform(*pause))
    n = int(np.ceil(t * hz)) + 1
    times = np.arange(n) / hz
    cmd = np.zeros((n, 7))
    for inp in inputs:
        cmd[(times >= inp.start) & (times < inp.end)] = inp.rates
    vel = np.zeros_like(cmd)
    alpha = (1.0 / hz) / (time_constant + 1.0 / hz)
    for i in range(1, n):
        vel[i] = vel[i - 1] + alpha * (cmd[i] - vel[i - 1])
    pos = POSES["untuck"][side] + np.cumsum(vel, axis=0) / hz
    pos = pos + rng.normal(scale=noise, size=pos.shape)
    return Trajectory(times, pos, tuple(joint_names(side))), inputs


def true_boundaries(inputs: Sequence[SynthInput]) -> np.ndarray:
    """Times where the true class vector changes (every input's start and end), sorted."""
    pts = sorted({round(p, 9) for inp in inputs for p in (inp.start, inp.end)})
    return np.asarray(pts)


def perturb(
    traj: Trajectory, seed: int, *, noise: float = 0.002, warp: float = 0.05
) -> tuple[Trajectory, Callable[[np.ndarray], np.ndarray]]:
    """A jittered copy of ``traj`` and the map from its times to the copy's.

    White noise of sd ``noise`` (rad) on every angle, and a smooth time warp whose local rate
    stays within ``1 +- warp``: the rate is ``1 + warp * s(t)`` with ``s`` two sines (periods
    2-8 s, random phases and weights) scaled into [-1, 1]. The stability measure of
    docs/learning.md makes ten of these per real recording. Same seed, same copy.
    """
    rng = np.random.default_rng(seed)
    t0 = float(traj.times[0])
    rel = traj.times - t0
    span = float(rel[-1]) if rel.size else 0.0
    periods = rng.uniform(2.0, 8.0, 2)
    phases = rng.uniform(0.0, 2 * np.pi, 2)
    weights = rng.uniform(0.3, 1.0, 2)
    grid = np.linspace(0.0, max(span, 1e-9), 2001)
    s = sum(
        w * np.sin(2 * np.pi * grid / p + f)
        for w, p, f in zip(weights, periods, phases, strict=True)
    )
    rate = 1.0 + warp * s / weights.sum()
    warped = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(grid))])
    pos = traj.positions + rng.normal(0.0, noise, traj.positions.shape)
    out = Trajectory(np.interp(rel, grid, warped) + t0, pos, traj.joint_names, traj.grippers)

    def forward(t: np.ndarray) -> np.ndarray:
        return np.interp(np.asarray(t, dtype=float) - t0, grid, warped) + t0

    return out, forward


def mirrored(traj: Trajectory) -> Trajectory:
    """``traj`` with its arms swapped: each joint moved to the other arm, the joints that
    turn about a vertical or forearm axis (s0, e0, w0, w2) negated, grippers swapped, so a
    right-arm recording becomes the same motion of the left arm."""
    names = []
    cols = []
    for k, name in enumerate(traj.joint_names):
        side, short = name.split("_", 1)
        other = "left" if side == "right" else "right"
        names.append(f"{other}_{short}")
        cols.append(MIRROR[SHORT_NAMES.index(short)] * traj.positions[:, k])
    grippers = {("left" if s == "right" else "right"): g for s, g in traj.grippers.items()}
    return Trajectory(traj.times, np.column_stack(cols), tuple(names), grippers)


class Piece(Protocol):
    """What :func:`stability` reads of a segment (``segmentation.Segment`` has it)."""

    @property
    def start(self) -> float: ...
    @property
    def end(self) -> float: ...
    @property
    def moving(self) -> tuple[str, ...]: ...


@dataclass(frozen=True)
class CopyStability:
    """How one jittered copy's segmentation compares with the original's (issue 12's
    stability measure, docs/learning.md "Stability").

    ``same_joints``: exactly the same joints move (in some segment); ``agree``: for each of
    the original's segments longer than the compared duration, whether the copy's segment
    at the warped midpoint moves the same joints; ``count_delta``: the copy's segment count
    minus the original's.
    """

    seed: int
    same_joints: bool
    agree: tuple[bool, ...]
    count_delta: int


def stability(
    traj: Trajectory,
    seeds: Sequence[int],
    segment: Callable[[Trajectory], Sequence[Piece]],
    *,
    longer_than: float = 0.3,
) -> list[CopyStability]:
    """Segment ``traj`` and one :func:`perturb` copy per seed with ``segment`` (e.g.
    ``segmentation.segment_trajectory``) and compare each copy with the original.

    A segment of the original is looked up in the copy at its midpoint carried through the
    copy's time warp, not at the same clock time: a +-5 % warp moves a time 10 s into the
    recording by up to half a second, more than a segment of a dense recording lasts."""
    base = list(segment(traj))
    moving = {j for s in base for j in s.moving}
    out = []
    for seed in seeds:
        copy, forward = perturb(traj, seed)
        segs = list(segment(copy))
        agree = []
        for b in base:
            if b.end - b.start <= longer_than:
                continue
            mid = float(forward(np.array([0.5 * (b.start + b.end)]))[0])
            hit = next((s for s in segs if s.start <= mid <= s.end + 1e-9), segs[-1])
            agree.append(set(hit.moving) == set(b.moving))
        out.append(
            CopyStability(
                seed=int(seed),
                same_joints={j for s in segs for j in s.moving} == moving,
                agree=tuple(agree),
                count_delta=len(segs) - len(base),
            )
        )
    return out
