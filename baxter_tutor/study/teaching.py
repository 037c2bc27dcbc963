"""``baxter-tutor experiment teaching``: the paper's section 5 study on simulated novices.

One expert session (by default the bundled expert's demonstrations of "Hello, please",
answered by the simulated expert, :mod:`baxter_tutor.study.oracle`; any task with
:func:`make_expert_session`'s ``demos`` and ``gold``) teaches. Each simulated participant
(:class:`baxter_tutor.study.novices.SimulatedNovice`, which has no condition) goes through
the **same** :class:`~baxter_tutor.session.novice.NoviceSession` protocol a person does, fed
call by call: the proficiency answer; watching every playback the robot makes (the novice is
handed each ``Play`` effect's trajectory and label, nothing else); ``replay`` while the novice
wants to see something again; three ``practice`` attempts; ``perform``; and days later
(a simulated gap, through the session clock) the retention session, whose instruction lines
the novice reads before its one performance. Every session is journalled and scored on disk,
and the report is :func:`baxter_tutor.study.report.build_report` over that folder.

:func:`simulate_pool` runs the same protocol on the in-memory tutoring machine (no files) for
a power analysis (:mod:`baxter_tutor.study.power`).

It is a simulation, not evidence about people: the model's assumptions
(:func:`baxter_tutor.study.novices.assumptions`) are printed beside every result.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any

import numpy as np

from baxter_tutor.dialogue.effects import Effect, Play, Say

__all__ = [
    "EXPERT_NAME",
    "STUDY_START",
    "TeachingRun",
    "draw_people",
    "make_bundled_expert",
    "make_expert_session",
    "power_for_run",
    "run_teaching_experiment",
    "simulate_participant",
    "simulate_pool",
]

EXPERT_NAME = "expert-default"
#: The simulated study's first day (any fixed date: only differences matter).
STUDY_START = datetime(2025, 3, 3, 9, 0, tzinfo=UTC)
#: Practice attempts each simulated novice makes on day 1 (the paper: half an hour).
PRACTICE_ROUNDS = 3


class _Clock:
    """A settable clock for the sessions (the simulated time)."""

    def __init__(self, t: datetime) -> None:
        self.t = t

    def __call__(self) -> datetime:
        return self.t

    def advance(self, **kw: float) -> None:
        self.t = self.t + timedelta(**kw)


def make_expert_session(
    root: Path,
    name: str = EXPERT_NAME,
    *,
    demos: Sequence[Any] | None = None,
    gold: Any = None,
    task: str = "Hello, please",
    parts: Sequence[str] = ("Hello", "Please"),
) -> None:
    """Create and finish an expert session answered by the simulated expert.

    ``demos`` None: the bundled demonstrations (and the bundled gold). Otherwise ``gold``
    (a control script or its path) is the task's gold standard, which the oracle needs.
    """
    from baxter_tutor.session.expert import ExpertSession
    from baxter_tutor.study.oracle import complete_expert_session, oracle_for_session

    with ExpertSession.create(name, demos, task=task, parts=parts, root=root, gold=gold) as s:
        s.start()
        complete_expert_session(s, oracle_for_session(s))


# ---------------------------------------------------------------------------- one participant
class _Machine:
    """The in-memory tutoring machine with a session's feeding interface."""

    def __init__(self, tutoring: Any) -> None:
        self.tutoring = tutoring

    def start(self) -> list[Effect]:
        return self.tutoring.start()

    def feed_answer(self, text: str) -> list[Effect]:
        return self.tutoring.answer(text)

    def feed_demonstration(self, traj: Any) -> list[Effect]:
        return self.tutoring.demonstration(traj)


def _unit(play: Play) -> Any:
    return "whole" if play.segment_index is None else int(play.segment_index)


def _watch(novice: Any, effects: Sequence[Effect]) -> None:
    """The novice watches every playback in ``effects`` (trajectory and label, nothing else)."""
    for e in effects:
        if isinstance(e, Play):
            novice.watch(e.trajectory, _unit(e), e.label)


def _command(unit: Any) -> str:
    return "replay" if unit == "whole" else f"replay {int(unit) + 1}"


def _replays(novice: Any, s: Any, clock: _Clock | None) -> None:
    """Replays while the novice wants them (after the demonstration and each attempt)."""
    while (unit := novice.next_replay()) is not None:
        novice.replayed()
        if clock is not None:
            clock.advance(seconds=30)
        _watch(novice, s.feed_answer(_command(unit)))


def _day1(novice: Any, s: Any, clock: _Clock | None, practice_rounds: int) -> dict[str, Any]:
    effects = s.start()
    if s.tutoring.proficiency is None:
        effects = s.feed_answer(str(novice.proficiency))
    _watch(novice, effects)
    _replays(novice, s, clock)
    for _ in range(practice_rounds):
        if clock is not None:
            clock.advance(minutes=3)
        s.feed_answer("practice")
        s.feed_demonstration(novice.attempt(1))
        offered = s.tutoring.offered_replay
        if offered is not None:
            unit = "whole" if not s.tutoring.shows_subtasks else int(offered)
            while novice.wants(unit):
                novice.replayed()
                _watch(novice, s.feed_answer("replay"))
        _replays(novice, s, clock)
    if clock is not None:
        clock.advance(minutes=3)
    s.feed_answer("perform")
    s.feed_demonstration(novice.attempt(1))
    day1 = novice.last
    assert s.tutoring.finished and day1 is not None
    return {"day1_record": day1, "replays": s.tutoring.total_replays}


def _retention(novice: Any, r: Any, gap: float) -> Any:
    effects = r.start()
    lines = [e.text for e in effects if isinstance(e, Say)]
    r.feed_demonstration(novice.attempt(2, instructions=lines, gap_days=gap))
    assert r.tutoring.finished
    return novice.last


def simulate_participant(
    root: Path,
    novice: Any,
    condition: str,
    clock: _Clock,
    *,
    expert: str = EXPERT_NAME,
    practice_rounds: int = PRACTICE_ROUNDS,
    gap_days: float = 3.0,
    strategies: Sequence[str] = (),
) -> dict[str, Any]:
    """Run ``novice`` through day 1 and the retention test as sessions under ``root``.

    ``condition`` only chooses the session (what the robot presents); the novice never
    sees it.
    """
    from baxter_tutor.session.novice import NoviceSession

    pid = novice.participant_id
    with NoviceSession.create(
        f"novice-{pid}",
        expert=expert,
        participant=pid,
        condition=condition,
        root=root,
        clock=clock,
        strategies=strategies,
    ) as s:
        clock.advance(minutes=1)
        out = _day1(novice, s, clock, practice_rounds)
    clock.advance(days=gap_days)
    novice.wait_days(gap_days)
    with NoviceSession.create_retention(pid, root=root, clock=clock) as r:
        gap = float(r.meta["gap_days"])
        ret = _retention(novice, r, gap)
    return {"participant": pid, "replays": out["replays"], "gap_days": gap, "retention": ret}


# ---------------------------------------------------------------------------- the cohort
@dataclass(frozen=True)
class Person:
    """One simulated participant of a study: who, in which group, their traits."""

    index: int
    condition: str
    participant: str
    proficiency: int
    gap_days: float


def draw_people(
    n_semantic: int,
    n_control: int,
    seed: int,
    *,
    gap_range: tuple[float, float] = (2.0, 5.0),
    mirror_paper: bool = False,
) -> list[Person]:
    """Participants ``S01..`` (semantic) and ``C01..`` (control), with proficiency
    (:func:`~baxter_tutor.study.novices.draw_proficiency`) and a retention gap uniform in
    ``gap_range`` days (the paper: at least two days)."""
    from baxter_tutor.study.novices import draw_proficiency

    rng = np.random.default_rng([int(seed), 7])
    people = [("semantic", f"S{i + 1:02d}") for i in range(n_semantic)]
    people += [("control", f"C{i + 1:02d}") for i in range(n_control)]
    out = []
    for i, (cond, pid) in enumerate(people):
        prof = draw_proficiency(cond, rng, mirror_paper=mirror_paper)
        gap = float(rng.uniform(*gap_range))
        out.append(Person(i, cond, pid, prof, gap))
    return out


def _novice(person: Person, seed: int, start_pose: Any, model: Any) -> Any:
    from baxter_tutor.study.novices import SimulatedNovice

    return SimulatedNovice(
        person.participant, person.proficiency, seed, start_pose=start_pose, model=model
    )


def _run_one(
    root: Path, person: Person, seed: int, practice_rounds: int, strategies: Sequence[str]
) -> None:
    from baxter_tutor.session.novice import load_expert_task
    from baxter_tutor.study.novices import DEFAULT_MODEL

    task = load_expert_task(EXPERT_NAME, root)
    nov = _novice(person, seed, task.reference.positions[0], DEFAULT_MODEL)
    clock = _Clock(STUDY_START + timedelta(hours=person.index))
    simulate_participant(
        root,
        nov,
        person.condition,
        clock,
        practice_rounds=practice_rounds,
        gap_days=person.gap_days,
        strategies=strategies,
    )


def _run_chunk(
    root: str, jobs: list[Person], seed: int, practice_rounds: int, strategies: list[str]
) -> int:
    """A worker process's share of the participants."""
    for job in jobs:
        _run_one(Path(root), job, seed, practice_rounds, strategies)
    return len(jobs)


@dataclass
class TeachingRun:
    """The result of :func:`run_teaching_experiment`: the report and the timings (s)."""

    report: Any
    sessions_dir: Path
    seconds: dict[str, float]
    settings: dict[str, Any]
    assumptions: list[dict[str, Any]] = field(default_factory=list)


def run_teaching_experiment(
    sessions_dir: str | Path,
    *,
    n_semantic: int = 20,
    n_control: int = 18,
    seed: int = 0,
    out_dir: str | Path | None = None,
    practice_rounds: int = PRACTICE_ROUNDS,
    gap_range: tuple[float, float] = (2.0, 5.0),
    mirror_paper: bool = False,
    strategies: Sequence[str] = (),
    workers: int = 2,
    progress: Callable[[int, int], None] | None = None,
) -> TeachingRun:
    """Simulate the whole study into ``sessions_dir`` (which must hold no novice sessions of
    these participants yet) and report on it (figures and tables into ``out_dir``).

    The expert session ``expert-default`` is made there if it is missing (the bundled task);
    put another finished expert session of that name there first to teach another task.
    ``workers`` processes share the participants (each participant's sessions are
    independent and seeded by their id, so the result does not depend on it).
    """
    from baxter_tutor.session.folder import SessionFolder
    from baxter_tutor.study.novices import DEFAULT_MODEL, assumptions
    from baxter_tutor.study.report import build_report

    root = Path(sessions_dir)
    root.mkdir(parents=True, exist_ok=True)
    timings: dict[str, float] = {}
    t = time.perf_counter()
    if not SessionFolder(root, EXPERT_NAME).exists():
        make_expert_session(root)
    timings["expert_session"] = time.perf_counter() - t
    plan = draw_people(n_semantic, n_control, seed, gap_range=gap_range, mirror_paper=mirror_paper)
    t = time.perf_counter()
    strat = list(strategies)
    if workers <= 1 or len(plan) < 4:
        for k, job in enumerate(plan):
            _run_one(root, job, seed, practice_rounds, strat)
            if progress is not None:
                progress(k + 1, len(plan))
    else:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            futures = [
                pool.submit(_run_chunk, str(root), plan[w::workers], seed, practice_rounds, strat)
                for w in range(workers)
            ]
            done = 0
            for f in as_completed(futures):
                done += f.result()
                if progress is not None:
                    progress(done, len(plan))
    timings["participants"] = time.perf_counter() - t
    t = time.perf_counter()
    from baxter_tutor.study.plots import SIM_CAPTION

    listed = assumptions(DEFAULT_MODEL)
    caption = (
        f"{SIM_CAPTION} One novice model for both groups: capacity {DEFAULT_MODEL.capacity} "
        f"chunks, ACT-R decay {DEFAULT_MODEL.decay:g}, threshold {DEFAULT_MODEL.threshold:g}, "
        f"label cue +{DEFAULT_MODEL.cue_strength:g}; {len(listed)} parameters in report.json."
    )
    from baxter_tutor.common.files import atomic_write_json
    from baxter_tutor.study.report import SIMULATION_MARKER

    marker = {
        "simulated": True,
        "note": "every novice here is simulated (baxter-tutor experiment teaching): one model "
        "for both groups, acting only on what it was shown; the results follow from the "
        "assumptions below and cannot confirm the paper",
        "caption": caption,
        "assumptions": listed,
    }
    atomic_write_json(root / SIMULATION_MARKER, marker)
    report = build_report(root, out_dir, caption=caption, extra={"simulated": True})
    timings["report"] = time.perf_counter() - t
    settings = {
        "n_semantic": n_semantic,
        "n_control": n_control,
        "seed": seed,
        "practice_rounds": practice_rounds,
        "gap_range_days": list(gap_range),
        "proficiency": "per group as in the paper" if mirror_paper else "one population",
        "strategies": strat,
        "expert_session": EXPERT_NAME,
        "workers": workers,
    }
    return TeachingRun(report, root, timings, settings, listed)


# ---------------------------------------------------------------------------- in memory
def _score_row(person: Person, session: str, score: Any, replays: int, watched: float) -> dict:
    from baxter_tutor.study.stats import SUBTASK_PREFIX

    row: dict[str, Any] = {
        "participant": person.participant,
        "condition": person.condition,
        "proficiency": person.proficiency,
        "session": session,
        "replays": replays,
        "rmse_time": float(score.rmse_time),
        "rmse_dtw": float(score.rmse_dtw),
        "retention_gap_days": person.gap_days if session == "retention" else float("nan"),
        "watched_s": watched,
    }
    for key, v in score.subtask_rmse().items():
        row[f"{SUBTASK_PREFIX}{key}"] = v
    return row


def simulate_pool(
    task: Any,
    people: Sequence[Person],
    *,
    seed: int = 0,
    practice_rounds: int = PRACTICE_ROUNDS,
    strategies: Sequence[str] = (),
    model: Any = None,
) -> list[dict[str, Any]]:
    """The study's protocol on the in-memory tutoring machine (no session files): two tidy
    rows per person. ``task`` is a :class:`~baxter_tutor.session.novice.TaughtTask`.

    The same machine, effects and novice calls as :func:`simulate_participant`; only the
    journal and files are left out, so a large pool for a power analysis is affordable.
    """
    from baxter_tutor.study.novices import DEFAULT_MODEL
    from baxter_tutor.tutoring.machine import NoviceTutoring

    model = DEFAULT_MODEL if model is None else model
    rows: list[dict[str, Any]] = []
    for person in people:

        def machine(phase: str, gap: float | None = None, person: Person = person) -> _Machine:
            return _Machine(
                NoviceTutoring(
                    task.subtasks,
                    task.reference,
                    task.reference_subtasks,
                    condition=person.condition,
                    phase=phase,
                    proficiency=person.proficiency,
                    task=task.task,
                    gap_days=gap,
                    participant=person.participant,
                    whole=task.whole,
                    strategies=strategies,
                )
            )

        nov = _novice(person, seed, task.reference.positions[0], model)
        d1 = machine("day1")
        out = _day1(nov, d1, None, practice_rounds)
        perf = d1.tutoring.performance
        watched = d1.tutoring.watched_seconds
        rows.append(_score_row(person, "day1", perf.score, out["replays"], watched))
        nov.wait_days(person.gap_days)
        r = machine("retention", person.gap_days)
        _retention(nov, r, person.gap_days)
        rows.append(
            _score_row(person, "retention", r.tutoring.performance.score, out["replays"], watched)
        )
    return rows


# ---------------------------------------------------------------------------- helpers
def make_bundled_expert(root: Path, task_key: str = "hello-please") -> None:
    """The expert session ``expert-default`` for a bundled task: the bundled demonstrations
    for "Hello, please"; for another task, four demonstrations by the simulated expert of
    the bundled default (skill 0.8, seed 0) of that task's gold standard."""
    from baxter_tutor.data import DEFAULT_TASK, load_task_script, task_name, task_script_path

    if task_key == DEFAULT_TASK:
        make_expert_session(root)
        return
    from baxter_tutor.study.experts import DEFAULT_SKILL, simulate_expert

    script = load_task_script(task_key)
    demos = [d.trajectory for d in simulate_expert(script, n_demos=4, skill=DEFAULT_SKILL)]
    make_expert_session(
        root,
        demos=demos,
        gold=task_script_path(task_key),
        task=task_name(task_key),
        parts=script.parts,
    )


def power_for_run(
    run: TeachingRun,
    *,
    effect: float = 0.0,
    pool: int = 0,
    reps: int = 2000,
    paper: bool = False,
) -> Any:
    """The power analysis of a teaching run (:func:`baxter_tutor.study.power.power_analysis`)
    on its participants, plus ``pool`` more per group simulated in memory."""
    from baxter_tutor.session.novice import load_expert_task
    from baxter_tutor.study.power import PAPER_P, power_analysis

    rows = list(run.report.rows)
    if pool > 0:
        task = load_expert_task(EXPERT_NAME, run.sessions_dir)
        seed = int(run.settings["seed"])
        people = [
            Person(p.index, p.condition, "pool-" + p.participant, p.proficiency, p.gap_days)
            for p in draw_people(
                pool,
                pool,
                seed + 1,
                mirror_paper=run.settings["proficiency"] != "one population",
            )
        ]
        rows += simulate_pool(task, people, seed=seed, strategies=run.settings["strategies"])
    return power_analysis(
        rows,
        effect=effect,
        n=(int(run.settings["n_semantic"]), int(run.settings["n_control"])),
        reps=reps,
        paper_p=PAPER_P if paper else None,
    )
