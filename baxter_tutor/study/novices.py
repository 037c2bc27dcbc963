"""Simulated novices for the teaching study (``baxter-tutor experiment teaching``).

A seeded model of a person who watches the robot demonstrate the gold standard subtask by
subtask, asks for replays, practises and performs it, and comes back days later to perform
it from memory. It is a *simulation* of the paper's section 5 study, not a claim about real
people: every number below is an assumption, listed with its reason in ``docs/study.md``.

The model has two parts.

**Memory** (what to do): each subtask ``k`` has a recall probability ``m_k`` in [0, 1]. Each
viewing of its demonstration raises it, ``m <- 1 - (1 - m)(1 - g)``, with a larger gain ``g``
when the subtask's label and place in the tree are shown (``semantic``) than when only the
motion and its joints are (``control``): a label is a chunk to hang the motion on. A novice
asks for a replay while their (noisily perceived) ``m_k`` is below a confidence target, so
the semantic group needs fewer replays to reach the same recall; practice attempts
consolidate every subtask equally. Between the days recall decays exponentially with the gap,
more slowly with labels (they are retrieval cues), and at the retention test the
instructions given (labels for semantic, joint names for control) and the notes both groups
may take restore part of it. A subtask not recalled is either skipped or done with a wrong
motion (a wrong joint or the wrong direction); without labels a failure is more often a skip,
since nothing names the subtask that is missing (the paper's observation: participants
without labels "more often skipped" and "chose incorrect motions more often").

**Motor control** (how well it is done): a recalled subtask is held for the gold duration
times ``1 + N(0, sigma)``, each joint's rate scaled by ``1 + N(0, sigma / 2)``, after a
hesitation pause; ``sigma`` and the pause shrink with self-reported gamepad proficiency and
with practice rounds on day 1 and grow a little over the gap (the same for both groups).

An attempt is the gold script with those changes, a :class:`ControlScript`, integrated at
100 Hz by :func:`~baxter_tutor.robot.control_script.run_control_script` (so through
:func:`~baxter_tutor.robot.teleop.jog_step`, with the joint limits), starting from the gold start.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np

from baxter_tutor.robot.control_script import (
    ControlInput,
    ControlScript,
    Wait,
    run_control_script,
)
from baxter_tutor.robot.joints import SHORT_NAMES, TASK_JOINTS, VELOCITY
from baxter_tutor.robot.trajectory import Trajectory
from baxter_tutor.tutoring.scoring import (
    AttemptScore,
    Subtask,
    score_attempt,
    subtask_keys,
    subtasks_from_spans,
)

Condition = Literal["semantic", "control"]

#: The paper's mean self-reported joystick proficiency per group (5-point Likert).
PAPER_PROFICIENCY: dict[str, float] = {"control": 3.13, "semantic": 2.51}


@dataclass(frozen=True)
class NoviceModel:
    """The model's assumptions, all in one place (``docs/study.md`` gives the reasons).

    Gains and probabilities are per subtask; times in s; ``tau_*`` in days.
    """

    gain_semantic: float = 0.45  #: recall gained per viewing, labels shown
    gain_control: float = 0.30  #: recall gained per viewing, joints only
    gain_spread: float = 0.25  #: log-normal sd of a person's learning rate
    gain_practice: float = 0.25  #: recall gained per practice attempt (both groups)
    replay_target: float = 0.85  #: a novice asks for replays until recall feels this sure
    confidence_noise: float = 0.06  #: sd of the novice's misjudgement of their own recall
    max_views: int = 8  #: the most a novice watches one subtask (patience)
    tau_semantic: float = 10.0  #: recall decay time constant with labels (days)
    tau_control: float = 5.0  #: and without (labels halve the forgetting rate)
    cue_semantic: float = 0.35  #: recall restored at retention by labels + notes
    cue_control: float = 0.30  #: by joint instructions + notes
    #: How a recall failure shows, with labels: (skip, wrong motion, vague) shares.
    failure_semantic: tuple[float, float, float] = (0.25, 0.35, 0.40)
    #: and without labels: nothing names the missing subtask, nothing ties joints to it.
    failure_control: tuple[float, float, float] = (0.45, 0.45, 0.10)
    vague_sigma: float = 2.5  #: motor error factor of a vaguely recalled subtask
    sigma_base: float = 0.22  #: duration error sd at proficiency 3 before practice
    sigma_proficiency: float = 0.35  #: relative reduction per unit of (proficiency - 3) / 2
    practice_floor: float = 0.5  #: share of motor error practice cannot remove
    practice_tau: float = 1.5  #: practice rounds for the removable share to fall by 1/e
    motor_decay: float = 0.3  #: relative motor error increase over a long gap
    pause_mean: float = 0.25  #: mean hesitation before an input at proficiency 3, day 1
    retention_pause: float = 1.6  #: hesitation factor at retention (recalling takes time)
    slip: float = 0.02  #: chance of pushing a wrong joint although recalled (proficiency 3)

    def gain(self, condition: str) -> float:
        return self.gain_semantic if condition == "semantic" else self.gain_control


DEFAULT_MODEL = NoviceModel()


def draw_proficiency(condition: str, rng: np.random.Generator, *, mirror_paper: bool = True) -> int:
    """Self-reported gamepad proficiency, 1 to 5: ``1 + Binomial(4, (mean - 1) / 4)``.

    With ``mirror_paper`` the group means are the paper's (control 3.13, semantic 2.51: the
    imbalance its random assignment happened to produce); otherwise both use the pooled
    mean of its 38 participants (2.80).
    """
    if mirror_paper:
        mean = PAPER_PROFICIENCY["semantic" if condition == "semantic" else "control"]
    else:
        mean = (20 * PAPER_PROFICIENCY["semantic"] + 18 * PAPER_PROFICIENCY["control"]) / 38
    return int(1 + rng.binomial(4, (mean - 1.0) / 4.0))


def _stable_int(text: str) -> int:
    return zlib.crc32(text.encode("utf-8"))


@dataclass(frozen=True)
class AttemptRecord:
    """What the model did in one attempt, per subtask: ``"ok"``, ``"skip"``, ``"wrong"``
    (a wrong joint or direction) or ``"vague"`` (right joints, poor amplitude)."""

    day: int
    practice_round: int
    gap_days: float
    outcomes: tuple[str, ...]
    script: ControlScript = field(repr=False)

    @property
    def skipped(self) -> tuple[int, ...]:
        return tuple(k for k, o in enumerate(self.outcomes) if o == "skip")

    @property
    def wrong(self) -> tuple[int, ...]:
        return tuple(k for k, o in enumerate(self.outcomes) if o == "wrong")


class SimulatedNovice:
    """One simulated participant, drivable through the same protocol as a person.

    Parameters
    ----------
    participant_id : str
    condition : "semantic" or "control"
    proficiency : int, 1..5 (self-reported gamepad proficiency)
    seed : int
        With ``participant_id`` fixes every random choice: the same calls in the same order
        give the same trajectories.
    script : ControlScript, optional
        The gold standard being taught; default :func:`baxter_tutor.data.load_gold_script`.
    model : NoviceModel

    Protocol: the robot demonstrates every subtask once (:meth:`watch_demonstration`, done
    implicitly by the first day-1 attempt if never called); the session asks
    :meth:`wants_replay` per subtask (a True answer is taken as the replay being watched);
    :meth:`attempt` on day 1 for each practice round and the recorded performance (each
    day-1 attempt is practice that consolidates recall); :meth:`attempt` with ``day=2`` and
    the real gap for the retention test. ``replays`` counts the True answers.
    """

    def __init__(
        self,
        participant_id: str,
        condition: str,
        proficiency: int,
        seed: int = 0,
        *,
        script: ControlScript | None = None,
        model: NoviceModel = DEFAULT_MODEL,
    ) -> None:
        if condition not in ("semantic", "control"):
            raise ValueError(f"condition must be 'semantic' or 'control', not {condition!r}")
        if not 1 <= int(proficiency) <= 5:
            raise ValueError(f"proficiency is a 1-5 Likert rating, not {proficiency!r}")
        if script is None:
            from baxter_tutor.data import load_gold_script

            script = load_gold_script()
        self.participant_id = str(participant_id)
        self.condition: str = condition
        self._proficiency = int(proficiency)
        self.seed = int(seed)
        self.script = script
        self.model = model
        self.n_subtasks = len(script.inputs)
        base = [self.seed, _stable_int(self.participant_id)]
        person = np.random.default_rng([*base, 0])
        # A person's learning rate and each subtask's difficulty for them (fixed traits).
        self._rate = float(np.exp(person.normal(0.0, model.gain_spread)))
        self._difficulty = np.exp(person.normal(0.0, 0.2, size=self.n_subtasks))
        self._replay_rng = np.random.default_rng([*base, 1])
        self._base = base
        self.recall = np.zeros(self.n_subtasks)
        self.views = np.zeros(self.n_subtasks, dtype=int)
        self.replays = 0
        self.practice_done = 0
        self.last: AttemptRecord | None = None

    # ------------------------------------------------------------------ traits
    @property
    def proficiency(self) -> int:
        return self._proficiency

    @property
    def skill(self) -> float:
        """Proficiency mapped to [-1, 1] (3 -> 0)."""
        return (self._proficiency - 3) / 2.0

    # ------------------------------------------------------------------ watching
    def _gain(self, k: int) -> float:
        g = self.model.gain(self.condition) * self._rate / self._difficulty[k]
        return float(min(0.95, max(0.02, g)))

    def watch(self, subtask_index: int) -> None:
        """The robot demonstrated subtask ``subtask_index`` once."""
        k = int(subtask_index)
        self.recall[k] = 1.0 - (1.0 - self.recall[k]) * (1.0 - self._gain(k))
        self.views[k] += 1

    def watch_demonstration(self) -> None:
        """The robot demonstrated the whole task, subtask by subtask."""
        for k in range(self.n_subtasks):
            self.watch(k)

    def wants_replay(self, subtask_index: int) -> bool:
        """Whether the novice asks to see this subtask again; True counts as watching it."""
        k = int(subtask_index)
        if not 0 <= k < self.n_subtasks:
            raise IndexError(f"subtask {k} of {self.n_subtasks}")
        if self.views[k] >= self.model.max_views:
            return False
        felt = self.recall[k] + self._replay_rng.normal(0.0, self.model.confidence_noise)
        if felt >= self.model.replay_target:
            return False
        self.replays += 1
        self.watch(k)
        return True

    # ------------------------------------------------------------------ performing
    def _sigma(self, day: int, practice_round: int, gap_days: float) -> float:
        m = self.model
        s = m.sigma_base * (1.0 - m.sigma_proficiency * self.skill)
        rounds = practice_round if day == 1 else max(practice_round, self.practice_done)
        s *= m.practice_floor + (1.0 - m.practice_floor) * math.exp(-rounds / m.practice_tau)
        if day != 1:
            s *= 1.0 + m.motor_decay * (1.0 - math.exp(-max(gap_days, 0.0) / 7.0))
        return s

    def recall_probability(self, day: int, gap_days: float = 0.0) -> np.ndarray:
        """Per-subtask chance of remembering what to do, shape ``(n_subtasks,)``."""
        if day == 1:
            return self.recall.copy()
        m = self.model
        tau = m.tau_semantic if self.condition == "semantic" else m.tau_control
        cue = m.cue_semantic if self.condition == "semantic" else m.cue_control
        kept = self.recall * math.exp(-max(gap_days, 0.0) / tau)
        return 1.0 - (1.0 - kept) * (1.0 - cue)

    def attempt_script(
        self, day: int, practice_round: int = 0, gap_days: float = 0.0
    ) -> ControlScript:
        """The gamepad inputs of one attempt, as a control script (see :meth:`attempt`)."""
        m = self.model
        if day == 1 and not self.views.any():
            self.watch_demonstration()
        rng = np.random.default_rng(
            [*self._base, 2, int(day), int(practice_round), int(round(gap_days * 1000))]
        )
        sigma = self._sigma(day, practice_round, gap_days)
        pause = m.pause_mean * (1.0 - 0.4 * self.skill) * (m.retention_pause if day != 1 else 1.0)
        if day == 1:
            pause *= 0.6 + 0.4 * math.exp(-practice_round / m.practice_tau)
        p_recall = self.recall_probability(day, gap_days)
        shares = np.array(m.failure_semantic if self.condition == "semantic" else m.failure_control)
        shares = shares / shares.sum()
        slip = m.slip * (1.0 - 0.5 * self.skill)
        steps: list[ControlInput | Wait] = []
        outcomes: list[str] = []
        k = 0
        for step in self.script.steps:
            if isinstance(step, Wait):
                steps.append(replace(step, duration=float(step.duration * rng.lognormal(0, 0.2))))
                continue
            p = float(np.clip(p_recall[k], 0.0, 1.0))
            hesitation = float(rng.exponential(pause))
            if hesitation > 0.01:
                steps.append(Wait(line=step.line, duration=hesitation))
            if rng.random() >= p:
                outcome = ("skip", "wrong", "vague")[int(rng.choice(3, p=shares))]
            elif rng.random() < slip:
                outcome = "wrong"
            else:
                outcome = "ok"
            outcomes.append(outcome)
            k += 1
            if outcome == "skip":
                continue
            rates = dict(step.rates)
            if outcome == "wrong":
                rates = self._wrong_motion(rates, rng)
            sd = sigma * (m.vague_sigma if outcome == "vague" else 1.0)
            scale = float(np.clip(1.0 + rng.normal(0.0, sd), 0.2, 2.5))
            new_rates = {}
            for name, r in rates.items():
                lim = float(VELOCITY[SHORT_NAMES.index(name)])
                f = float(np.clip(1.0 + rng.normal(0.0, sd / 2.0), 0.3, 2.0))
                new_rates[name] = float(np.clip(r * f, -lim, lim))
            steps.append(
                ControlInput(
                    line=step.line,
                    rates=new_rates,
                    duration=float(step.duration * scale),
                    label=step.label,
                    part=step.part,
                )
            )
        if not any(isinstance(s, ControlInput) for s in steps):
            steps.append(Wait(line=0, duration=1.0))  # the novice did nothing at all
        script = ControlScript(
            arm=self.script.arm,
            start=self.script.start,
            steps=tuple(steps),
            parts=self.script.parts,
            path=None,
        )
        self.last = AttemptRecord(
            int(day), int(practice_round), float(gap_days), tuple(outcomes), script
        )
        if day == 1:
            self.recall = 1.0 - (1.0 - self.recall) * (1.0 - m.gain_practice)
            self.practice_done = max(self.practice_done, practice_round + 1)
        return script

    @staticmethod
    def _wrong_motion(rates: dict[str, float], rng: np.random.Generator) -> dict[str, float]:
        """A confused input: one joint replaced by another task joint, or its sign flipped."""
        names = list(rates)
        victim = names[int(rng.integers(len(names)))]
        out = dict(rates)
        others = [j for j in TASK_JOINTS if j not in rates]
        if others and rng.random() < 0.5:
            r = out.pop(victim)
            out[others[int(rng.integers(len(others)))]] = r
        else:
            out[victim] = -out[victim]
        return out

    def attempt(self, day: int, practice_round: int = 0, gap_days: float = 0.0) -> Trajectory:
        """One performance as a 100 Hz trajectory of the script's arm (from the gold start).

        ``day`` 1 is the teaching day (``practice_round`` 0, 1, ...: the later, the better the
        motor control; every day-1 attempt consolidates recall); any other day is the
        retention test after ``gap_days`` days. :attr:`last` says which subtasks were
        skipped or done wrong.
        """
        traj, _ = run_control_script(self.attempt_script(day, practice_round, gap_days))
        return traj

    def __repr__(self) -> str:
        return (
            f"SimulatedNovice({self.participant_id!r}, {self.condition!r}, "
            f"proficiency={self.proficiency}, seed={self.seed})"
        )


# ---------------------------------------------------------------------------- protocol
def gold_subtasks(script: ControlScript) -> tuple[Trajectory, list[Subtask]]:
    """The gold trajectory of ``script`` at 100 Hz and its subtasks (one per control input)."""
    traj, spans = run_control_script(script)
    return traj, subtasks_from_spans(spans)


def score_row(
    novice: SimulatedNovice,
    session: str,
    score: AttemptScore,
    *,
    gap_days: float | None = None,
) -> dict[str, Any]:
    """A tidy-table row (``docs/study.md``) for one scored performance of ``novice``."""
    row: dict[str, Any] = {
        "participant": novice.participant_id,
        "condition": novice.condition,
        "proficiency": novice.proficiency,
        "session": session,
        "replays": novice.replays,
        "rmse_time": score.rmse_time,
        "rmse_dtw": score.rmse_dtw,
        "retention_gap_days": math.nan if gap_days is None else float(gap_days),
    }
    for key, v in score.subtask_rmse().items():
        row[f"rmse_dtw__{key}"] = v
    return row


def run_protocol(
    novice: SimulatedNovice,
    gold: Trajectory,
    subtasks: Sequence[Subtask],
    *,
    practice_rounds: int = 3,
    gap_days: float = 3.0,
) -> dict[str, Any]:
    """The teaching protocol without sessions: demonstration, replays, practice, retention.

    Day 1: the whole task is demonstrated, the novice asks for replays subtask by subtask,
    then ``practice_rounds`` practice attempts each followed by feedback and the offer to
    replay the subtask named in it; then the recorded performance. Retention: one attempt
    after ``gap_days``. Returns ``{"rows": [day1 row, retention row], "day1": AttemptScore,
    "retention": AttemptScore, "skipped": {...}, "wrong": {...}}``.
    """
    novice.watch_demonstration()
    for k in range(novice.n_subtasks):
        while novice.wants_replay(k):
            pass
    for r in range(practice_rounds):
        s = score_attempt(novice.attempt(1, r), gold, subtasks)
        worst = s.replay_suggestion()
        if worst is not None:
            while novice.wants_replay(worst):
                pass
    day1 = score_attempt(novice.attempt(1, practice_rounds), gold, subtasks)
    rec1 = novice.last
    ret = score_attempt(novice.attempt(2, 0, gap_days), gold, subtasks)
    rec2 = novice.last
    assert rec1 is not None and rec2 is not None
    return {
        "rows": [
            score_row(novice, "day1", day1),
            score_row(novice, "retention", ret, gap_days=gap_days),
        ],
        "day1": day1,
        "retention": ret,
        "skipped": {"day1": len(rec1.skipped), "retention": len(rec2.skipped)},
        "wrong": {"day1": len(rec1.wrong), "retention": len(rec2.wrong)},
    }


def simulate_cohort(
    script: ControlScript | None = None,
    *,
    n_semantic: int = 20,
    n_control: int = 18,
    seed: int = 0,
    practice_rounds: int = 3,
    gap_range: tuple[float, float] = (2.0, 5.0),
    mirror_paper: bool = True,
    model: NoviceModel = DEFAULT_MODEL,
) -> list[dict[str, Any]]:
    """Simulate the whole study directly (no session files): the tidy rows, two per novice.

    Participants ``S01..`` (semantic) and ``C01..`` (control); proficiency from
    :func:`draw_proficiency`; each retention gap uniform in ``gap_range`` days (the paper:
    at least two days). Every row also carries ``skipped`` and ``wrong`` counts.
    """
    if script is None:
        from baxter_tutor.data import load_gold_script

        script = load_gold_script()
    gold, subs = gold_subtasks(script)
    rng = np.random.default_rng([int(seed), 7])
    rows: list[dict[str, Any]] = []
    people = [("semantic", f"S{i + 1:02d}") for i in range(n_semantic)]
    people += [("control", f"C{i + 1:02d}") for i in range(n_control)]
    for cond, pid in people:
        prof = draw_proficiency(cond, rng, mirror_paper=mirror_paper)
        gap = float(rng.uniform(*gap_range))
        nov = SimulatedNovice(pid, cond, prof, seed, script=script, model=model)
        out = run_protocol(nov, gold, subs, practice_rounds=practice_rounds, gap_days=gap)
        for row, sess in zip(out["rows"], ("day1", "retention"), strict=True):
            row["skipped"] = out["skipped"][sess]
            row["wrong"] = out["wrong"][sess]
            rows.append(row)
    return rows


__all__ = [
    "DEFAULT_MODEL",
    "PAPER_PROFICIENCY",
    "AttemptRecord",
    "NoviceModel",
    "SimulatedNovice",
    "draw_proficiency",
    "gold_subtasks",
    "run_protocol",
    "score_row",
    "simulate_cohort",
    "subtask_keys",
]
