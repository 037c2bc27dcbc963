"""An immutable joint-space trajectory and its time-normalised error measure.

A :class:`Trajectory` is what a Baxter SDK ``joint_recorder`` file holds: sample times and
joint angles, optionally the grippers. Every array is read-only, every operation returns a
new trajectory, so a recording handed to the learning code or the dialogue can never be
changed behind its owner's back. The DTW-aligned error lives in :mod:`baxter_tutor.learning.metrics`
(it needs DTW); both are defined in ``docs/metrics.md``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from baxter_tutor.robot.joints import CONTROL_HZ, short_name


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Joint angles over time.

    Attributes
    ----------
    times : array, shape ``(n_steps,)``
        Strictly increasing sample times (s). Need not start at 0 (SDK files do not).
    positions : array, shape ``(n_steps, n_joints)``
        Joint angles (rad), one column per name in ``joint_names``.
    joint_names : tuple of str, length ``n_joints``
        Full SDK names such as ``left_s0``.
    grippers : mapping side -> array, shape ``(n_steps,)``
        Gripper positions 0 (closed) to 100 (open), for the sides the source had.
    """

    times: np.ndarray
    positions: np.ndarray
    joint_names: tuple[str, ...]
    grippers: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        times = _frozen(self.times).reshape(-1)
        pos = _frozen(self.positions)
        if pos.ndim == 1:
            pos = _frozen(pos.reshape(-1, 1))
        if pos.ndim != 2 or pos.shape[0] != times.shape[0]:
            raise ValueError(f"positions shape {pos.shape} does not match {times.shape[0]} times")
        names = tuple(self.joint_names)
        if len(names) != pos.shape[1]:
            raise ValueError(f"{len(names)} joint names for {pos.shape[1]} columns")
        if times.size > 1 and not np.all(np.diff(times) > 0):
            raise ValueError("times must increase strictly")
        grippers = {k: _frozen(v).reshape(-1) for k, v in dict(self.grippers).items()}
        for k, v in grippers.items():
            if v.shape[0] != times.shape[0]:
                raise ValueError(f"gripper {k!r} has {v.shape[0]} samples, expected {times.size}")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "positions", pos)
        object.__setattr__(self, "joint_names", names)
        object.__setattr__(self, "grippers", grippers)

    # ------------------------------------------------------------------ basic facts
    @property
    def n_steps(self) -> int:
        return int(self.times.shape[0])

    @property
    def n_joints(self) -> int:
        return int(self.positions.shape[1])

    @property
    def start(self) -> float:
        return float(self.times[0])

    @property
    def end(self) -> float:
        return float(self.times[-1])

    @property
    def duration(self) -> float:
        return self.end - self.start

    @property
    def short_names(self) -> tuple[str, ...]:
        return tuple(short_name(n) for n in self.joint_names)

    @property
    def sides(self) -> tuple[str, ...]:
        """The arms whose joints this trajectory holds, in order of appearance."""
        seen: list[str] = []
        for n in self.joint_names:
            side = n.split("_", 1)[0]
            if side not in seen:
                seen.append(side)
        return tuple(seen)

    def __len__(self) -> int:
        return self.n_steps

    def __repr__(self) -> str:
        return (
            f"Trajectory({self.n_steps} steps, {self.start:.3f}..{self.end:.3f} s, "
            f"joints={list(self.joint_names)})"
        )

    def allclose(self, other: Trajectory, atol: float = 0.0) -> bool:
        """Same names, same shape, values within ``atol`` (grippers included)."""
        return (
            self.joint_names == other.joint_names
            and self.positions.shape == other.positions.shape
            and np.allclose(self.times, other.times, atol=atol, rtol=0)
            and np.allclose(self.positions, other.positions, atol=atol, rtol=0)
            and set(self.grippers) == set(other.grippers)
            and all(
                np.allclose(self.grippers[k], other.grippers[k], atol=atol, rtol=0)
                for k in self.grippers
            )
        )

    # ------------------------------------------------------------------ selection
    def column(self, name: str) -> np.ndarray:
        """One joint's angles, shape ``(n_steps,)``; ``name`` full or short."""
        return self.positions[:, self._index(name)]

    def _index(self, name: str) -> int:
        if name in self.joint_names:
            return self.joint_names.index(name)
        matches = [i for i, n in enumerate(self.joint_names) if short_name(n) == name]
        if len(matches) != 1:
            raise KeyError(f"joint {name!r} is not (uniquely) in {list(self.joint_names)}")
        return matches[0]

    def select(self, names: Sequence[str]) -> Trajectory:
        """Only the given joints (full or short names), in the given order."""
        idx = [self._index(n) for n in names]
        sides = {self.joint_names[i].split("_", 1)[0] for i in idx}
        return Trajectory(
            self.times,
            self.positions[:, idx],
            tuple(self.joint_names[i] for i in idx),
            {k: v for k, v in self.grippers.items() if k in sides},
        )

    def arm(self, side: str) -> Trajectory:
        """The 7 joints (and gripper) of one arm."""
        names = [n for n in self.joint_names if n.startswith(f"{side}_")]
        if not names:
            raise KeyError(f"no {side} arm joints in {list(self.joint_names)}")
        return self.select(names)

    def with_times(self, times: np.ndarray) -> Trajectory:
        return Trajectory(times, self.positions, self.joint_names, self.grippers)

    def shifted(self, offset: float) -> Trajectory:
        """The same samples with ``offset`` added to every time."""
        return self.with_times(self.times + offset)

    def relative(self) -> Trajectory:
        """Times shifted to start at 0."""
        return self.shifted(-self.start)

    # ------------------------------------------------------------------ time operations
    def at(self, t: float | np.ndarray) -> np.ndarray:
        """Angles at time(s) ``t`` by linear interpolation: ``(n_joints,)`` or ``(k, n_joints)``.

        Times outside the trajectory hold the first or last sample.
        """
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.column_stack(
            [np.interp(tt, self.times, self.positions[:, j]) for j in range(self.n_joints)]
        )
        return out[0] if np.ndim(t) == 0 else out

    def resample(self, hz: float | None = None, *, n: int | None = None) -> Trajectory:
        """Uniform samples at ``hz`` (default 100 Hz) or exactly ``n`` samples over the same span.

        Interpolation is linear, so no sample leaves the convex hull of its neighbours (and so
        never passes a joint limit the source respected).
        """
        if n is None:
            rate = float(CONTROL_HZ if hz is None else hz)
            if rate <= 0:
                raise ValueError("sample rate must be positive")
            n = int(np.floor(self.duration * rate + 1e-9)) + 1
            new_t = self.start + np.arange(n) / rate
        else:
            if n < 2:
                raise ValueError("need at least 2 samples")
            new_t = np.linspace(self.start, self.end, n)
        pos = self.at(new_t)
        grippers = {k: np.interp(new_t, self.times, v) for k, v in self.grippers.items()}
        return Trajectory(new_t, pos, self.joint_names, grippers)

    def slice(self, t0: float, t1: float) -> Trajectory:
        """Samples with ``t0 <= t <= t1``, with the end points interpolated in if missing."""
        if t1 <= t0:
            raise ValueError(f"empty time slice {t0}..{t1}")
        t0c, t1c = max(t0, self.start), min(t1, self.end)
        if t1c <= t0c:
            raise ValueError(f"slice {t0}..{t1} is outside {self.start}..{self.end}")
        inner = self.times[(self.times > t0c + 1e-9) & (self.times < t1c - 1e-9)]
        new_t = np.concatenate([[t0c], inner, [t1c]])
        grippers = {k: np.interp(new_t, self.times, v) for k, v in self.grippers.items()}
        return Trajectory(new_t, self.at(new_t), self.joint_names, grippers)

    def concatenate(self, other: Trajectory, gap: float | None = None) -> Trajectory:
        """``other`` appended after this one, its first sample ``gap`` s after our last.

        ``gap`` defaults to one control period. Joint names must match.
        """
        if other.joint_names != self.joint_names:
            raise ValueError("cannot concatenate trajectories with different joints")
        gap = 1.0 / CONTROL_HZ if gap is None else gap
        shifted = other.times - other.start + self.end + gap
        grippers = {
            k: np.concatenate([self.grippers[k], other.grippers[k]])
            for k in self.grippers
            if k in other.grippers
        }
        return Trajectory(
            np.concatenate([self.times, shifted]),
            np.vstack([self.positions, other.positions]),
            self.joint_names,
            grippers,
        )

    def velocities(self) -> np.ndarray:
        """Joint velocities (rad/s), shape ``(n_steps, n_joints)``, by central differences."""
        if self.n_steps < 2:
            return np.zeros_like(self.positions)
        return np.gradient(self.positions, self.times, axis=0)

    # ------------------------------------------------------------------ error measures
    def common_positions(self, other: Trajectory) -> tuple[np.ndarray, np.ndarray]:
        """Both trajectories' positions over their shared joints, in this one's order."""
        names = [n for n in self.joint_names if n in other.joint_names]
        if not names:
            raise ValueError("the trajectories share no joint")
        return self.select(names).positions, other.select(names).positions

    def rmse(self, other: Trajectory, *, per_joint: bool = False) -> float | np.ndarray:
        """Time-normalised RMSE (rad) against ``other`` over their shared joints.

        Both are resampled to ``max(n_a, n_b)`` samples evenly spaced over their own
        duration, so the error compares "the same fraction of the motion" (docs/metrics.md).
        Returns a float, or an array shape ``(n_shared,)`` with ``per_joint=True``.
        """
        n = max(self.n_steps, other.n_steps, 2)
        a, b = self.resample(n=n).common_positions(other.resample(n=n))
        sq = (a - b) ** 2
        return np.sqrt(sq.mean(axis=0)) if per_joint else float(np.sqrt(sq.mean()))
