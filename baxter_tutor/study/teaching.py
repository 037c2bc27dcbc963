"""``baxter-tutor experiment teaching``: the paper's section 5 study on simulated novices.

One expert session (the bundled default expert's demonstrations, answered by the simulated
expert, :mod:`baxter_tutor.study.oracle`) teaches; then each simulated participant
(:class:`baxter_tutor.study.novices.SimulatedNovice`) goes through the **same**
:class:`~baxter_tutor.session.novice.NoviceSession` protocol a person does, fed call by call:
the proficiency answer, the demonstration of every subtask, ``replay N`` while the novice
wants to see a subtask again, three ``practice`` attempts each followed by the feedback and
``replay`` of the subtask it names while wanted, ``perform``; and days later (a simulated gap,
through the session clock) the retention session with its one performance. Every session is
journalled and scored on disk like a real one, and the report is
:func:`baxter_tutor.study.report.build_report` over that folder.

It is a simulation, not evidence about people: docs/study.md lists the model's assumptions.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any

import numpy as np

from baxter_tutor.dialogue.effects import Play

__all__ = [
    "EXPERT_NAME",
    "TeachingRun",
    "make_expert_session",
    "run_teaching_experiment",
    "simulate_participant",
]

EXPERT_NAME = "expert-default"
#: The simulated study's first day (any fixed date: only differences matter).
STUDY_START = datetime(2025, 3, 3, 9, 0, tzinfo=UTC)


class _Clock:
    """A settable clock for the sessions (the simulated time)."""

    def __init__(self, t: datetime) -> None:
        self.t = t

    def __call__(self) -> datetime:
        return self.t

    def advance(self, **kw: float) -> None:
        self.t = self.t + timedelta(**kw)


def make_expert_session(root: Path, name: str = EXPERT_NAME) -> None:
    """Create and finish the bundled default expert's session, answered by the oracle."""
    from baxter_tutor.dialogue.effects import RequestDemonstration
    from baxter_tutor.session.expert import ExpertSession
    from baxter_tutor.study.oracle import default_oracle

    with ExpertSession.create(name, root=root) as s:
        oracle = default_oracle(s.dialogue.learned_trajectory, arm=s.side)  # type: ignore[arg-type]
        s.start()
        while not s.finished:
            lines = oracle.answer_pending(s.dialogue)
            if lines and lines[0].strip() == "script":
                req = next(
                    e for e in s.dialogue.prompt_effects() if isinstance(e, RequestDemonstration)
                )
                s.feed_demonstration(oracle.demonstration_trajectory(lines, req.start_pose))
            else:
                for ln in lines:
                    s.feed_answer(ln)


def _watch_played(novice: Any, session: Any, effects: list[Any], skip: int | None = None) -> None:
    """The novice watched every subtask played (each gold input it carries), except the
    gold input ``skip`` (already counted by ``wants_replay``)."""
    for e in effects:
        if isinstance(e, Play) and e.segment_index is not None:
            for g in session.tutoring.gold_indices_of(e.segment_index):
                if g != skip:
                    novice.watch(g)


def simulate_participant(
    root: Path,
    novice: Any,
    clock: _Clock,
    *,
    expert: str = EXPERT_NAME,
    practice_rounds: int = 3,
    gap_days: float = 3.0,
) -> dict[str, Any]:
    """Run ``novice`` (a SimulatedNovice) through day 1 and the retention test as sessions."""
    from baxter_tutor.session.novice import NoviceSession

    pid = novice.participant_id
    name = f"novice-{pid}"
    with NoviceSession.create(
        name, expert=expert, participant=pid, condition=novice.condition, root=root, clock=clock
    ) as s:
        s.start()
        clock.advance(minutes=1)
        _watch_played(novice, s, s.feed_answer(str(novice.proficiency)))
        for g in range(novice.n_subtasks):
            while novice.wants_replay(g):
                k = s.tutoring.teaching_index_of_gold(g)
                _watch_played(novice, s, s.feed_answer(f"replay {k + 1}"), skip=g)
        for r in range(practice_rounds):
            clock.advance(minutes=3)
            s.feed_answer("practice")
            s.feed_demonstration(novice.attempt(1, r))
            score = s.tutoring.practice_attempts[-1].score
            worst = score.replay_suggestion()
            if worst is not None and s.tutoring.offered_replay is not None:
                while novice.wants_replay(worst):
                    _watch_played(novice, s, s.feed_answer("replay"), skip=worst)
        clock.advance(minutes=3)
        s.feed_answer("perform")
        s.feed_demonstration(novice.attempt(1, practice_rounds))
        assert s.finished
        replays = s.total_replays
    clock.advance(days=gap_days)
    with NoviceSession.create_retention(pid, root=root, clock=clock) as ret:
        ret.start()
        gap = float(ret.meta["gap_days"])
        ret.feed_demonstration(novice.attempt(2, 0, gap))
        assert ret.finished
    return {"participant": pid, "replays": replays, "gap_days": gap}


def _run_one(
    root: Path, job: tuple[int, str, str, int, float], seed: int, practice_rounds: int, script: Any
) -> None:
    from baxter_tutor.study.novices import DEFAULT_MODEL, SimulatedNovice

    i, cond, pid, prof, gap = job
    nov = SimulatedNovice(pid, cond, prof, seed, script=script, model=DEFAULT_MODEL)
    clock = _Clock(STUDY_START + timedelta(hours=i))
    simulate_participant(root, nov, clock, practice_rounds=practice_rounds, gap_days=gap)


def _run_chunk(root: str, jobs: list[Any], seed: int, practice_rounds: int) -> int:
    """A worker process's share of the participants."""
    from baxter_tutor.data import load_gold_script

    script = load_gold_script()
    for job in jobs:
        _run_one(Path(root), tuple(job), seed, practice_rounds, script)
    return len(jobs)


@dataclass
class TeachingRun:
    """The result of :func:`run_teaching_experiment`: the report and the timings (s)."""

    report: Any
    sessions_dir: Path
    seconds: dict[str, float]
    settings: dict[str, Any]


def run_teaching_experiment(
    sessions_dir: str | Path,
    *,
    n_semantic: int = 20,
    n_control: int = 18,
    seed: int = 0,
    out_dir: str | Path | None = None,
    practice_rounds: int = 3,
    gap_range: tuple[float, float] = (2.0, 5.0),
    mirror_paper: bool = True,
    workers: int = 2,
    progress: Callable[[int, int], None] | None = None,
) -> TeachingRun:
    """Simulate the whole study into ``sessions_dir`` (which must hold no novice sessions of
    these participants yet) and report on it (figures and tables into ``out_dir``).

    Participants ``S01..`` (semantic) and ``C01..`` (control); proficiency and retention gap
    drawn as :func:`baxter_tutor.study.novices.simulate_cohort` draws them (the same seed gives
    the same people), so the session-driven study and the direct simulation agree.
    ``workers`` processes share the participants (each participant's sessions are
    independent and seeded by their id, so the result does not depend on it).
    """
    from baxter_tutor.data import load_gold_script
    from baxter_tutor.session.folder import SessionFolder
    from baxter_tutor.study.novices import draw_proficiency
    from baxter_tutor.study.report import build_report

    root = Path(sessions_dir)
    root.mkdir(parents=True, exist_ok=True)
    timings: dict[str, float] = {}
    t = time.perf_counter()
    if not SessionFolder(root, EXPERT_NAME).exists():
        make_expert_session(root)
    timings["expert_session"] = time.perf_counter() - t
    script = load_gold_script()
    rng = np.random.default_rng([int(seed), 7])
    people = [("semantic", f"S{i + 1:02d}") for i in range(n_semantic)]
    people += [("control", f"C{i + 1:02d}") for i in range(n_control)]
    t = time.perf_counter()
    plan = []
    for i, (cond, pid) in enumerate(people):
        prof = draw_proficiency(cond, rng, mirror_paper=mirror_paper)
        gap = float(rng.uniform(*gap_range))
        plan.append((i, cond, pid, prof, gap))
    if workers <= 1 or len(plan) < 4:
        for k, job in enumerate(plan):
            _run_one(root, job, seed, practice_rounds, script)
            if progress is not None:
                progress(k + 1, len(plan))
    else:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            futures = [
                pool.submit(_run_chunk, str(root), plan[w::workers], seed, practice_rounds)
                for w in range(workers)
            ]
            done = 0
            for f in as_completed(futures):
                done += f.result()
                if progress is not None:
                    progress(done, len(plan))
    timings["participants"] = time.perf_counter() - t
    t = time.perf_counter()
    report = build_report(root, out_dir)
    timings["report"] = time.perf_counter() - t
    settings = {
        "n_semantic": n_semantic,
        "n_control": n_control,
        "seed": seed,
        "practice_rounds": practice_rounds,
        "gap_range_days": list(gap_range),
        "mirror_paper": mirror_paper,
        "expert_session": EXPERT_NAME,
        "workers": workers,
    }
    return TeachingRun(report, root, timings, settings)
