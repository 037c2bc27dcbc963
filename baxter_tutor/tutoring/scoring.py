"""Scoring a novice's performance against the gold standard, and telling them what was off.

A performance is scored with both error measures of ``docs/metrics.md`` (the time-normalised
RMSE and the RMSE along a DTW alignment), overall and per subtask and per joint. To know which
part of the attempt belongs to which subtask, the attempt is aligned to the gold standard by
DTW once; the attempt samples matched to a subtask's gold samples are that subtask's share of
the attempt. That is what lets the robot say "in 'circle down', the shoulder s1 stayed 0.30
rad too low" even when the novice was slower or paused between inputs.

Sign words (``docs/study.md``): for the left arm s1+ lowers the arm, e1+ bends the elbow,
s0+ swings the arm outward and w1+ pitches the hand down (``/work/shared/reference``: the FK
sign check). e0, w0 and w2 are roll joints, described only as "too far ccw" (attempt angle
larger) or "too far cw" (smaller), i.e. about the joint's own axis, positive being counter-
clockwise by the right-hand rule. On the right arm s0, e0, w0, w2 are mirrored, so s0+
swings the right arm inward.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from baxter_tutor.robot.joints import JOINT_TITLES
from baxter_tutor.robot.trajectory import Trajectory

#: Below this RMSE (rad) in every subtask and joint the feedback is only praise.
GOOD_ENOUGH = 0.05

#: Signed error (attempt minus gold) words per short joint name: (positive, negative).
#: The left arm's; :func:`direction_words` mirrors the roll/swing joints for the right arm.
_WORDS: dict[str, tuple[str, str]] = {
    "s0": ("swung {x} rad too far outward", "swung {x} rad too far inward"),
    "s1": ("stayed {x} rad too low", "went {x} rad too high"),
    "e0": ("was rolled {x} rad too far ccw", "was rolled {x} rad too far cw"),
    "e1": ("was bent {x} rad too much", "stayed {x} rad too straight"),
    "w0": ("was rolled {x} rad too far ccw", "was rolled {x} rad too far cw"),
    "w1": ("pitched the hand {x} rad too far down", "pitched the hand {x} rad too far up"),
    "w2": ("was rolled {x} rad too far ccw", "was rolled {x} rad too far cw"),
}
_SPOKEN: dict[str, str] = {
    "s0": "the shoulder s0",
    "s1": "the shoulder s1",
    "e0": "the elbow e0",
    "e1": "the elbow e1",
    "w0": "the wrist w0",
    "w1": "the wrist w1",
    "w2": "the wrist w2",
}


class Subtask(NamedTuple):
    """One labelled subtask of the gold standard, in gold time (s)."""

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


def direction_words(joint: str, signed: float, side: str = "left") -> str:
    """Words for a signed error ``signed`` = attempt minus gold (rad) on ``joint`` (short name).

    >>> direction_words("s1", 0.3)
    'stayed 0.30 rad too low'
    """
    pos, neg = _WORDS[joint]
    s = signed
    if side == "right" and joint in ("s0", "e0", "w0", "w2"):
        s = -s
    return (pos if s > 0 else neg).format(x=f"{abs(signed):.2f}")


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
            "feedback": feedback(self),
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


def feedback(score: AttemptScore) -> str:
    """What the robot tells the novice after an attempt, in words.

    Names the subtask and joint with the largest RMSE. When the joint's mean error carries
    most of it (|mean| at least half the RMSE) the error has a direction and the sentence
    uses it ("stayed 0.30 rad too low"); otherwise the joint went back and forth and the
    sentence gives the RMS size. Ends by offering to replay that subtask.
    """
    w = score.worst()
    if w is None:
        return f"Overall the motion was {score.rmse_dtw:.2f} rad off the demonstration."
    st, joint = w
    rms = st.rmse_per_joint[joint]
    if rms < GOOD_ENOUGH:
        return (
            f"Well done: every subtask stayed within {GOOD_ENOUGH:.2f} rad of the demonstration "
            f"(overall {score.rmse_dtw:.3f} rad)."
        )
    mean = st.mean_error[joint]
    who = _SPOKEN.get(joint, JOINT_TITLES.get(joint, joint))
    if abs(mean) >= 0.5 * rms:
        what = direction_words(joint, mean, score.side)
    else:
        what = f"was off by about {rms:.2f} rad, back and forth"
    return f"In '{st.label}', {who} {what}. You can replay '{st.label}' to watch it again."
