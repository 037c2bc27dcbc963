"""Demonstrations -> learned motion L, its spread, outliers and segments; scoring against gold.

:func:`learn_motion` is what ``baxter-tutor learn`` runs: check the demonstrations, put each
on a uniform 100 Hz grid from t = 0, average them with DBA (``dba.py``) on their joint
positions and weighted joint velocities (so the alignment meets motion onsets with onsets),
flag demonstrations far from the average, segment the average by its own averaged
velocities (``segmentation.py``), and project it onto those segments' primitives, straight
ramps and exact holds (``projection.py``). :func:`score` is ``baxter-tutor score``: both
RMSE definitions of ``docs/metrics.md``, overall and per joint."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from baxter_tutor.common.errors import LearningError
from baxter_tutor.learning.dba import DBA
from baxter_tutor.learning.metrics import dtw_rmse
from baxter_tutor.learning.primitives import ActionPrimitives
from baxter_tutor.learning.projection import fit_primitives
from baxter_tutor.learning.reference import ReferenceAverage
from baxter_tutor.learning.segmentation import (
    MIN_DURATION,
    Segment,
    estimate_velocity,
    merge_pieces,
    segment_trajectory,
    uniform,
)
from baxter_tutor.robot.joints import ARMS, CONTROL_HZ, joint_names, velocity_for
from baxter_tutor.robot.trajectory import Trajectory

#: A joint whose range over a recording is below this (rad) has not moved (encoder noise is
#: about 1e-3 rad).
MOVE_THRESHOLD = 0.02
#: Shortest demonstration accepted (s).
MIN_DEMO_DURATION = 1.0
#: A demonstration whose DTW distance to L exceeds this multiple of the median of the
#: others' is reported as an outlier.
OUTLIER_RATIO = 2.5
#: With two demonstrations (no "others" to compare with), they are reported as different
#: motions when their DTW distance exceeds this fraction of the motion's own size (the RMS
#: of the joint angles about their means, docs/learning.md, "Outliers").
DIFFERENT_MOTION_RATIO = 1.25
#: A piece of L whose moving joints move less than this many standard deviations of the
#: demonstrations (their spread) is no subtask of its own (``segmentation.merge_pieces``).
PIECE_NOISE = 2.0
#: Weight (s) of the joint velocities in the DTW cost of the averaging: the demonstrations are
#: aligned on ``[q, VELOCITY_WEIGHT * v]`` (docs/learning.md, "Why velocities in the DTW").
VELOCITY_WEIGHT = 3.0


@dataclass(frozen=True)
class OutlierReport:
    """One demonstration much further from L than the others."""

    index: int
    name: str
    distance: float  #: DTW RMSE to L (rad)
    ratio: float  #: ``distance`` / median distance of the other demonstrations
    message: str

    def to_json(self) -> dict[str, object]:
        return {
            "index": self.index,
            "name": self.name,
            "distance": self.distance,
            "ratio": self.ratio,
            "message": self.message,
        }


@dataclass(frozen=True)
class LearnedMotion:
    """The result of :func:`learn_motion`.

    ``trajectory``: L at 100 Hz from t = 0 over the arm's joints (full names); ``spread``
    shape ``(n_steps, n_joints)``: standard deviation (rad) of the demonstration samples
    aligned to each sample of L; ``distances``: DTW RMSE (rad) of every *used* demonstration
    to the DBA average (before the projection onto the primitives: spread and distances
    describe the demonstrations, not the fit), in the order of ``used``; ``outliers``:
    reports for the flagged demonstrations (among all given); ``excluded``: names dropped by
    ``exclude_outliers``.
    """

    trajectory: Trajectory
    spread: np.ndarray
    distances: np.ndarray
    names: tuple[str, ...]
    used: tuple[int, ...]
    outliers: list[OutlierReport]
    segments: list[Segment]
    excluded: list[str] = field(default_factory=list)
    medoid: int = 0
    n_iter: int = 0
    #: Joint velocities ``(n_steps, n_joints)`` (rad/s) of the DBA average: the mean of the
    #: demonstrations' velocities along the same alignment, what the segments' classes come
    #: from (L itself, once projected, moves at each ramp's constant rate).
    velocity: np.ndarray | None = None
    #: Mean pose (rad) of the joints of the other arm over the demonstrations that have it,
    #: by full name (empty when they have only the learned arm's joints).
    other_pose: dict[str, float] = field(default_factory=dict)
    #: Gripper positions (0-100) per side on L's samples: the medoid demonstration's, on L's
    #: time base (which is the medoid's); only the sides the demonstrations recorded.
    grippers: dict[str, np.ndarray] = field(default_factory=dict)
    #: Per segment and joint of L: whether the ramp or hold was kept (True) or the average
    #: (False), shape ``(n_segments, n_joints)`` (``projection.fit_primitives``).
    projected: np.ndarray | None = None
    #: Per joint (rad/s), the fastest a ramp of the projection may be: the demonstrations'
    #: peak speed, capped at the SDK's limit.
    max_speed: np.ndarray | None = None

    def robot_trajectory(self) -> Trajectory:
        """L as the whole robot was recorded: the learned arm's joints, the other arm at the
        demonstrations' mean pose and the grippers as the demonstrations held them (what
        ``learn -o`` and a session's learned.csv write)."""
        L = self.trajectory
        names = list(L.joint_names)
        cols = [L.positions[:, k] for k in range(L.n_joints)]
        for name, value in self.other_pose.items():
            if name not in names:
                names.append(name)
                cols.append(np.full(L.n_steps, value))
        order = [n for side in ARMS for n in joint_names(side) if n in names]
        pos = np.column_stack([cols[names.index(n)] for n in order])
        return Trajectory(L.times, pos, tuple(order), dict(self.grippers))

    def segments_json(self) -> list[dict[str, object]]:
        """The list ``learn --segments SEG.json`` writes (docs/cli.md)."""
        return [s.to_json() for s in self.segments]

    def summary_json(self) -> dict[str, object]:
        return {
            "joints": list(self.trajectory.joint_names),
            "duration": round(self.trajectory.duration, 4),
            "n_samples": self.trajectory.n_steps,
            "demonstrations": [
                {"name": self.names[i], "distance": float(d)}
                for i, d in zip(self.used, self.distances, strict=True)
            ],
            "medoid": self.names[self.medoid],
            "outliers": [o.to_json() for o in self.outliers],
            "excluded": list(self.excluded),
            "n_segments": len(self.segments),
            "segments": self.segments_json(),
        }


def _moving_sides(traj: Trajectory) -> list[str]:
    sides = []
    for side in traj.sides:
        sel = traj.arm(side)
        if np.any(np.ptp(sel.positions, axis=0) > MOVE_THRESHOLD):
            sides.append(side)
    return sides


def check_demonstrations(
    demos: Sequence[Trajectory], names: Sequence[str], arm: str, joints: Sequence[str] | None
) -> list[Trajectory]:
    """The demonstrations restricted to the learned joints, or a :class:`LearningError`."""
    if len(demos) < 2:
        raise LearningError(
            f"learning needs at least two demonstrations, got {len(demos)}",
            hint="record the motion again and pass every recording",
        )
    out = []
    ref_joints: tuple[str, ...] | None = None
    for traj, name in zip(demos, names, strict=True):
        if not any(n.startswith(f"{arm}_") for n in traj.joint_names):
            raise LearningError(
                f"{name} has no {arm} arm joints (it has {', '.join(traj.joint_names)}); "
                "the demonstrations are of different arms",
                hint=f"pass demonstrations of the {arm} arm, or choose the arm with --arm",
            )
        moving = _moving_sides(traj)
        if moving and arm not in moving:
            raise LearningError(
                f"{name} moves the {' and '.join(moving)} arm, not the {arm} arm; "
                "the demonstrations are of different arms",
                hint=f"pass demonstrations of the {arm} arm, or choose the arm with --arm",
            )
        sel_names = (
            [n if "_" in n else f"{arm}_{n}" for n in joints]
            if joints is not None
            else [n for n in traj.joint_names if n.startswith(f"{arm}_")]
        )
        missing = [n for n in sel_names if n not in traj.joint_names]
        if missing:
            raise LearningError(
                f"{name} lacks the joints {', '.join(missing)}; "
                "the demonstrations have different joint sets",
                hint="record every demonstration with the same joints",
            )
        sel = traj.select(sel_names)
        if ref_joints is None:
            ref_joints = sel.joint_names
        elif sel.joint_names != ref_joints:
            raise LearningError(
                f"{name} has the joints {', '.join(sel.joint_names)} but the first has "
                f"{', '.join(ref_joints)}; the demonstrations have different joint sets",
                hint="record every demonstration with the same joints",
            )
        if sel.n_steps < 2 or sel.duration < MIN_DEMO_DURATION:
            raise LearningError(
                f"{name} is too short ({sel.duration:.2f} s, {sel.n_steps} samples); "
                f"a demonstration must last at least {MIN_DEMO_DURATION:.0f} s",
                hint="record the whole motion",
            )
        if not np.any(np.ptp(sel.positions, axis=0) > MOVE_THRESHOLD):
            raise LearningError(
                f"{name} is a constant recording: no {arm} arm joint moves by more than "
                f"{MOVE_THRESHOLD} rad",
                hint="check that the recording was made while the arm was moving",
            )
        out.append(uniform(sel.relative()))
    return out


def _outliers(
    dists: np.ndarray, names: Sequence[str], index: Sequence[int], ratio: float
) -> list[OutlierReport]:
    reports: list[OutlierReport] = []
    if len(dists) < 3:
        return reports  # with two, "the others" is one demonstration: no basis to judge
    for k, d in enumerate(dists):
        others = np.delete(dists, k)
        med = float(np.median(others))
        r = float(d / med) if med > 0 else float("inf")
        if r > ratio:
            nm = names[index[k]]
            reports.append(
                OutlierReport(
                    index=int(index[k]),
                    name=nm,
                    distance=float(d),
                    ratio=r,
                    message=(
                        f"{nm} is {r:.1f}x further from the learned motion than the others' "
                        f"median ({d:.3f} vs {med:.3f} rad)"
                    ),
                )
            )
    return reports


def _pair_report(prepared: Sequence[Trajectory], names: Sequence[str]) -> list[OutlierReport]:
    """With exactly two demonstrations: a report when they are different motions.

    There are no "others" to compare either with, so the scale is the motion's own size: the
    DTW-aligned RMSE between the two (positions, at 25 Hz, 10 % band) against the RMS of
    their joint angles about their means. Repetitions of one motion stay far below
    :data:`DIFFERENT_MOTION_RATIO` of it (docs/learning.md, "Outliers"); the second
    demonstration is named, the first being the reference.
    """
    from baxter_tutor.learning.dtw import dtw_path

    a, b = (p.positions[:: max(1, int(CONTROL_HZ // 25))] for p in prepared)
    path, cost = dtw_path(a, b, 0.1)
    dist = float(np.sqrt(cost / (path.shape[0] * a.shape[1])))
    size = float(
        np.sqrt(
            np.mean(
                np.concatenate([(p.positions - p.positions.mean(axis=0)) ** 2 for p in prepared])
            )
        )
    )
    ratio = dist / size if size > 0 else 0.0
    if ratio <= DIFFERENT_MOTION_RATIO:
        return []
    return [
        OutlierReport(
            index=1,
            name=names[1],
            distance=dist,
            ratio=ratio,
            message=(
                f"{names[1]} looks like another motion than {names[0]}: their DTW distance "
                f"is {dist:.3f} rad, {ratio:.1f}x the motion's own size ({size:.3f} rad, "
                f"same motions stay below {DIFFERENT_MOTION_RATIO:g}x)"
            ),
        )
    ]


def _robot_extras(
    demos: Sequence[Trajectory], used: Sequence[int], arm: str, medoid: int, n: int
) -> tuple[dict[str, float], dict[str, np.ndarray]]:
    """The other arm's mean pose over the used demonstrations and the grippers on L's
    ``n`` samples (the medoid's, resampled onto its 100 Hz grid from t = 0)."""
    other = "right" if arm == "left" else "left"
    pose: dict[str, float] = {}
    for name in joint_names(other):  # type: ignore[arg-type]
        vals = [demos[i].column(name) for i in used if name in demos[i].joint_names]
        if vals:
            pose[name] = float(np.mean(np.concatenate(vals)))
    med = demos[medoid]
    t = med.times - med.times[0]
    grid = np.arange(n) / CONTROL_HZ
    grippers = {side: np.interp(grid, t, g) for side, g in med.grippers.items()}
    return pose, grippers


def learn_motion(
    demos: Sequence[Trajectory],
    *,
    arm: str = "left",
    joints: Sequence[str] | None = None,
    names: Sequence[str] | None = None,
    exclude_outliers: bool = False,
    radius: float | None = 0.1,
    downsample_hz: float | None = 25.0,
    n_iter: int = 10,
    refine_iter: int = 1,
    outlier_ratio: float = OUTLIER_RATIO,
    min_duration: float = MIN_DURATION,
    eta: float | None = None,
    velocity_weight: float = VELOCITY_WEIGHT,
    weighting: str = "series",
    project: bool = True,
    averaging: str = "dba",
) -> LearnedMotion:
    """Learn L from ``demos`` (two or more recordings of one arm) and segment it.

    ``joints`` (short or full names) defaults to the arm's joints in the first demonstration;
    ``names`` label the demonstrations in messages (default ``demo 1``, ...). With
    ``exclude_outliers`` the flagged demonstrations are dropped and L is learned again from
    the rest (at least two must remain). ``radius``, ``downsample_hz``, ``n_iter`` and
    ``refine_iter`` and ``weighting`` go to :class:`DBA`, ``eta`` to :class:`ActionPrimitives`,
    ``min_duration`` to segmentation. ``velocity_weight`` (s) weighs the joint velocities in
    the DTW cost (0: positions only, L's velocity then estimated from L's positions). The
    segments are those the dialogue asks about (``segmentation.merge_pieces``). With
    ``project`` (default) L is the average projected onto its segments' ramps and holds where
    they are true to it (``projection.fit_primitives``); without it, the average itself.
    ``averaging="tslearn"`` averages with tslearn's ``dtw_barycenter_averaging`` instead of
    our DBA (a reference, docs/learning.md; slower). Raises :class:`LearningError` for
    unusable input.
    """
    if arm not in ("left", "right"):
        raise LearningError(f"unknown arm {arm!r}", hint="use left or right")
    if averaging not in ("dba", "tslearn"):
        raise LearningError(f"unknown averaging {averaging!r}", hint="use dba or tslearn")
    labels = list(names) if names is not None else [f"demo {i + 1}" for i in range(len(demos))]
    if len(labels) != len(demos):
        raise ValueError("names must have one entry per demonstration")
    prepared = check_demonstrations(demos, labels, arm, joints)
    used = list(range(len(prepared)))
    n_j = prepared[0].n_joints
    c = float(velocity_weight)
    speeds = [estimate_velocity(p.positions) for p in prepared]  # (T_k, J) each
    if c > 0:
        series = [np.hstack([p.positions, c * v]) for p, v in zip(prepared, speeds, strict=True)]
    else:
        series = [p.positions for p in prepared]

    def fit(idx: list[int]) -> DBA | ReferenceAverage:
        model = DBA(
            n_iter=n_iter,
            radius=radius,
            downsample_hz=downsample_hz,
            refine_iter=refine_iter,
            weighting=weighting,
        )
        if averaging == "tslearn":
            from baxter_tutor.learning.reference import tslearn_dba

            return tslearn_dba(model, [series[i] for i in idx], n_j)
        return model.fit([series[i] for i in idx], sample_hz=CONTROL_HZ, distance_dims=n_j)

    model = fit(used)
    if len(used) == 2:
        outliers = _pair_report(prepared, labels)
    else:
        outliers = _outliers(model.distances_, labels, used, outlier_ratio)
    excluded: list[str] = []
    if exclude_outliers and outliers:
        drop = {o.index for o in outliers}
        keep = [i for i in used if i not in drop]
        if len(keep) < 2:
            raise LearningError(
                "excluding the outliers would leave fewer than two demonstrations",
                hint="record more demonstrations or learn without --exclude-outliers",
            )
        excluded = [labels[i] for i in sorted(drop)]
        used = keep
        model = fit(used)
    jn = prepared[0].joint_names
    bary = model.barycenter_[:, :n_j]
    spread = model.spread_[:, :n_j]
    times = np.arange(bary.shape[0]) / CONTROL_HZ
    average = Trajectory(times, bary, jn)
    velocity = model.barycenter_[:, n_j:] / c if c > 0 else estimate_velocity(bary, CONTROL_HZ)
    segments = segment_trajectory(
        average,
        primitives=ActionPrimitives(eta=eta),
        min_duration=min_duration,
        velocities=velocity,
    )
    segments = merge_pieces(
        segments, average, min_duration=min_duration, noise=PIECE_NOISE * spread
    )
    peak = np.max([np.abs(speeds[i]).max(axis=0) for i in used], axis=0)
    limit = np.minimum(peak, velocity_for(list(jn)))
    medoid = used[model.medoid_index_] if model.medoid_index_ >= 0 else used[0]
    other_pose, grippers = _robot_extras(demos, used, arm, medoid, average.n_steps)
    raw = LearnedMotion(
        trajectory=average,
        spread=spread,
        distances=model.distances_,
        names=tuple(labels),
        used=tuple(used),
        outliers=outliers,
        segments=segments,
        excluded=excluded,
        medoid=medoid,
        n_iter=model.n_iter_,
        velocity=velocity,
        other_pose=other_pose,
        grippers=grippers,
        max_speed=limit,
    )
    return project_motion(raw) if project else raw


def project_motion(raw: LearnedMotion) -> LearnedMotion:
    """``raw`` (a :func:`learn_motion` result with ``project=False``: the DBA average) with
    its trajectory projected onto its segments' ramps and holds where they are true to the
    demonstrations (``projection.fit_primitives``, within ``raw.spread`` and at most
    ``raw.max_speed``), the segments' displacements re-measured and ``projected`` set."""
    from dataclasses import replace

    tr = raw.trajectory
    q, segments, kept = fit_primitives(
        tr.positions, raw.segments, spread=raw.spread, max_speed=raw.max_speed, hz=CONTROL_HZ
    )
    return replace(
        raw,
        trajectory=Trajectory(tr.times, q, tr.joint_names),
        segments=segments,
        projected=kept,
    )


def score(
    attempt: Trajectory,
    gold: Trajectory,
    *,
    arm: str | None = None,
    joints: Sequence[str] | None = None,
    radius: float | None = None,
) -> dict[str, Any]:
    """Both RMSE definitions (rad) of ``attempt`` against ``gold``, overall and per joint.

    Over ``joints`` if given, else the joints of ``arm`` if given, else every joint both
    share. ``radius`` bounds the DTW of the aligned RMSE (``None``: exact, unconstrained).
    The dict is JSON-ready (docs/cli.md, ``score --json``).
    """
    if joints is not None:
        names = [n if "_" in n else f"{arm or 'left'}_{n}" for n in joints]
    else:
        names = [n for n in gold.joint_names if n in attempt.joint_names]
        if arm is not None:
            names = [n for n in names if n.startswith(f"{arm}_")]
    missing = [n for n in names if n not in attempt.joint_names or n not in gold.joint_names]
    if not names or missing:
        raise LearningError(
            "the attempt and the gold standard share no joint to compare"
            if not names
            else f"joints {', '.join(missing)} are missing from the attempt or the gold",
            hint="score recordings of the same arm",
        )
    a = attempt.select(names).relative()
    g = gold.select(names).relative()
    if a.n_steps < 2 or g.n_steps < 2:
        raise LearningError("cannot score a recording of fewer than two samples")
    a = uniform(a)
    g = uniform(g)
    t_pj = np.asarray(a.rmse(g, per_joint=True))
    d_pj = np.asarray(dtw_rmse(a, g, per_joint=True, radius=radius))
    return {
        "joints": list(names),
        "time_normalised_rmse": {
            "overall": float(np.sqrt(np.mean(t_pj**2))),
            "per_joint": {n: float(v) for n, v in zip(names, t_pj, strict=True)},
        },
        "dtw_rmse": {
            "overall": float(np.sqrt(np.mean(d_pj**2))),
            "per_joint": {n: float(v) for n, v in zip(names, d_pj, strict=True)},
        },
        "unit": "rad",
        "attempt_duration": round(a.duration, 4),
        "gold_duration": round(g.duration, 4),
    }
