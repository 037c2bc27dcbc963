"""Scoring a novice's performance against the task's reference motion.

The reference is the task's gold standard when the expert session was given one (a control
script or a recorded CSV), else the robot's own semantic motion, i.e. what the novice was
taught (:mod:`baxter_tutor.session.novice` decides which). A performance is scored with both
error measures of ``docs/metrics.md`` (the time-normalised RMSE and the RMSE along a DTW
alignment), overall and per subtask and per joint. To know which part of the attempt belongs
to which subtask, the attempt is aligned to the reference by DTW once; the attempt samples
matched to a subtask's reference samples are that subtask's share of the attempt. That is what
lets the robot say "in 'circle down', the shoulder s1 stayed 0.30 rad too low" even when the
novice was slower or paused between inputs. The sentences themselves are in
:mod:`baxter_tutor.tutoring.phrases`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from baxter_tutor.robot.trajectory import Trajectory

#: Below this RMSE (rad) in every subtask and joint the feedback is only praise.
GOOD_ENOUGH = 0.05


class Subtask(NamedTuple):
    """One labelled subtask of the reference motion, in reference time (s)."""

    label: str
    part: str
    start: float
    end: float


def subtasks_from_spans(spans: Sequence[Any]) -> list[Subtask]:
    """Subtasks from :class:`~baxter_tutor.robot.control_script.InputSpan` objects.

    An unlabelled input is called "input N" (1-based) and an input outside any part gets the
    part "" so the tuple stays all strings.
    """
    return [
        Subtask(
            s.label or f"input {s.index + 1}",
            s.part or "",
            float(s.start),
            float(s.end),
        )
        for s in spans
    ]


def subtask_keys(subtasks: Sequence[Subtask]) -> list[str]:
    """Unique column keys for subtasks: the label, with " #2", " #3" for repeated labels.

    The paper's hierarchy has repeating subtasks (its green boxes), so labels need not be
    unique; the tidy CSV's per-subtask columns must be.
    """
    seen: dict[str, int] = {}
    keys = []
    for s in subtasks:
        seen[s.label] = seen.get(s.label, 0) + 1
        keys.append(s.label if seen[s.label] == 1 else f"{s.label} #{seen[s.label]}")
    return keys


@dataclass(frozen=True)
class SubtaskScore:
    """Errors of the attempt samples DTW-matched to one subtask's gold samples.

    ``rmse_per_joint`` and ``mean_error`` (attempt minus gold, signed) are dicts by short
    joint name; ``n_pairs`` is the number of warping-path pairs used.
    """

    index: int
    key: str
    label: str
    part: str
    start: float
    end: float
    rmse: float
    rmse_per_joint: dict[str, float]
    mean_error: dict[str, float]
    n_pairs: int

    def to_json(self) -> dict[str, Any]:
        return {
            "index": self.index,
            "key": self.key,
            "label": self.label,
            "part": self.part,
            "start": self.start,
            "end": self.end,
            "rmse": self.rmse,
            "rmse_per_joint": dict(self.rmse_per_joint),
            "mean_error": dict(self.mean_error),
            "n_pairs": self.n_pairs,
        }


@dataclass(frozen=True)
class AttemptScore:
    """A scored performance: both RMSEs overall and per joint, and per subtask.

    ``rmse_time`` is :meth:`Trajectory.rmse`, ``rmse_dtw`` is :meth:`Trajectory.dtw_rmse`
    (computed from the same warping path the subtasks use).
    """

    rmse_time: float
    rmse_dtw: float
    rmse_time_per_joint: dict[str, float]
    rmse_dtw_per_joint: dict[str, float]
    subtasks: tuple[SubtaskScore, ...]
    side: str
    attempt_duration: float
    gold_duration: float

    def worst(self) -> tuple[SubtaskScore, str] | None:
        """The (subtask, joint) with the largest per-joint RMSE; None without subtasks."""
        if not self.subtasks:
            return None
        best = max(
            ((s, j) for s in self.subtasks for j in s.rmse_per_joint),
            key=lambda sj: sj[0].rmse_per_joint[sj[1]],
        )
        return best

    def subtask_rmse(self) -> dict[str, float]:
        """DTW-aligned RMSE per subtask key (the tidy CSV's ``rmse_dtw__<key>`` columns)."""
        return {s.key: s.rmse for s in self.subtasks}

    def replay_suggestion(self) -> int | None:
        """Index of the subtask to replay (the worst one), or None when all are good enough."""
        w = self.worst()
        if w is None or w[0].rmse_per_joint[w[1]] < GOOD_ENOUGH:
            return None
        return w[0].index

    def to_json(self) -> dict[str, Any]:
        return {
            "rmse_time": self.rmse_time,
            "rmse_dtw": self.rmse_dtw,
            "rmse_time_per_joint": dict(self.rmse_time_per_joint),
            "rmse_dtw_per_joint": dict(self.rmse_dtw_per_joint),
            "subtasks": [s.to_json() for s in self.subtasks],
            "side": self.side,
            "attempt_duration": self.attempt_duration,
            "gold_duration": self.gold_duration,
            "replay": self.replay_suggestion(),
        }


def score_attempt(
    attempt: Trajectory,
    gold: Trajectory,
    subtasks: Sequence[Subtask],
    *,
    radius: float | None = None,
) -> AttemptScore:
    """Score ``attempt`` against ``gold``; ``subtasks`` are given in gold time.

    Both trajectories are compared over their shared joints (normally one arm's seven).
    One DTW alignment (squared Euclidean over the shared joints, optional Sakoe-Chiba band
    ``radius`` as a fraction of the longer length) gives the overall DTW RMSE and the
    per-subtask errors: for the warping-path pairs ``(i, j)`` whose gold sample ``j`` lies in
    ``[start, end]`` of a subtask, the errors ``attempt[i] - gold[j]``. A subtask with no gold
    sample inside it (shorter than a sample period) uses the gold sample nearest its middle.
    """
    from baxter_tutor.learning.dtw import dtw_path

    names = [n for n in attempt.joint_names if n in gold.joint_names]
    if not names:
        raise ValueError("the attempt and the gold standard share no joint")
    a_tr, g_tr = attempt.select(names), gold.select(names)
    shorts = list(a_tr.short_names)
    side = names[0].split("_", 1)[0] if "_" in names[0] else "left"
    a, g = a_tr.positions, g_tr.positions

    time_pj = np.asarray(a_tr.rmse(g_tr, per_joint=True), dtype=float)
    rmse_time = float(a_tr.rmse(g_tr))
    path, _ = dtw_path(a, g, radius=radius)
    d = a[path[:, 0]] - g[path[:, 1]]
    dtw_pj = np.sqrt((d**2).mean(axis=0))
    rmse_dtw = float(np.sqrt((d**2).mean()))

    gold_t = g_tr.times[path[:, 1]]
    keys = subtask_keys(subtasks)
    scores: list[SubtaskScore] = []
    for k, (st, key) in enumerate(zip(subtasks, keys, strict=True)):
        if st.end < st.start:
            raise ValueError(f"subtask {st.label!r} ends ({st.end}) before it starts ({st.start})")
        mask = (gold_t >= st.start - 1e-9) & (gold_t <= st.end + 1e-9)
        if not mask.any():
            mid = 0.5 * (st.start + st.end)
            j = int(np.argmin(np.abs(g_tr.times - mid)))
            mask = path[:, 1] == j
        dk = d[mask]
        pj = np.sqrt((dk**2).mean(axis=0))
        scores.append(
            SubtaskScore(
                index=k,
                key=key,
                label=st.label,
                part=st.part,
                start=float(st.start),
                end=float(st.end),
                rmse=float(np.sqrt((dk**2).mean())),
                rmse_per_joint={j: float(v) for j, v in zip(shorts, pj, strict=True)},
                mean_error={j: float(v) for j, v in zip(shorts, dk.mean(axis=0), strict=True)},
                n_pairs=int(mask.sum()),
            )
        )
    return AttemptScore(
        rmse_time=rmse_time,
        rmse_dtw=rmse_dtw,
        rmse_time_per_joint={j: float(v) for j, v in zip(shorts, time_pj, strict=True)},
        rmse_dtw_per_joint={j: float(v) for j, v in zip(shorts, dtw_pj, strict=True)},
        subtasks=tuple(scores),
        side=side,
        attempt_duration=attempt.duration,
        gold_duration=gold.duration,
    )


def place_subtasks(
    pieces: Sequence[Trajectory],
    labels: Sequence[tuple[str, str]],
    reference: Trajectory,
) -> list[Subtask]:
    """Where each taught piece lies in ``reference``: one :class:`Subtask` per piece.

    For a reference without labelled inputs (a recorded gold CSV, or the semantic motion
    itself): the pieces (each ``(n_k, 7)``) are chained, each continuing from where the
    previous ended, and that chain is DTW-aligned to the reference once; a piece's start and
    end are the reference times its first and last samples are matched to. ``labels`` are
    ``(label, part)`` per piece. Consecutive subtasks never overlap and cover the reference.
    """
    from baxter_tutor.learning.dtw import dtw_path

    if len(pieces) != len(labels) or not pieces:
        raise ValueError("one (label, part) per piece, and at least one piece")
    names = list(reference.joint_names)
    blocks = []
    bounds = [0]
    cur = None
    for p in pieces:
        q = p.select(names).positions
        if cur is not None:
            q = q - q[0] + cur
        cur = q[-1]
        blocks.append(q)
        bounds.append(bounds[-1] + q.shape[0])
    chain = np.vstack(blocks)
    path, _ = dtw_path(chain, reference.positions)
    first = np.zeros(chain.shape[0], dtype=np.int64)
    idx, pos = np.unique(path[:, 0], return_index=True)
    first[idx] = path[pos, 1]
    times = reference.times
    out = []
    for k, (label, part) in enumerate(labels):
        start = float(times[0]) if k == 0 else float(times[first[bounds[k]]])
        last = len(labels) - 1
        end = float(times[-1]) if k == last else float(times[first[bounds[k + 1]]])
        out.append(Subtask(label, part, start, max(start, end)))
    return out
