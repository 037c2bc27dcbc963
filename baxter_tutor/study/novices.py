"""Simulated novices for the teaching study: one model for both conditions.

A simulated novice acts only on what it was shown and what it did. It has **no condition**:
the two groups of the paper's section 5 differ in what the robot presents (the tutoring's
``PRESENTATIONS``: labelled subtasks, or the whole motion; labels or joint instructions at the
retention test), and every parameter (:class:`NoviceModel`) is the same for everybody. What a
simulated study finds is therefore what these stated mechanisms produce from that material;
it cannot confirm or refute the paper, which was about people (docs/study.md).

The mechanisms, in the order a novice meets them:

**Perception** (:func:`perceive`). Each playback the novice watches (the trajectory the robot
actually played) is seen as a sequence of *moves*: stretches where the same joints move the
same way. A joint is seen moving above :attr:`NoviceModel.seen_speed`; a stretch shorter than
:attr:`NoviceModel.min_event` is merged into its neighbour. Each viewing estimates each move's
duration and speeds with Weber noise (:attr:`weber_time`, :attr:`weber_speed`); the novice
keeps the running mean over viewings, so watching again makes the memory more precise.

**Chunks.** A playback shown as one unit with a label (a labelled subtask) is one chunk, and
the label is its cue. A playback with more moves than the novice can take in at once
(:attr:`capacity`, Cowan's four chunks) and no label is cut by the novice into chunks of
``capacity`` consecutive moves, without cues. Each viewing of a unit of ``L`` moves adds an
encoding of weight ``min(1, capacity / L)`` to each of its chunks.

**Memory** (ACT-R's base-level learning, as in Pavlik and Anderson's models of practice and
forgetting). A chunk's activation at time ``t`` is ``ln(sum_j w_j (t - t_j) ** -decay)`` plus
a person's offset, plus :attr:`cue_strength` when the chunk's cue (its label) is in front of
the novice at recall (their notes on day 1, the instructions at retention: encoding
specificity). It is retrieved with probability ``1 / (1 + exp((threshold - A) / noise))``,
all its moves together or none. Every retrieval in a practice attempt is another encoding
(the testing effect). Time between the two days is scaled by :attr:`gap_scale`.

**Replays.** After the demonstration and after each practice attempt, the novice asks to see
again the unit holding its weakest chunk while it judges (with noise) that it would recall
that chunk less likely than :attr:`replay_target` in :attr:`jol_horizon` seconds, up to
:attr:`max_views` viewings of a unit. The same rule in both conditions.

**Instructions at retention.** A line that names a chunk's cue (a label) boosts that chunk. A
line in the robot's joint words ("Move s1 down, e0 rolls cw": the handout's vocabulary) says
which joints to move which way: the novice uses a recalled move with those joints and signs
if it has one next in order, else does what the line says for the typical duration and speed
it saw ("vague"). A chunk not retrieved and not described by any line is skipped.

**Motor control.** A recalled move is executed with the remembered duration and speeds times
``1 + N(0, sigma)`` (``sigma`` shrinks with self-reported proficiency and practice, grows over
the gap), after a hesitation; a slip pushes a wrong joint. Attempts are control scripts run at
100 Hz from the start pose by :func:`~baxter_tutor.robot.control_script.run_control_script`.

Every random choice comes from ``numpy.random.default_rng([seed, crc32(participant), ...])``.
"""

from __future__ import annotations

import math
import re
import zlib
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from baxter_tutor.robot.control_script import ControlInput, ControlScript, Wait, run_control_script
from baxter_tutor.robot.joints import LOWER, SHORT_NAMES, TASK_JOINTS, UPPER, VELOCITY, Side
from baxter_tutor.robot.trajectory import Trajectory

#: The paper's mean self-reported joystick proficiency per group (5-point Likert): reported,
#: never drawn from (:func:`draw_proficiency`).
PAPER_PROFICIENCY: dict[str, float] = {"control": 3.13, "semantic": 2.51}
#: The mean over its 38 participants, which random assignment draws both groups from.
POOLED_PROFICIENCY = (20 * PAPER_PROFICIENCY["semantic"] + 18 * PAPER_PROFICIENCY["control"]) / 38


@dataclass(frozen=True)
class NoviceModel:
    """Every parameter of the simulated novice, shared by both conditions.

    :data:`PARAMETER_SOURCES` says, for each field, where its value comes from or that it is
    an assumption; :func:`assumptions` prints them beside every result.
    """

    # perception
    seen_speed: float = 0.05  #: rad/s: slower joint motion is not seen as moving
    min_event: float = 0.3  #: s: a shorter stretch is merged into its neighbour
    weber_time: float = 0.15  #: relative sd of one viewing's estimate of a duration
    weber_speed: float = 0.10  #: relative sd of one viewing's estimate of a speed
    # memory
    capacity: int = 4  #: chunks taken in per viewing (Cowan's working-memory capacity)
    decay: float = 0.5  #: ACT-R base-level decay d
    threshold: float = -3.2  #: retrieval threshold tau (activation units)
    noise: float = 0.4  #: activation noise s (logistic scale)
    cue_strength: float = 1.0  #: activation added when a chunk's cue is present at recall
    gap_scale: float = 0.025  #: factor on the time between the two days (psychological time)
    person_sd: float = 0.3  #: sd of a person's activation offset (how well they learn)
    practice_weight: float = 1.0  #: encoding weight of a retrieval during a practice attempt
    # replays
    replay_target: float = 0.85  #: replays until recall in jol_horizon is judged this likely
    jol_horizon: float = 600.0  #: s ahead the novice judges their recall for
    confidence_noise: float = 0.06  #: sd of that judgement (probability units)
    max_views: int = 8  #: the most a novice watches one unit (patience)
    view_overhead: float = 5.0  #: s per viewing besides the motion (caption, command)
    attempt_overhead: float = 30.0  #: s per practice attempt besides the motion
    # motor control, with z = (proficiency - 3) / 2
    sigma_base: float = 0.22  #: relative duration error sd at proficiency 3, before practice
    sigma_proficiency: float = 0.35  #: relative reduction of sigma per unit of z
    practice_floor: float = 0.5  #: share of motor error practice cannot remove
    practice_tau: float = 1.5  #: practice attempts for the removable share to fall by 1/e
    motor_decay: float = 0.3  #: relative increase of sigma over a long gap
    pause_mean: float = 0.25  #: s, mean hesitation before a move at proficiency 3, day 1
    retention_pause: float = 1.6  #: hesitation factor at retention (recalling takes time)
    slip: float = 0.02  #: chance of pushing a wrong joint in a move (proficiency 3)


DEFAULT_MODEL = NoviceModel()

#: Where each :class:`NoviceModel` value comes from ("assumption" when nothing fixes it).
PARAMETER_SOURCES: dict[str, str] = {
    "seen_speed": "assumption (about 3 degrees per second)",
    "min_event": "assumption",
    "weber_time": "Weber fraction of duration estimates, 0.1-0.2 in interval timing studies "
    "(value within that range: assumption)",
    "weber_speed": "speed discrimination Weber fraction, about 0.05-0.1 in psychophysics "
    "(value: assumption)",
    "capacity": "working-memory capacity of about 4 chunks (Cowan 2001)",
    "decay": "ACT-R's default base-level decay 0.5 (Anderson and Lebiere 1998)",
    "threshold": "assumption: a chunk watched once is recalled half the time 10 minutes later",
    "noise": "assumption (ACT-R models use 0.2-0.5)",
    "cue_strength": "assumption (ACT-R spreading activation; encoding specificity, Tulving "
    "and Thomson 1973)",
    "gap_scale": "assumption (Pavlik and Anderson 2005 scale the time between sessions by a "
    "fitted factor; ours is not fitted)",
    "person_sd": "assumption",
    "practice_weight": "ACT-R: a retrieval is a presentation (the testing effect)",
    "replay_target": "assumption",
    "jol_horizon": "assumption (about the time to the day-1 performance)",
    "confidence_noise": "assumption",
    "max_views": "assumption",
    "view_overhead": "assumption",
    "attempt_overhead": "assumption",
    "sigma_base": "assumption",
    "sigma_proficiency": "assumption (the paper: proficiency 'played an important role')",
    "practice_floor": "assumption",
    "practice_tau": "assumption",
    "motor_decay": "assumption",
    "pause_mean": "assumption",
    "retention_pause": "assumption",
    "slip": "assumption",
}


def assumptions(model: NoviceModel = DEFAULT_MODEL) -> list[dict[str, Any]]:
    """``[{name, value, source}]`` for every model parameter (printed beside results)."""
    return [
        {"name": k, "value": v, "source": PARAMETER_SOURCES[k]} for k, v in asdict(model).items()
    ]


def draw_proficiency(rng: np.random.Generator) -> int:
    """Self-reported gamepad proficiency, 1 to 5: ``1 + Binomial(4, (2.80 - 1) / 4)``.

    One population for everybody, whatever their group: the mean of the paper's 38
    participants (:data:`POOLED_PROFICIENCY`), as random assignment draws both groups from
    it. The paper's groups happened to differ (semantic 2.51, control 3.13,
    :data:`PAPER_PROFICIENCY`); a per-group draw is deliberately not offered, because
    proficiency drives the motor noise, the pauses and the slips, so drawing it per group
    would set part of the outcome by condition. This is the study's sampling of people, not
    the novice model (which never sees the group).
    """
    return int(1 + rng.binomial(4, (POOLED_PROFICIENCY - 1.0) / 4.0))


def _stable_int(text: str) -> int:
    return zlib.crc32(text.encode("utf-8"))


# ---------------------------------------------------------------------------- perception
@dataclass(frozen=True)
class Move:
    """One perceived move: ``rates`` (short joint name -> signed rad/s), ``duration`` (s)."""

    rates: dict[str, float]
    duration: float

    @property
    def signs(self) -> frozenset[tuple[str, int]]:
        return frozenset((j, 1 if r > 0 else -1) for j, r in self.rates.items())


def perceive(traj: Trajectory, model: NoviceModel = DEFAULT_MODEL) -> list[Move]:
    """The moves a viewer sees in ``traj`` (shape ``(n, >=7)``), before any noise.

    Velocities by finite differences, smoothed over 0.1 s; each sample's pattern is which
    joints move faster than ``seen_speed`` and which way. Runs of one pattern are moves
    (all-still runs are pauses); a run shorter than ``min_event`` joins its longer moving
    neighbour, or is dropped when it has none. A move's rates are the mean velocities of its
    joints over the run.
    """
    names = [n for n in traj.joint_names if n.split("_", 1)[-1] in SHORT_NAMES][:7]
    tr = traj.select(names)
    t, q = tr.times, tr.positions
    if t.size < 3:
        return []
    v = np.gradient(q, t, axis=0)
    dt = float(np.median(np.diff(t)))
    w = max(1, int(round(0.1 / dt)))
    if w > 1:
        kernel = np.ones(w) / w
        v = np.column_stack([np.convolve(v[:, j], kernel, mode="same") for j in range(v.shape[1])])
    pattern = np.where(v > model.seen_speed, 1, np.where(v < -model.seen_speed, -1, 0))
    change = np.flatnonzero(np.any(pattern[1:] != pattern[:-1], axis=1)) + 1
    edges = [0, *change.tolist(), len(t)]
    # moving runs as [start, end (exclusive), index whose pattern the run has]
    segs = [[a, b, a] for a, b in zip(edges[:-1], edges[1:], strict=True) if pattern[a].any()]
    short = max(1, int(round(model.min_event / dt)))
    while True:
        i = next((i for i, sg in enumerate(segs) if sg[1] - sg[0] < short), None)
        if i is None:
            break
        a, b, _ = segs[i]
        left = i - 1 if i > 0 and segs[i - 1][1] == a else None
        right = i + 1 if i + 1 < len(segs) and segs[i + 1][0] == b else None
        if left is None and right is None:
            del segs[i]  # a twitch on its own
            continue
        cands = [k for k in (left, right) if k is not None]
        k = max(cands, key=lambda k: segs[k][1] - segs[k][0])
        lo, hi = min(segs[k][0], a), max(segs[k][1], b)
        segs[k] = [lo, hi, segs[k][2]]
        del segs[i]
    out = []
    for a, b, key in segs:
        rates = {
            names[j].split("_", 1)[-1]: float(v[a:b, j].mean())
            for j in np.flatnonzero(pattern[key])
        }
        rates = {j: r for j, r in rates.items() if abs(r) > 0.5 * model.seen_speed}
        if rates:
            out.append(Move(rates, float((b - a) * dt)))
    return out


# ---------------------------------------------------------------------------- memory
@dataclass
class _MoveMemory:
    """What the novice holds of one move: running means of the perceived values."""

    joints: tuple[str, ...]
    rates_sum: np.ndarray  # (n_joints,)
    duration_sum: float
    n: int = 1

    @property
    def rates(self) -> dict[str, float]:
        return {j: float(r) for j, r in zip(self.joints, self.rates_sum / self.n, strict=True)}

    @property
    def duration(self) -> float:
        return self.duration_sum / self.n


@dataclass
class Chunk:
    """Moves recalled together, their cue (a label shown with them, or None) and their
    encodings ``(time s, weight)``."""

    unit: Any
    moves: list[_MoveMemory]
    cue: str | None
    encodings: list[tuple[float, float]] = field(default_factory=list)


def _norm(text: str) -> str:
    return " ".join(re.sub(r"[^a-z0-9 ]+", " ", text.lower()).split())


_JOINT_PHRASES: list[tuple[str, int, str]] = []


def _joint_phrases() -> list[tuple[str, int, str]]:
    """(joint, sign, words) for every joint word of the robot's vocabulary (the handout),
    as a description ("e1 bends") and as an instruction ("bend e1")."""
    if not _JOINT_PHRASES:
        from baxter_tutor.learning.describe import WORDS
        from baxter_tutor.tutoring.phrases import joint_imperative

        for j, (pos, neg) in WORDS.items():
            for sign, word in ((1, pos), (-1, neg)):
                desc = f"{j} {word}"
                _JOINT_PHRASES.append((j, sign, _norm(desc)))
                _JOINT_PHRASES.append((j, sign, _norm(joint_imperative(desc))))
    return _JOINT_PHRASES


def _joint_order(item: tuple[str, int]) -> tuple[int, int]:
    """Sort key of a ``(joint, sign)`` pair: the arm's joint order, then the sign."""
    return SHORT_NAMES.index(item[0]), item[1]


def read_joint_words(text: str) -> frozenset[tuple[str, int]]:
    """The (joint, sign) pairs a line names in the robot's joint words (may be empty)."""
    s = f" {_norm(text)} "
    return frozenset((j, sg) for j, sg, words in _joint_phrases() if f" {words} " in s)


@dataclass(frozen=True)
class AttemptRecord:
    """What the novice did in one attempt: per move ``"ok"``, ``"skip"``, ``"vague"`` (done
    from an instruction, not from memory) or ``"wrong"`` (a slip); ``recalled`` per chunk."""

    day: int
    outcomes: tuple[str, ...]
    recalled: tuple[bool, ...]
    script: ControlScript = field(repr=False)

    @property
    def skipped(self) -> int:
        return sum(o == "skip" for o in self.outcomes)

    @property
    def wrong(self) -> int:
        return sum(o == "wrong" for o in self.outcomes)

    @property
    def vague(self) -> int:
        return sum(o == "vague" for o in self.outcomes)


class SimulatedNovice:
    """One simulated participant: watches what the robot plays, asks for replays, attempts.

    Parameters
    ----------
    participant_id : str
    proficiency : int, 1..5 (self-reported gamepad proficiency)
    seed : int
        With ``participant_id`` fixes every random choice.
    start_pose : array shape ``(7,)``
        Where every attempt starts (the session's start pose).
    model : NoviceModel

    There is no condition: the novice knows only what it is shown (:meth:`watch`), the
    text it is given (:meth:`attempt`'s ``instructions``) and what it did.
    """

    def __init__(
        self,
        participant_id: str,
        proficiency: int,
        seed: int = 0,
        *,
        start_pose: Sequence[float],
        arm: Side = "left",
        model: NoviceModel = DEFAULT_MODEL,
    ) -> None:
        if not 1 <= int(proficiency) <= 5:
            raise ValueError(f"proficiency is a 1-5 Likert rating, not {proficiency!r}")
        self.participant_id = str(participant_id)
        self._proficiency = int(proficiency)
        self.seed = int(seed)
        self.model = model
        self.arm: Side = arm
        self.start_pose = np.asarray(start_pose, dtype=float).reshape(7)
        base = [self.seed, _stable_int(self.participant_id)]
        self._base = base
        self._person = float(np.random.default_rng([*base, 0]).normal(0.0, model.person_sd))
        self._perceive_rng = np.random.default_rng([*base, 1])
        self._judge_rng = np.random.default_rng([*base, 2])
        self.t = 0.0
        self.chunks: list[Chunk] = []
        self._units: dict[Any, list[Chunk]] = {}
        self._order: list[Any] = []
        self.views: dict[Any, int] = {}
        self.notes: list[str] = []
        self.replays = 0
        self.watched_seconds = 0.0
        self.practice_done = 0
        self.last: AttemptRecord | None = None

    @property
    def proficiency(self) -> int:
        return self._proficiency

    @property
    def z(self) -> float:
        """Proficiency mapped to [-1, 1] (3 -> 0)."""
        return (self._proficiency - 3) / 2.0

    # ------------------------------------------------------------------ watching
    def watch(self, traj: Trajectory, unit: Any, cue: str | None = None) -> None:
        """The robot played ``traj`` as presentation unit ``unit`` (a key the session gives
        its replays by), with ``cue`` shown beside it (a label) or nothing."""
        m = self.model
        moves = perceive(traj, m)
        noisy = []
        for mv in moves:
            f = 1.0 + self._perceive_rng.normal(0.0, m.weber_time)
            rates = {
                j: r * (1.0 + self._perceive_rng.normal(0.0, m.weber_speed))
                for j, r in mv.rates.items()
            }
            noisy.append(Move(rates, mv.duration * max(0.2, f)))
        if unit not in self._units:
            self._order.append(unit)
            self._units[unit] = self._new_chunks(unit, noisy, cue)
            if cue:
                self.notes.append(cue)
        else:
            self._update(self._units[unit], noisy)
        self.t += float(traj.duration) + m.view_overhead
        self.watched_seconds += float(traj.duration)
        self.views[unit] = self.views.get(unit, 0) + 1
        weight = min(1.0, m.capacity / max(1, len(moves)))
        for c in self._units[unit]:
            c.encodings.append((self.t, weight))

    def _new_chunks(self, unit: Any, moves: list[Move], cue: str | None) -> list[Chunk]:
        mems = [
            _MoveMemory(
                tuple(mv.rates), np.array(list(mv.rates.values()), dtype=float), mv.duration
            )
            for mv in moves
        ]
        if cue or len(mems) <= self.model.capacity:
            groups = [mems]
        else:
            k = self.model.capacity
            groups = [mems[i : i + k] for i in range(0, len(mems), k)]
        out = [Chunk(unit, g, cue) for g in groups]
        self.chunks.extend(out)
        return out

    @staticmethod
    def _update(chunks: list[Chunk], moves: list[Move]) -> None:
        mems = [mm for c in chunks for mm in c.moves]
        for mm, mv in zip(mems, moves, strict=False):
            if set(mv.rates) == set(mm.joints):
                mm.rates_sum = mm.rates_sum + np.array([mv.rates[j] for j in mm.joints])
                mm.duration_sum += mv.duration
                mm.n += 1

    # ------------------------------------------------------------------ memory
    def activation(self, chunk: Chunk, t: float, cues: Sequence[str] = ()) -> float:
        m = self.model
        total = sum(w * max(t - tj, 1.0) ** -m.decay for tj, w in chunk.encodings)
        if total <= 0:
            return -math.inf
        a = math.log(total) + self._person
        if chunk.cue and any(_norm(chunk.cue) in _norm(c) for c in cues):
            a += m.cue_strength
        return a

    def p_recall(self, chunk: Chunk, t: float, cues: Sequence[str] = ()) -> float:
        a = self.activation(chunk, t, cues)
        if a == -math.inf:
            return 0.0
        x = (self.model.threshold - a) / self.model.noise
        return float(1.0 / (1.0 + math.exp(min(50.0, x))))

    def next_replay(self) -> Any | None:
        """The unit the novice wants to see again now, or None: the one holding the chunk
        it judges weakest, while that judgement is under ``replay_target``."""
        m = self.model
        best, best_p = None, m.replay_target
        for unit in self._order:
            if self.views.get(unit, 0) >= m.max_views:
                continue
            for c in self._units[unit]:
                p = self.p_recall(c, self.t + m.jol_horizon, self.notes)
                felt = p + self._judge_rng.normal(0.0, m.confidence_noise)
                if felt < best_p:
                    best, best_p = unit, felt
        return best

    def wants(self, unit: Any) -> bool:
        """Whether the novice wants to see ``unit`` again (an offered replay)."""
        m = self.model
        if unit not in self._units or self.views.get(unit, 0) >= m.max_views:
            return False
        ps = [self.p_recall(c, self.t + m.jol_horizon, self.notes) for c in self._units[unit]]
        return min(ps) + self._judge_rng.normal(0.0, m.confidence_noise) < m.replay_target

    def replayed(self) -> None:
        """Count one replay the novice asked for (the playback itself comes via watch)."""
        self.replays += 1

    def wait_days(self, days: float) -> None:
        """Time passes between the sessions (scaled to psychological time)."""
        self.t += max(0.0, float(days)) * 86400.0 * self.model.gap_scale

    # ------------------------------------------------------------------ performing
    def _sigma(self, day: int, gap_days: float) -> float:
        m = self.model
        s = m.sigma_base * (1.0 - m.sigma_proficiency * self.z)
        s *= m.practice_floor + (1.0 - m.practice_floor) * math.exp(
            -self.practice_done / m.practice_tau
        )
        if day != 1:
            s *= 1.0 + m.motor_decay * (1.0 - math.exp(-max(gap_days, 0.0) / 7.0))
        return s

    def _typical(self) -> tuple[float, float]:
        """The median duration and speed of every move the novice holds (its sense of how
        long and how fast a move is, used for an instruction it cannot recall)."""
        mems = [mm for c in self.chunks for mm in c.moves]
        if not mems:
            return 1.0, 0.3
        d = float(np.median([mm.duration for mm in mems]))
        s = float(np.median([abs(r) for mm in mems for r in mm.rates.values()]))
        return d, s

    def attempt_script(
        self,
        day: int,
        *,
        instructions: Sequence[str] = (),
        gap_days: float = 0.0,
        practice: bool = True,
    ) -> ControlScript:
        """The gamepad inputs of one attempt (see :meth:`attempt`)."""
        m = self.model
        rng = np.random.default_rng(
            [*self._base, 3, int(day), self.practice_done, int(round(gap_days * 1000))]
        )
        cues = list(self.notes) + list(instructions)
        recalled = [rng.random() < self.p_recall(c, self.t, cues) for c in self.chunks]
        plan: list[tuple[_MoveMemory | None, frozenset[tuple[str, int]], str]] = []
        described = [read_joint_words(x) for x in instructions]
        if any(described):
            plan = self._follow(described, recalled)
        else:
            for c, ok in zip(self.chunks, recalled, strict=True):
                for mm in c.moves:
                    plan.append((mm if ok else None, frozenset(), "ok" if ok else "skip"))
        script = self._execute(plan, rng, day, gap_days)
        self.last = AttemptRecord(
            int(day), tuple(o for _, _, o in plan), tuple(bool(x) for x in recalled), script
        )
        if practice:
            self.t += script.duration + m.attempt_overhead
            for c, ok in zip(self.chunks, recalled, strict=True):
                if ok:
                    c.encodings.append((self.t, m.practice_weight))
            if day == 1:
                self.practice_done += 1
        return script

    def _follow(
        self, described: list[frozenset[tuple[str, int]]], recalled: list[bool]
    ) -> list[tuple[_MoveMemory | None, frozenset[tuple[str, int]], str]]:
        """Instructions in joint words, in order: a recalled move with the named joints and
        signs next in order (two moves of lookahead), else the instruction itself."""
        moves = [mm for c, ok in zip(self.chunks, recalled, strict=True) if ok for mm in c.moves]
        pos = 0
        plan: list[tuple[_MoveMemory | None, frozenset[tuple[str, int]], str]] = []
        for want in described:
            if not want:
                plan.append((None, want, "skip"))
                continue
            hit = None
            for i in range(pos, min(pos + 3, len(moves))):
                signs = frozenset((j, 1 if r > 0 else -1) for j, r in moves[i].rates.items())
                if signs == want:
                    hit = i
                    break
            if hit is None:
                plan.append((None, want, "vague"))
            else:
                plan.append((moves[hit], want, "ok"))
                pos = hit + 1
        return plan

    def _execute(
        self,
        plan: list[tuple[_MoveMemory | None, frozenset[tuple[str, int]], str]],
        rng: np.random.Generator,
        day: int,
        gap_days: float,
    ) -> ControlScript:
        m = self.model
        sigma = self._sigma(day, gap_days)
        pause = m.pause_mean * (1.0 - 0.4 * self.z) * (m.retention_pause if day != 1 else 1.0)
        slip = m.slip * (1.0 - 0.5 * self.z)
        typical_d, typical_s = self._typical()
        steps: list[ControlInput | Wait] = []
        for k, (mm, want, outcome) in enumerate(plan):
            if outcome == "skip":
                continue
            if mm is not None:
                rates, duration = mm.rates, mm.duration
            else:
                # in joint order: a set's iteration order follows the string hash, which
                # changes between processes (PYTHONHASHSEED) and would change the draws
                rates = {j: sg * typical_s for j, sg in sorted(want, key=_joint_order)}
                duration = typical_d
            if rng.random() < slip:
                rates = _slip(rates, rng)
                plan[k] = (mm, want, "wrong")
            h = float(rng.exponential(pause))
            if h > 0.01:
                steps.append(Wait(line=0, duration=h))
            scale = float(np.clip(1.0 + rng.normal(0.0, sigma), 0.2, 2.5))
            new = {}
            for j, r in rates.items():
                lim = float(VELOCITY[SHORT_NAMES.index(j)])
                f = float(np.clip(1.0 + rng.normal(0.0, sigma / 2.0), 0.3, 2.0))
                new[j] = float(np.clip(r * f, -lim, lim))
            steps.append(
                ControlInput(
                    line=0, rates=new, duration=max(0.05, duration * scale), label=None, part=None
                )
            )
        if not any(isinstance(s, ControlInput) for s in steps):
            steps.append(Wait(line=0, duration=1.0))  # the novice did nothing at all
        start = np.clip(self.start_pose, LOWER, UPPER)
        return ControlScript(arm=self.arm, start=start, steps=tuple(steps), parts=(), path=None)

    def attempt(
        self,
        day: int,
        *,
        instructions: Sequence[str] = (),
        gap_days: float = 0.0,
        practice: bool = True,
    ) -> Trajectory:
        """One attempt at the whole task from memory, a 100 Hz trajectory from the start pose.

        ``day`` 1 is the teaching day; any other day the retention test after ``gap_days``.
        ``instructions``: the lines the robot gave for this attempt (the retention test's);
        the novice's notes (the labels it was shown) are always at hand. Every attempt is a
        retrieval that strengthens what was recalled. :attr:`last` says what happened.
        """
        traj, _ = run_control_script(
            self.attempt_script(
                day, instructions=instructions, gap_days=gap_days, practice=practice
            )
        )
        return traj

    def __repr__(self) -> str:
        return (
            f"SimulatedNovice({self.participant_id!r}, proficiency={self.proficiency}, "
            f"seed={self.seed})"
        )


def _slip(rates: dict[str, float], rng: np.random.Generator) -> dict[str, float]:
    """A gamepad slip: one joint's push goes to another task joint."""
    names = list(rates)
    victim = names[int(rng.integers(len(names)))]
    others = [j for j in TASK_JOINTS if j not in rates]
    out = dict(rates)
    if others:
        r = out.pop(victim)
        out[others[int(rng.integers(len(others)))]] = r
    else:
        out[victim] = -out[victim]
    return out


__all__ = [
    "DEFAULT_MODEL",
    "PAPER_PROFICIENCY",
    "PARAMETER_SOURCES",
    "POOLED_PROFICIENCY",
    "AttemptRecord",
    "Chunk",
    "Move",
    "NoviceModel",
    "SimulatedNovice",
    "assumptions",
    "draw_proficiency",
    "perceive",
    "read_joint_words",
]
