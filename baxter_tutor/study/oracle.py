"""The simulated expert: answers the dialogue's questions from the intended motion.

A careful human expert who knows what the motion should be (the gold standard's labelled
control inputs) watches each segment the robot plays and says what it is. The oracle does the
same, so the paper's learning experiment (its section 4, Figure 2) runs without a person.

How it decides (docs/results.md, "The simulated expert"):

1. **Where is the segment in the intended motion?** The learned motion is aligned to the gold
   trajectory by DTW over the arm's joints. Learned sample ``i`` maps to the first gold sample
   it is matched with, so consecutive segments map onto consecutive, non-overlapping gold
   intervals. A segment the gold has no counterpart for (a nudge, an overshoot) collapses onto
   a few gold samples.
2. **Which gold input(s) does it carry?** A segment is *relevant* to a gold input when their
   gold intervals overlap and the segment moves at least one of the input's joints
   (displacement above ``min_move``) in the input's direction. Each gold input is *claimed*
   by the relevant segment that covers the largest share of it.
3. **Verdicts**, one per segment:

   - claims no input: an artefact (a nudge, a correction, a hold, a tiny or wrong-joint
     motion) -> ``unimportant``;
   - claims one input and executes it well -> its label. *Well* means it covers at least
     ``good_cover`` of the input's time span, every joint of the input moves in the right
     direction, and the displacement error is at most ``tolerance`` on every joint (for the
     input's joints ``|d - d_gold|``; for the other joints their range within the segment);
   - otherwise (covers two inputs at least ``merge_cover`` each, moves wrong joints, wrong
     directions, displacement error above ``tolerance``, or covers too little of its input)
     -> ``no``; asked for a demonstration, it re-demonstrates the claimed gold input(s) from
     the requested start pose with exactly the gold rates and durations (an inline control
     script), then names it.

Labels are given either directly at the first question (the protocol's shortcut) or as
``yes`` then the label, alternating deterministically so both paths are exercised. When the
gold input's part is not the dialogue's current part the label is written ``Part: label``.

No UI imports: this is core code (the transcript runner and the experiment drive it).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from baxter_tutor.dialogue import (
    DEFAULT_STILL_THRESHOLD,
    Ask,
    ExpertDialogue,
    RequestDemonstration,
    normalize_label,
)
from baxter_tutor.dialogue.answers import combined_label, label_components
from baxter_tutor.dialogue.machine import SegmentLike
from baxter_tutor.robot.control_script import (
    ControlInput,
    ControlScript,
    InputSpan,
    Wait,
    parse_control_script,
    run_control_script,
)
from baxter_tutor.robot.joints import (
    CONTROL_HZ,
    LOWER,
    SHORT_NAMES,
    UPPER,
    VELOCITY,
    Side,
    joint_names,
)
from baxter_tutor.robot.trajectory import Trajectory
from baxter_tutor.study.experts import (
    DEFAULT_SKILL,
    REDEMONSTRATION,
    ErrorRates,
    habit_gain,
    redemonstration_lines,
)

#: Largest displacement error (rad, any joint) of a segment that the expert still accepts.
#: 0.1 rad is about 6 degrees: at the hand of an outstretched arm (about 1 m) some 10 cm,
#: which a person watching the motion sees.
DEFAULT_TOLERANCE = 0.1
#: A joint moves in a segment when its net displacement exceeds this (rad).
DEFAULT_MIN_MOVE = 0.05
#: A good segment covers at least this fraction of its gold input's time span.
DEFAULT_GOOD_COVER = 0.7
#: A segment covering at least this fraction of two gold inputs merges them.
DEFAULT_MERGE_COVER = 0.5
#: A fragment making at least this fraction of a gold input's motion is a substantial part of
#: it (one that may carry the input's re-demonstration); less is a lead-in or a tail.
SUBSTANTIAL = 0.25
#: Slowest joint rate (rad/s) a re-demonstration uses; a joint needing less is left alone.
MIN_RATE = 1e-3

Verdict = Literal["label", "unimportant", "redo", "continue"]


@dataclass(frozen=True)
class GoldInput:
    """One labelled control input of the gold standard, where it lies in the gold motion.

    ``displacement`` shape ``(7,)``: gold pose at ``end`` minus at ``start`` (rad), s0..w2.
    """

    index: int
    label: str
    part: str | None
    rates: dict[str, float]
    duration: float
    start: float
    end: float
    displacement: np.ndarray

    @property
    def joints(self) -> tuple[str, ...]:
        return tuple(self.rates)


@dataclass(frozen=True)
class Decision:
    """What the oracle says about one segment, and why.

    ``inputs`` are the gold input indices the segment carries (empty for ``unimportant``);
    ``direct`` says whether a label is given straight at the first question; ``error`` is
    the displacement error (rad) against the claimed input(s), ``cover`` the fraction of each
    claimed input's time span the segment covers.
    """

    segment_index: int
    verdict: Verdict
    inputs: tuple[int, ...]
    reason: str
    direct: bool = False
    error: float | None = None
    cover: tuple[float, ...] = ()

    def to_json(self) -> dict[str, object]:
        return {
            "segment": self.segment_index,
            "verdict": self.verdict,
            "inputs": list(self.inputs),
            "reason": self.reason,
            "direct": self.direct,
            "error": None if self.error is None else round(self.error, 5),
            "cover": [round(c, 3) for c in self.cover],
        }


@dataclass
class _Coverage:
    """Where the asked segments lie in the intended motion (:meth:`OracleExpert._coverage`).

    ``cover[si, k]``: the fraction of gold input ``k``'s span segment ``si`` covers;
    ``share[si, k]``: the fraction of the input's motion it makes, the input's way;
    ``disps``/``ranges``: each segment's net displacement and per-joint range, ``(7,)``.
    """

    lt: Trajectory
    segs: list[SegmentLike]
    cover: np.ndarray
    share: np.ndarray
    disps: list[np.ndarray]
    ranges: list[np.ndarray]

    @property
    def relevant(self) -> np.ndarray:
        return self.share > 0


def _still_threshold(dialogue: ExpertDialogue) -> float:
    """The dialogue's skip threshold (s): its segments still and shorter are not asked about."""
    value = getattr(dialogue, "still_threshold", None)
    if value is None:
        value = getattr(dialogue, "_still_threshold", DEFAULT_STILL_THRESHOLD)
    return float(value if value is not None else DEFAULT_STILL_THRESHOLD)


def _seg_key(segments: Sequence[SegmentLike]) -> tuple[tuple[int, float, float], ...]:
    return tuple((int(s.index), float(s.start), float(s.end)) for s in segments)


def _fmt_rate(name: str, rate: float) -> str:
    return f"{name}{'+' if rate > 0 else '-'}{abs(rate):g}"


def _fmt_duration(d: float) -> str:
    return f"{d:.6g}s"


class OracleExpert:
    """A careful expert who knows the intended motion and answers the dialogue from it.

    Parameters
    ----------
    gold_script : ControlScript
        The intended motion as labelled control inputs (the gold standard).
    gold : Trajectory, shape ``(n_gold, >=7)``
        The gold trajectory (``run_control_script(gold_script)``); its arm joints are used.
    learned : Trajectory, shape ``(n_steps, 7)``
        The learned motion the dialogue is about (aligned to ``gold`` once, here).
    arm : "left" | "right"
        The arm of both motions.
    tolerance, min_move, good_cover, merge_cover : float
        Decision thresholds (module constants document them).
    skill : float or None
        The expert's own skill on the gamepad (0-1): every re-demonstration is made through
        the simulated experts' error model at this skill
        (:func:`baxter_tutor.study.experts.redemonstration_lines`, rates ``redo_rates``),
        from the pose the dialogue asks to start from. None: an idealised expert whose
        re-demonstrations are exactly what they mean (for tests of the decisions only).
    redo_rates : ErrorRates
        The error model of a single-subtask re-demonstration.
    seed : int
        The expert's seed (:func:`baxter_tutor.study.experts.simulate_expert`): their habits
        (stick deflection) and, with the segment index, each re-demonstration's draws.
    correct_offsets : bool
        Re-demonstrations bring the input's joints to the gold pose at the input's end (True,
        a careful person watching the arm) or repeat the gold rates from wherever the arm is.
    """

    def __init__(
        self,
        gold_script: ControlScript,
        gold: Trajectory,
        *,
        learned: Trajectory,
        arm: Side = "left",
        tolerance: float = DEFAULT_TOLERANCE,
        min_move: float = DEFAULT_MIN_MOVE,
        good_cover: float = DEFAULT_GOOD_COVER,
        merge_cover: float = DEFAULT_MERGE_COVER,
        correct_offsets: bool = True,
        skill: float | None = DEFAULT_SKILL,
        redo_rates: ErrorRates = REDEMONSTRATION,
        seed: int = 0,
    ) -> None:
        if tolerance <= 0 or min_move <= 0:
            raise ValueError("tolerance and min_move must be positive")
        self.gold_script = gold_script
        self.arm: Side = arm
        self.tolerance = float(tolerance)
        self.min_move = float(min_move)
        self.good_cover = float(good_cover)
        self.merge_cover = float(merge_cover)
        self.correct_offsets = bool(correct_offsets)
        if skill is not None and not 0.0 <= float(skill) <= 1.0:
            raise ValueError(f"skill must be in [0, 1], got {skill!r}")
        self.skill = None if skill is None else float(skill)
        self.redo_rates = redo_rates
        self.seed = int(seed)
        self._names = tuple(joint_names(arm))
        self.gold = gold.select(list(self._names)).relative()
        _, spans = run_control_script(gold_script)
        self.inputs: tuple[GoldInput, ...] = self._gold_inputs(gold_script, spans)
        self._learned = learned
        self._map = self._align(learned)
        self._plans: dict[tuple[object, ...], dict[int, Decision]]
        self._plans = {}

    # ------------------------------------------------------------------ set-up
    def _gold_inputs(self, script: ControlScript, spans: list[InputSpan]) -> tuple[GoldInput, ...]:
        out = []
        for inp, span in zip(script.inputs, spans, strict=True):
            disp = self.gold.at(span.end) - self.gold.at(span.start)
            label = inp.label or f"motion {span.index + 1}"
            out.append(
                GoldInput(
                    index=span.index,
                    label=label,
                    part=inp.part,
                    rates=dict(inp.rates),
                    duration=inp.duration,
                    start=span.start,
                    end=span.end,
                    displacement=np.asarray(disp, dtype=float),
                )
            )
        return tuple(out)

    def _align(self, learned: Trajectory) -> np.ndarray:
        """Gold time (s) matched to each learned sample: shape ``(n_steps,)``, non-decreasing."""
        from baxter_tutor.learning.dtw import dtw_path

        a = learned.select(list(self._names)).positions
        b = self.gold.positions
        path, _ = dtw_path(a, b)
        first = np.full(a.shape[0], -1, dtype=np.int64)
        # the path is sorted by learned index; the first pair of each i has the smallest j
        idx, pos = np.unique(path[:, 0], return_index=True)
        first[idx] = path[pos, 1]
        return self.gold.times[first]

    def _mapping_for(self, learned: Trajectory) -> np.ndarray:
        if learned is self._learned:
            return self._map
        self._learned = learned
        self._map = self._align(learned)
        self._plans = {}
        return self._map

    # ------------------------------------------------------------------ the plan
    def plan(
        self,
        learned: Trajectory,
        segments: Sequence[SegmentLike],
        *,
        still_threshold: float = DEFAULT_STILL_THRESHOLD,
    ) -> dict[int, Decision]:
        """The decision for every segment the dialogue will ask about (by segment index),
        made looking at all of them. Segments the dialogue skips (still and shorter than
        ``still_threshold``, as :class:`ExpertDialogue` does) get no decision and claim no
        input. Deterministic: the same learned motion and segments give the same plan.

        Three steps: where each segment lies in the intended motion (:meth:`_coverage`),
        which segment carries each gold input (:meth:`_claims`), and the verdicts
        (:meth:`_verdicts`).
        """
        gmap = self._mapping_for(learned)
        key = (id(learned), _seg_key(segments), float(still_threshold))
        if key in self._plans:
            return self._plans[key]
        segs = [
            s
            for s in segments
            if not (all(int(c) == 2 for c in s.classes) and s.end - s.start < still_threshold)
        ]
        cov = self._coverage(learned.select(list(self._names)), gmap, segs)
        claims, owner, continued = self._claims(cov)
        decisions = self._verdicts(cov, claims, owner, continued)
        self._plans[key] = decisions
        return decisions

    def _coverage(self, lt: Trajectory, gmap: np.ndarray, segs: list[SegmentLike]) -> _Coverage:
        """Per asked segment and gold input: the share of the input's span the segment
        covers and of the input's motion it makes (the input's way)."""
        n_in, n_seg = len(self.inputs), len(segs)
        cover = np.zeros((n_seg, n_in))
        share = np.zeros((n_seg, n_in))
        disps: list[np.ndarray] = []
        ranges: list[np.ndarray] = []
        for si, s in enumerate(segs):
            g0 = float(np.interp(s.start, lt.times, gmap))
            g1 = float(np.interp(s.end, lt.times, gmap))
            disps.append(lt.at(s.end) - lt.at(s.start))
            ranges.append(np.ptp(lt.slice(s.start, s.end).positions, axis=0))
            for k, gi in enumerate(self.inputs):
                lo, hi = max(g0, gi.start), min(g1, gi.end)
                if hi <= lo:
                    continue
                cover[si, k] = (hi - lo) / max(gi.end - gi.start, 1e-9)
                # The part of the segment that DTW maps into this input: how much of the
                # input's motion does it make, the input's way? (The whole segment's net
                # displacement would miss a segment holding a whole circle, net zero.)
                t_in = lt.times[(gmap >= lo) & (gmap <= hi)]
                t_in = t_in[(t_in >= s.start) & (t_in <= s.end)]
                if t_in.size < 2:
                    continue
                d_in = lt.at(float(t_in[-1])) - lt.at(float(t_in[0]))
                best = 0.0
                for j in gi.rates:
                    q = SHORT_NAMES.index(j)
                    if abs(d_in[q]) > self.min_move and abs(gi.displacement[q]) > 1e-9:
                        best = max(best, float(d_in[q] / gi.displacement[q]))
                share[si, k] = best
        return _Coverage(lt, segs, cover, share, disps, ranges)

    def _problems(
        self, cov: _Coverage, si: int, k: int, last: int | None = None
    ) -> tuple[list[str], float]:
        """Why segments ``si`` to ``last`` (default ``si``: one segment) are not a good
        execution of input ``k`` alone (empty: they are)."""
        last = si if last is None else last
        gi = self.inputs[k]
        t0, t1 = float(cov.segs[si].start), float(cov.segs[last].end)
        d = cov.lt.at(t1) - cov.lt.at(t0)
        rng = cov.ranges[si] if last == si else np.ptp(cov.lt.slice(t0, t1).positions, axis=0)
        covered = float(cov.cover[si : last + 1, k].sum())
        err = self._error(d, rng, gi.displacement, set(gi.joints))
        out = []
        if covered < self.good_cover:
            out.append(f"covers only {covered:.0%} of it")
        wrong = [
            j
            for j, rate in gi.rates.items()
            if not (
                abs(d[SHORT_NAMES.index(j)]) > self.min_move
                and np.sign(d[SHORT_NAMES.index(j)]) == np.sign(rate)
            )
        ]
        if wrong:
            out.append(f"{', '.join(wrong)} not moved the right way")
        if err > self.tolerance:
            out.append(f"displacement error {err:.3f} rad > {self.tolerance:g}")
        # Where the arm ends matters too: the input's joints must end near the intended
        # pose (an offset left by earlier inputs shows here, and a redo can fix it).
        q_end = cov.lt.at(t1)
        g_end = self.gold.at(gi.end)
        off = max(abs(q_end[SHORT_NAMES.index(j)] - g_end[SHORT_NAMES.index(j)]) for j in gi.joints)
        if off > self.tolerance:
            out.append(f"ends {off:.3f} rad from the intended pose")
        others = [
            j
            for j in range(len(self.inputs))
            for x in range(si, last + 1)
            if j != k and cov.relevant[x, j] and cov.cover[x, j] >= self.merge_cover
        ]
        if others:
            names = ", ".join(dict.fromkeys(repr(self.inputs[j].label) for j in others))
            out.append("it also carries " + names)
        return out, err

    def _claims(
        self, cov: _Coverage
    ) -> tuple[dict[int, list[int]], dict[int, int], dict[int, int]]:
        """Which segment carries each gold input: ``(claims per segment, owner per input,
        continued)``; ``continued`` maps a segment to the input it finishes.

        Each gold input is claimed by one relevant segment, in input order and never by a
        segment before the previous input's: the one that executes it well (the best
        covering, if several do); else, when two consecutive segments together execute it
        well (an input the segmentation cut in two), the first, and the second is its
        ``continue``; else the first that makes a substantial part of it (share >=
        SUBSTANTIAL), preferring one that carries no other input yet, so that the
        re-demonstration starts where the input should start and as few inputs as possible
        are merged into one demonstration; else the first relevant one. The input's other
        fragments are then unimportant: it has been shown whole.
        """
        claims: dict[int, list[int]] = {si: [] for si in range(len(cov.segs))}
        owner: dict[int, int] = {}
        continued: dict[int, int] = {}
        floor = 0
        for k in range(len(self.inputs)):
            cands = [int(si) for si in np.flatnonzero(cov.relevant[:, k]) if si >= floor]
            if not cands:
                continue
            goods = [si for si in cands if not claims[si] and not self._problems(cov, si, k)[0]]
            pairs = [
                si
                for si in cands
                if si + 1 in cands
                and not claims[si]
                and si + 1 not in continued
                and not self._problems(cov, si, k, si + 1)[0]
            ]
            big = [si for si in cands if cov.share[si, k] >= SUBSTANTIAL]
            free = [si for si in big if not claims[si]]
            if goods:
                best = max(goods, key=lambda si: cov.cover[si, k])
            elif pairs:
                best = pairs[0]
                continued[best + 1] = k
            elif free:
                best = free[0]
            elif big:
                best = big[0]
            else:
                best = cands[0]
            claims[best].append(k)
            owner[k] = best
            floor = best + (1 if best + 1 in continued else 0)
        return claims, owner, continued

    def _verdicts(
        self,
        cov: _Coverage,
        claims: dict[int, list[int]],
        owner: dict[int, int],
        continued: dict[int, int],
    ) -> dict[int, Decision]:
        """One decision per asked segment from the claims (unimportant, label, redo or
        continue)."""
        decisions: dict[int, Decision] = {}
        n_labels = 0
        for si, s in enumerate(cov.segs):
            ks = sorted(claims[si])
            if si in continued:
                k = continued[si]
                decisions[s.index] = Decision(
                    s.index,
                    "continue",
                    (k,),
                    f"the rest of '{self.inputs[k].label}', which segment "
                    f"{cov.segs[owner[k]].index} starts: together they execute it well",
                    cover=(float(cov.cover[si, k]),),
                )
                continue
            if not ks:
                decisions[s.index] = Decision(
                    s.index, "unimportant", (), self._unclaimed_reason(cov, si, owner)
                )
                continue
            covs = tuple(float(cov.cover[si, k]) for k in ks)
            if len(ks) > 1:
                gold_d = sum((self.inputs[k].displacement for k in ks), np.zeros(7))
                in_joints = {j for k in ks for j in self.inputs[k].joints}
                err = self._error(cov.disps[si], cov.ranges[si], gold_d, in_joints)
                names = ", ".join(f"'{self.inputs[k].label}'" for k in ks)
                decisions[s.index] = Decision(
                    s.index,
                    "redo",
                    tuple(ks),
                    f"merges gold inputs {names}",
                    error=err,
                    cover=covs,
                )
                continue
            gi = self.inputs[ks[0]]
            pair = si + 1 if continued.get(si + 1) == ks[0] else None
            why, err = self._problems(cov, si, ks[0], pair)
            if why:
                decisions[s.index] = Decision(
                    s.index,
                    "redo",
                    (ks[0],),
                    f"badly executed '{gi.label}': " + "; ".join(why),
                    error=err,
                    cover=covs,
                )
                continue
            decisions[s.index] = Decision(
                s.index,
                "label",
                (ks[0],),
                f"matches '{gi.label}' (error {err:.3f} rad, covers {covs[0]:.0%})",
                direct=n_labels % 2 == 0,
                error=err,
                cover=covs,
            )
            n_labels += 1
        return decisions

    def _unclaimed_reason(self, cov: _Coverage, si: int, owner: dict[int, int]) -> str:
        part_of = [k for k in range(len(self.inputs)) if cov.relevant[si, k] and k in owner]
        if part_of:
            k = max(part_of, key=lambda k: cov.share[si, k])
            return (
                f"a fragment of '{self.inputs[k].label}', which segment "
                f"{cov.segs[owner[k]].index} carries"
            )
        return self._artefact_reason(cov.disps[si], cov.ranges[si])

    def _error(
        self, d: np.ndarray, rng: np.ndarray, gold_d: np.ndarray, in_joints: set[str]
    ) -> float:
        """Max over joints: displacement error on the input's joints, range on the others."""
        errs = []
        for j, name in enumerate(SHORT_NAMES):
            if name in in_joints:
                errs.append(abs(d[j] - gold_d[j]))
            else:
                errs.append(max(abs(d[j] - gold_d[j]), rng[j]))
        return float(max(errs))

    def _artefact_reason(self, d: np.ndarray, rng: np.ndarray) -> str:
        moved = [SHORT_NAMES[j] for j in range(7) if rng[j] > self.min_move]
        if not moved:
            return "no joint moves enough to matter (a hold or a tiny motion)"
        return f"{', '.join(moved)} moved where the intended motion has no such input"

    def decision_for(self, dialogue: ExpertDialogue) -> Decision:
        """The plan's decision for the segment the dialogue is asking about now."""
        seg = dialogue.current_segment
        if seg is None:
            raise ValueError("the dialogue is not asking about a segment")
        return self.plan(
            dialogue.learned_trajectory,
            dialogue.segments,
            still_threshold=_still_threshold(dialogue),
        )[seg.index]

    # ------------------------------------------------------------------ answers
    def label_for(self, decision: Decision) -> tuple[str, str | None]:
        """The label (and the part it belongs to) the expert gives for a decision."""
        ins = [self.inputs[k] for k in decision.inputs]
        return combined_label([i.label for i in ins]), ins[0].part

    def _label_text(self, decision: Decision, dialogue: ExpertDialogue) -> str:
        label, part = self.label_for(decision)
        parts = {normalize_label(p): p for p in dialogue.hierarchy.parts}
        target = dialogue.current_part
        if part is not None and normalize_label(part) in parts:
            target = parts[normalize_label(part)]
        # A label holding ':' ("circle: up") must carry its part, or its head would be read
        # as a part name.
        if ":" in label or normalize_label(target) != normalize_label(dialogue.current_part):
            return f"{target}: {label}"
        return label

    def demonstration_lines(
        self, decision: Decision, start_pose: np.ndarray | None = None
    ) -> list[str]:
        """The inline control script (``script`` .. ``end``, no start line) that re-demonstrates
        the decision's gold inputs, with the gold waits between them.

        Each input drives the gold input's joints for the gold input's time. Without
        ``start_pose`` (or with ``correct_offsets=False``) at the gold rates: the gold
        displacement from wherever the arm is. With ``start_pose`` (7 angles, where the
        recording starts) at the rates that bring those joints to the gold pose at the input's
        end, as a person watching the arm stops when it is where it should be: an offset the
        earlier pieces left on those joints is corrected (rates within the velocity limits; a
        joint already at its target is not pushed).
        """
        ks = list(decision.inputs)
        if not ks:
            raise ValueError("nothing to demonstrate for an unimportant segment")
        steps = self.gold_script.steps
        where = [i for i, st in enumerate(steps) if isinstance(st, ControlInput)]
        first, last = where[ks[0]], where[ks[-1]]
        aim = start_pose is not None and self.correct_offsets
        q = None if start_pose is None else np.array(start_pose, dtype=float)
        q0 = None if q is None else np.clip(q.copy(), LOWER, UPPER)
        body = ["script"]
        k = ks[0]
        for st in steps[first : last + 1]:
            if isinstance(st, Wait):
                body.append(f"wait {_fmt_duration(st.duration)}")
                continue
            rates = dict(st.rates)
            if aim:
                assert q is not None
                target = self.gold.at(self.inputs[k].end)
                periods = max(1, round(st.duration * CONTROL_HZ))
                span = periods / CONTROL_HZ
                rates = {}
                for j in st.rates:
                    i = SHORT_NAMES.index(j)
                    limit = float(VELOCITY[i]) * 0.999
                    r = float(np.clip((target[i] - q[i]) / span, -limit, limit))
                    if abs(r) >= MIN_RATE:
                        rates[j] = r
                        q[i] += r * span
            k += 1
            if rates:
                tokens = " ".join(_fmt_rate(j, r) for j, r in rates.items())
                body.append(f"{tokens} {_fmt_duration(st.duration)}")
            else:  # every joint already where the input should bring it
                body.append(f"wait {_fmt_duration(st.duration)}")
        body.append("end")
        if self.skill is None:
            return body
        # What the expert means, then what they actually push at their skill.
        pose = q0 if q0 is not None else self.gold.at(self.inputs[ks[0]].start)
        head = [f"arm {self.arm}", "start " + " ".join(repr(float(x)) for x in pose)]
        meant = parse_control_script("\n".join(head + body[1:-1]) + "\n")
        done = redemonstration_lines(
            meant,
            skill=self.skill,
            seed=self.seed * 1000 + int(decision.segment_index),
            rates=self.redo_rates,
            gain=habit_gain(self.seed, self.skill),
        )
        return ["script", *done, "end"]

    def respond(self, effect: Ask | RequestDemonstration, dialogue: ExpertDialogue) -> list[str]:
        """The transcript lines that answer ``effect`` (the pending question of ``dialogue``).

        - ``Ask`` awaiting a judgement: ``unimportant``, ``no``, ``yes`` or the label itself;
        - ``Ask`` awaiting a label: the label (``Part: label`` when the part changes);
        - ``Ask`` awaiting a confirmation (docs/dialogue.md): ``yes``;
        - ``Ask`` awaiting a demonstration: ``[]`` — the demonstration answers the
          ``RequestDemonstration`` that the dialogue emits with it;
        - ``RequestDemonstration``: the ``script`` .. ``end`` lines (started from its pose).
        """
        decision = self.decision_for(dialogue)
        if isinstance(effect, RequestDemonstration):
            return self.demonstration_lines(decision, effect.start_pose)
        if effect.awaiting == "demonstration":
            return []
        if effect.awaiting == "label":
            return [self._label_text(decision, dialogue)]
        if effect.awaiting == "confirmation":
            # A gold label given again to a motion that does not match the first (or a new
            # part): the gold names it so, so keep it under that name.
            return ["yes"]
        if decision.verdict == "unimportant":
            return ["unimportant"]
        if decision.verdict == "continue":
            return ["continue"]
        if decision.verdict == "redo":
            return ["no"]
        return [self._label_text(decision, dialogue)] if decision.direct else ["yes"]

    def answer_pending(self, dialogue: ExpertDialogue) -> list[str]:
        """The lines answering whatever ``dialogue`` is waiting for now (loop-style driving)."""
        ask = dialogue.pending
        if ask is None:
            return []
        if ask.awaiting == "demonstration":
            req = next(e for e in dialogue.prompt_effects() if isinstance(e, RequestDemonstration))
            return self.demonstration_lines(self.decision_for(dialogue), req.start_pose)
        return self.respond(ask, dialogue)

    # ------------------------------------------------------------------ running it
    def _default_parts(self) -> tuple[str, ...]:
        return tuple(self.gold_script.parts) or ("Hello", "Please")

    def demonstration_trajectory(self, lines: Sequence[str], start_pose: np.ndarray) -> Trajectory:
        """Run ``script`` .. ``end`` lines from ``start_pose`` (7 angles) as the transcript
        runner does: the body after an ``arm`` and ``start`` line, integrated at 100 Hz."""
        body = [ln for ln in lines if ln.strip() not in ("script", "end")]
        pose = np.clip(np.asarray(start_pose, dtype=float), LOWER, UPPER)
        head = [f"arm {self.arm}", "start " + " ".join(repr(float(x)) for x in pose)]
        script = parse_control_script("\n".join(head + body) + "\n")
        traj, _ = run_control_script(script, hz=CONTROL_HZ)
        return traj

    def _feed(
        self, dialogue: ExpertDialogue, lines: list[str], out: list[str], comments: bool
    ) -> None:
        ask = dialogue.pending
        assert ask is not None
        if comments and ask.awaiting == "judgement":
            d = self.decision_for(dialogue)
            out.append(f"# segment {d.segment_index}: {d.verdict} - {d.reason}")
        if lines and lines[0] == "script":
            req = next(e for e in dialogue.prompt_effects() if isinstance(e, RequestDemonstration))
            traj = self.demonstration_trajectory(lines, req.start_pose)
            out.extend(lines)
            dialogue.demonstration(traj)
            return
        for ln in lines:
            out.append(ln)
            dialogue.answer(ln)

    def _run(
        self,
        learned: Trajectory,
        segments: Sequence[SegmentLike],
        task: str,
        parts: Sequence[str],
        comments: bool,
    ) -> tuple[ExpertDialogue, list[str]]:
        self._mapping_for(learned)
        dialogue = ExpertDialogue(learned, segments, task=task, parts=parts)
        dialogue.start()
        out: list[str] = []
        limit = 10 * (len(list(segments)) + 1)
        while not dialogue.finished:
            limit -= 1
            if limit < 0:  # pragma: no cover - a bug guard, never expected
                raise RuntimeError("the oracle dialogue does not finish")
            lines = self.answer_pending(dialogue)
            self._feed(dialogue, lines, out, comments)
        return dialogue, out

    def run_dialogue(
        self,
        learned: Trajectory,
        segments: Sequence[SegmentLike],
        *,
        task: str = "Hello, please",
        parts: Sequence[str] | None = None,
    ) -> ExpertDialogue:
        """Run the whole dialogue on ``learned``/``segments`` and return it finished."""
        parts = self._default_parts() if parts is None else parts
        return self._run(learned, segments, task, parts, comments=False)[0]

    def transcript_for(
        self,
        learned: Trajectory,
        segments: Sequence[SegmentLike],
        *,
        task: str = "Hello, please",
        parts: Sequence[str] | None = None,
        comments: bool = False,
    ) -> list[str]:
        """The whole transcript (answers, ``script`` .. ``end`` blocks) the oracle gives, made
        by running the dialogue to its end. With ``comments`` each judgement is preceded by a
        ``# segment i: verdict - reason`` line (transcripts skip ``#`` lines)."""
        parts = self._default_parts() if parts is None else parts
        return self._run(learned, segments, task, parts, comments)[1]


def default_oracle(learned: Trajectory, arm: Side = "left", **kwargs: Any) -> OracleExpert:
    """An oracle for the bundled gold standard "Hello, please"."""
    from baxter_tutor.data import gold_trajectory, load_gold_script

    return OracleExpert(load_gold_script(), gold_trajectory(), learned=learned, arm=arm, **kwargs)


def oracle_for_session(session: Any, **kwargs: Any) -> OracleExpert:
    """The simulated expert for an expert session's own task: it answers from the gold
    standard stored with the session (``ExpertSession.gold``), which must be a control
    script (the intended motion as labelled inputs)."""
    from baxter_tutor.common.errors import BaxterTutorError

    gold = session.gold
    if gold is None or gold.script is None:
        what = "no gold standard" if gold is None else "a recorded (CSV) gold standard"
        raise BaxterTutorError(
            f"the simulated expert answers from the task's intended motion, and expert "
            f"session '{session.name}' has {what}",
            hint="create the session with --gold FILE.ctl: the intended motion as a "
            "labelled control script (docs/control-scripts.md)",
        )
    return OracleExpert(
        gold.script,
        gold.trajectory,
        learned=session.dialogue.learned_trajectory,
        arm=session.side,
        **kwargs,
    )


def complete_expert_session(session: Any, oracle: OracleExpert | None = None) -> None:
    """Answer every question an open expert session has left with the simulated expert.

    ``session`` is an :class:`~baxter_tutor.session.expert.ExpertSession`; every answer and
    demonstration goes through it, so it is journalled like a person's. ``oracle`` defaults to
    :func:`oracle_for_session` (the session's own gold standard). This is what the app uses to make
    a finished expert session when a novice session needs one and there is none.
    """
    if oracle is None:
        oracle = oracle_for_session(session)
    while not session.finished:
        lines = oracle.answer_pending(session.dialogue)
        if not lines:  # pragma: no cover - the oracle always answers
            return
        if lines[0] == "script":
            req = next(
                e for e in session.dialogue.prompt_effects() if isinstance(e, RequestDemonstration)
            )
            session.feed_demonstration(oracle.demonstration_trajectory(lines, req.start_pose))
            continue
        for line in lines:
            session.feed_answer(line)


__all__ = [
    "SUBSTANTIAL",
    "combined_label",
    "complete_expert_session",
    "label_components",
    "DEFAULT_GOOD_COVER",
    "DEFAULT_MERGE_COVER",
    "DEFAULT_MIN_MOVE",
    "DEFAULT_TOLERANCE",
    "Decision",
    "GoldInput",
    "OracleExpert",
    "default_oracle",
    "oracle_for_session",
]
