"""A novice session on disk: the tutoring of docs/tutoring.md, persisted so it survives a kill.

Why this layer: :class:`~baxter_tutor.tutoring.machine.NoviceTutoring` is pure and in memory;
:mod:`baxter_tutor.session.store` knows files. :class:`NoviceSession` joins them with the
expert session's rule: **every input is journalled (fsynced) before it changes the state**,
and every other file is derived from the journal. A session killed at any instant reopens at
the pending question with every acknowledged input in place.

One participant has two sessions: day 1 (``phase`` ``day1``: created from a finished expert
session) and the retention test (``phase`` ``retention``: created from the participant's
finished day-1 session, at least two days later). Files in ``<sessions root>/<name>/``:

- ``meta.json``: kind ``novice``; ``state`` ``asking`` / ``awaiting_demonstration`` /
  ``finished``; ``participant``, ``condition``, ``phase``, ``expert``, ``strategies``,
  ``started_at`` and,
  for a retention session, ``day1_session``, ``day1_performed_at``, ``gap_days``,
  ``min_gap_days``; plus ``inputs``, ``pending``, ``proficiency``, ``replays`` (derived);
- ``subtasks.json`` and ``subtasks/subtask_NN.csv``: what is taught, copied from the expert
  session at creation (so the novice session does not depend on it afterwards);
- ``whole.csv``: the whole learned motion (the expert session's semantic motion), which the
  control condition shows;
- ``reference.csv`` and ``reference.json``: what every attempt is scored against, and its
  subtasks in reference time: the expert session's gold standard when it has one, else its
  semantic motion (``reference.json``'s ``source`` says which);
- ``journal.jsonl``: records ``answer`` (``text``) and ``demonstration`` (``file``), each
  with ``question_id`` and ``clock`` (the session clock's time, :mod:`baxter_tutor.tutoring.clock`);
- ``recordings/rec_NNNN.csv``: every attempt (practice, performance), Baxter SDK CSV;
- ``scores.json`` (derived): proficiency, replays, every attempt's scores and feedback, the
  performance's scores and time, the retention gap.

Headless core: no textual, pygame, pybullet or click.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from baxter_tutor.common.errors import (
    BaxterTutorError,
    SessionError,
    SessionFileError,
    SessionNotFound,
)
from baxter_tutor.common.files import load_json
from baxter_tutor.dialogue.effects import Effect, Save
from baxter_tutor.robot.sdk_csv import read_sdk_csv_text, sdk_csv_text
from baxter_tutor.robot.trajectory import Trajectory
from baxter_tutor.session.base import (  # noqa: F401 - the STATE_* stay importable from here
    STATE_ASKING,
    STATE_DEMONSTRATION,
    STATE_FINISHED,
    SessionBase,
    create_locked,
    new_session_folder,
)
from baxter_tutor.session.base import pending_json as _pending_json
from baxter_tutor.session.base import state_of as _state_of
from baxter_tutor.session.folder import SessionFolder, list_sessions
from baxter_tutor.session.journal import Journal
from baxter_tutor.session.lock import SessionLock
from baxter_tutor.tutoring.clock import Clock, days_between, format_time
from baxter_tutor.tutoring.clock import now as clock_now
from baxter_tutor.tutoring.machine import (
    CONDITIONS,
    STRATEGIES,
    NoviceTutoring,
    TeachingSubtask,
    TutoringError,
    joint_instruction,
)
from baxter_tutor.tutoring.scoring import Subtask, place_subtasks

__all__ = [
    "DEFAULT_MIN_GAP_DAYS",
    "JOURNAL_TYPES",
    "MIN_GAP_ENV",
    "SCORES",
    "SCORES_SCHEMA_VERSION",
    "SUBTASKS",
    "NoviceSession",
    "TaughtTask",
    "find_day1_session",
    "load_expert_subtasks",
    "load_expert_task",
    "min_gap_days",
]

JOURNAL_TYPES = ("answer", "demonstration")
SUBTASKS = "subtasks.json"
SUBTASKS_DIR = "subtasks"
SCORES = "scores.json"
WHOLE = "whole.csv"
REFERENCE = "reference.csv"
REFERENCE_JSON = "reference.json"
REFERENCE_SCHEMA_VERSION = 1
#: ``reference.json``'s ``source`` when the expert session had no gold standard.
SOURCE_SEMANTIC = "semantic motion"
SUBTASKS_SCHEMA_VERSION = 1
SCORES_SCHEMA_VERSION = 1
#: The paper's retention test came "after at least two days".
DEFAULT_MIN_GAP_DAYS = 2.0
#: Environment variable overriding the minimum gap (days) below which a warning is given.
MIN_GAP_ENV = "BAXTER_TUTOR_MIN_GAP_DAYS"


def min_gap_days(value: float | None = None) -> float:
    """The minimum retention gap: ``value``, else ``$BAXTER_TUTOR_MIN_GAP_DAYS``, else 2."""
    if value is not None:
        return float(value)
    raw = os.environ.get(MIN_GAP_ENV, "").strip()
    if raw:
        try:
            return float(raw)
        except ValueError:
            raise SessionError(
                f"{MIN_GAP_ENV}={raw!r} is not a number of days", hint="e.g. 2 or 2.5"
            ) from None
    return DEFAULT_MIN_GAP_DAYS


def _bundled_reference() -> tuple[Trajectory, list[Subtask], str]:
    """The reference of a session saved before references were stored with it: the
    bundled gold standard (the only task such sessions could teach)."""
    from baxter_tutor.data import gold_spans, gold_trajectory
    from baxter_tutor.tutoring.scoring import subtasks_from_spans

    return gold_trajectory(), subtasks_from_spans(gold_spans()), "bundled gold.ctl"


# ----------------------------------------------------------------------------- expert side
@dataclass(frozen=True, eq=False)
class TaughtTask:
    """What a finished expert session gives a novice session: the task, from the session.

    ``subtasks``: the hierarchy's motions in order; ``whole``: the semantic motion (the
    pieces joined, shape ``(n, 7)``, from t = 0); ``reference`` and ``reference_subtasks``:
    what attempts are scored against (the gold standard if the expert session has one, else
    the semantic motion, with the taught pieces placed on it), ``source`` says which.
    """

    subtasks: list[TeachingSubtask]
    whole: Trajectory
    reference: Trajectory
    reference_subtasks: list[Subtask]
    source: str
    task: str
    parts: list[str]
    arm: str


def load_expert_subtasks(
    expert: str, root: str | Path | None = None
) -> tuple[list[TeachingSubtask], dict[str, Any]]:
    """The motions of the finished expert session ``expert``, in order, as taught subtasks:
    ``(subtasks, {task, parts, arm})`` (:func:`load_expert_task` gives everything)."""
    t = load_expert_task(expert, root)
    return t.subtasks, {"task": t.task, "parts": t.parts, "arm": t.arm}


def load_expert_task(expert: str, root: str | Path | None = None) -> TaughtTask:
    """The task the finished expert session ``expert`` teaches (:class:`TaughtTask`).

    The pieces are the expert session's stored subtask trajectories
    (``motions/segment_NNN.csv``, exactly the pieces its semantic motion is joined from),
    read from its derived files when they are up to date with its journal (nothing is
    written to the expert session); otherwise the session is opened, which replays its
    journal and rewrites them. Raises SessionNotFound, SessionError (not an expert session,
    not finished, no motion kept) or SessionLocked.
    """
    from baxter_tutor.dialogue.hierarchy import SemanticHierarchy
    from baxter_tutor.session.expert import JOURNAL_TYPES as EXPERT_TYPES
    from baxter_tutor.session.expert import ExpertSession, read_gold
    from baxter_tutor.session.lock import lock_holder

    folder = SessionFolder(root, expert).open()
    meta = folder.read_meta()
    if meta.get("kind") != "expert":
        raise SessionError(
            f"session '{expert}' is a {meta.get('kind')} session; --from needs an expert session"
        )
    records = Journal.read(folder.journal_path, types=EXPERT_TYPES).records
    if meta.get("inputs") != len(records) or not folder.hierarchy_path.exists():
        if lock_holder(folder.path) is not None:
            raise SessionError(
                f"expert session '{expert}' is in use and its files are not up to date",
                hint="wait until it is closed",
            )
        ExpertSession.open(expert, root=root).close()  # replays, rewrites the derived files
        meta = folder.read_meta()
    if meta.get("state") != "finished":
        raise SessionError(
            f"expert session '{expert}' is not finished: the robot has not learned the "
            "whole task yet",
            hint=f"finish it first with `baxter-tutor resume {expert}`",
        )
    side = str(meta.get("arm", "left"))
    hier = SemanticHierarchy.from_json(load_json(folder.hierarchy_path), folder.hierarchy_path)
    out: list[TeachingSubtask] = []
    for k, node in enumerate(hier.motions_in_order()):
        rel = str(node["trajectory_file"])
        full = folder.file(rel, source=folder.hierarchy_path)
        try:
            traj = read_sdk_csv_text(full.read_bytes(), full).arm(side)
        except OSError as exc:
            raise SessionFileError(
                full, f"cannot be read ({exc.strerror or exc})", hint="resume the expert session"
            ) from None
        traj = traj.relative() if traj.start != 0 else traj
        out.append(
            TeachingSubtask(
                index=k,
                label=str(node["label"]),
                part=str(node["part"]),
                instruction=joint_instruction(traj),
                trajectory=traj,
                node_id=str(node["id"]),
            )
        )
    if not out:
        raise SessionError(f"expert session '{expert}' kept no motion: there is nothing to teach")
    whole = _read_arm(folder.semantic_path, side)
    gold = read_gold(folder, side)
    if gold is None:
        reference, source = whole, SOURCE_SEMANTIC
    else:
        reference, source = gold.trajectory, gold.file
    if gold is not None and gold.subtasks is not None:
        ref_subs = list(gold.subtasks)
    else:
        ref_subs = place_subtasks(
            [s.trajectory for s in out], [(s.label, s.part) for s in out], reference
        )
    return TaughtTask(out, whole, reference, ref_subs, source, hier.task, list(hier.parts), side)


def _read_arm(path: Path, side: str) -> Trajectory:
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise SessionFileError(
            path, f"cannot be read ({exc.strerror or exc})", hint="resume the expert session"
        ) from None
    traj = read_sdk_csv_text(raw, path).arm(side)
    return traj.relative() if traj.start != 0 else traj


def _task_files(t: TaughtTask) -> dict[str, str | bytes]:
    """The files a day-1 session stores so it never needs the expert session again."""
    doc = {
        "schema_version": REFERENCE_SCHEMA_VERSION,
        "source": t.source,
        "subtasks": [
            {"label": s.label, "part": s.part, "start": s.start, "end": s.end}
            for s in t.reference_subtasks
        ],
    }
    files: dict[str, str | bytes] = dict(_subtask_files(t.subtasks, t.arm))
    files[WHOLE] = sdk_csv_text(t.whole)
    files[REFERENCE] = sdk_csv_text(t.reference)
    files[REFERENCE_JSON] = json.dumps(doc, indent=1, allow_nan=False) + "\n"
    return files


def _read_reference(folder: SessionFolder, side: str) -> tuple[Trajectory, list[Subtask], str]:
    """reference.csv and reference.json of a novice session (the bundled gold for a session
    saved before they existed)."""
    path = folder.path / REFERENCE_JSON
    if not path.exists():
        return _bundled_reference()
    doc = load_json(path)
    try:
        if doc["schema_version"] != REFERENCE_SCHEMA_VERSION:
            raise ValueError(f"schema version {doc['schema_version']!r}")
        subs = [
            Subtask(str(d["label"]), str(d["part"]), float(d["start"]), float(d["end"]))
            for d in doc["subtasks"]
        ]
        source = str(doc["source"])
    except (KeyError, TypeError, ValueError) as exc:
        raise SessionFileError(
            path, f"is not a reference document ({exc})", hint="reference.json was damaged"
        ) from None
    return _read_arm(folder.path / REFERENCE, side), subs, source


def _subtask_file(k: int) -> str:
    return f"{SUBTASKS_DIR}/subtask_{k + 1:02d}.csv"


def _subtask_files(subtasks: Sequence[TeachingSubtask], side: str) -> dict[str, str]:
    doc = {
        "schema_version": SUBTASKS_SCHEMA_VERSION,
        "arm": side,
        "subtasks": [{**s.to_json(), "file": _subtask_file(s.index)} for s in subtasks],
    }
    files = {SUBTASKS: json.dumps(doc, indent=1, allow_nan=False) + "\n"}
    for s in subtasks:
        files[_subtask_file(s.index)] = sdk_csv_text(s.trajectory)
    return files


def _read_subtasks(folder: SessionFolder, side: str) -> list[TeachingSubtask]:
    path = folder.path / SUBTASKS
    doc = load_json(path)

    def bad(problem: str) -> SessionFileError:
        return SessionFileError(path, problem, hint="subtasks.json was damaged; restore it")

    if not isinstance(doc, dict) or doc.get("schema_version") != SUBTASKS_SCHEMA_VERSION:
        raise bad("is not a subtasks document of schema version 1")
    items = doc.get("subtasks")
    if not isinstance(items, list) or not items:
        raise bad("has no subtasks")
    out = []
    for k, item in enumerate(items):
        try:
            rel = str(item["file"])
            full = folder.file(rel, source=path)
            traj = read_sdk_csv_text(full.read_bytes(), full).arm(side)
            out.append(
                TeachingSubtask(
                    index=int(item["index"]),
                    label=str(item["label"]),
                    part=str(item["part"]),
                    instruction=str(item["instruction"]),
                    trajectory=traj,
                    node_id=str(item.get("node_id", "")),
                )
            )
        except (KeyError, TypeError, ValueError, OSError) as exc:
            raise bad(f"subtask {k} is unusable ({exc})") from None
        if out[-1].index != k:
            raise bad(f"subtask {k} has index {out[-1].index}")
    return out


# ----------------------------------------------------------------------------- finding
def find_day1_session(participant: str, root: str | Path | None = None) -> str:
    """The name of ``participant``'s day-1 novice session under ``root``.

    Raises SessionNotFound (none) or SessionError (several: name one with ``--session``).
    Unreadable sessions are passed over.
    """
    found = [
        name
        for name, meta in _novice_metas(root)
        if meta.get("phase") == "day1" and meta.get("participant") == participant
    ]
    if not found:
        raise SessionNotFound(
            f"no day-1 session of participant '{participant}' in {SessionFolder(root, 'x').root}",
            hint="run `baxter-tutor novice --from EXPERT --participant ID --condition ...` first",
        )
    if len(found) > 1:
        raise SessionError(
            f"participant '{participant}' has several day-1 sessions: {', '.join(found)}",
            hint="name the one to use with --day1 NAME",
        )
    return found[0]


def _novice_metas(root: str | Path | None) -> list[tuple[str, dict[str, Any]]]:
    """(name, meta) of every readable novice session under ``root``."""
    out = []
    for info in list_sessions(root):
        if info.problem is not None or info.kind != "novice":
            continue
        try:
            meta = SessionFolder(root, info.name).read_meta()
        except BaxterTutorError:
            continue
        out.append((info.name, meta))
    return out


# ----------------------------------------------------------------------------- the session
class NoviceSession(SessionBase):
    """One novice session: a locked session folder plus the tutoring rebuilt from its journal.

    Make one with :meth:`create` (day 1, from a finished expert session), :meth:`create_retention`
    (the retention test of a participant) or :meth:`open`. Then :meth:`start` and feed inputs
    with :meth:`feed_answer` / :meth:`feed_demonstration`; each returns the tutoring's effects
    *after* the input is durably journalled. :meth:`close` releases the lock.

    Attributes: ``name``, ``folder``, ``tutoring`` (the live :class:`NoviceTutoring`: read
    it, do not feed it), ``side``, ``participant``, ``condition``, ``phase``, ``subtasks``,
    ``warnings`` (for stderr: a stale lock taken over, a torn journal tail, a retention gap
    below the minimum), ``meta`` (meta.json as read at open/creation).
    """

    KIND = "novice"
    KIND_PHRASE = "a novice one"
    JOURNAL_TYPES = JOURNAL_TYPES
    ERROR = TutoringError
    NOUN = "attempt"
    FINISHED_ANSWER = NoviceTutoring.FINISHED
    FINISHED_RECORDING = "the session is finished"
    ARM_HINT_TAIL = ""
    REPLAY_FINISHED = "the session finished"
    REPLAY_FINISHED_HINT = None
    REPLAY_MISMATCH_HINT = "the journal does not belong to this session, or was edited"

    def __init__(
        self,
        folder: SessionFolder,
        lock: SessionLock,
        meta: dict[str, Any],
        tutoring: NoviceTutoring,
        start_effects: list[Effect],
        *,
        clock: Clock | None = None,
        warnings: Sequence[str] = (),
    ) -> None:
        super().__init__(
            folder, lock, tutoring, str(meta.get("arm", "left")), start_effects, warnings
        )
        self.meta = dict(meta)
        self.tutoring = tutoring
        self.participant = str(meta["participant"])
        self.condition = str(meta["condition"])
        self.phase = str(meta["phase"])
        self._clock: Clock = clock or clock_now
        self._clocks: list[str] = []  # clock of each applied record
        self._meta_state = meta.get("state")
        self._meta_proficiency = meta.get("proficiency")

    # ------------------------------------------------------------------ construction
    @staticmethod
    def _machine(
        meta: dict[str, Any],
        subtasks: Sequence[TeachingSubtask],
        reference: tuple[Trajectory, list[Subtask], str],
        whole: Trajectory | None,
    ) -> NoviceTutoring:
        prof = meta.get("proficiency_given")
        return NoviceTutoring(
            subtasks,
            reference[0],
            reference[1],
            condition=str(meta["condition"]),
            phase=str(meta["phase"]),
            proficiency=None if prof is None else int(prof),
            task=str(meta.get("task", "the task")),
            gap_days=meta.get("gap_days"),
            participant=str(meta["participant"]),
            whole=whole,
            strategies=tuple(meta.get("strategies") or ()),
        )

    @classmethod
    def _create(
        cls,
        name: str,
        meta: dict[str, Any],
        files: dict[str, str | bytes],
        subtasks: Sequence[TeachingSubtask],
        root: str | Path | None,
        clock: Clock | None,
        warnings: Sequence[str] = (),
        *,
        reference: tuple[Trajectory, list[Subtask], str],
        whole: Trajectory | None,
    ) -> NoviceSession:
        folder = new_session_folder(root, name, f"baxter-tutor novice --session {name}")
        tutoring = cls._machine(meta, subtasks, reference, whole)
        start_effects = tutoring.start()
        meta = {
            **meta,
            "reference": reference[2],
            "state": _state_of(tutoring),
            "inputs": 0,
            "pending": _pending_json(tutoring),
            "proficiency": tutoring.proficiency,
            "replays": 0,
        }
        lock = create_locked(folder, "novice", meta, files)
        session = cls(
            folder,
            lock,
            folder.read_meta(),
            tutoring,
            start_effects,
            clock=clock,
            warnings=warnings,
        )
        session._write_scores()
        return session

    @classmethod
    def create(
        cls,
        name: str,
        *,
        expert: str,
        participant: str,
        condition: str,
        proficiency: int | None = None,
        root: str | Path | None = None,
        clock: Clock | None = None,
        strategies: Sequence[str] = (),
    ) -> NoviceSession:
        """A new day-1 session teaching what the finished expert session ``expert`` learned.

        ``proficiency`` (1-5) when given on the command line; None: the robot asks.
        ``strategies``: teaching strategies on (:data:`~baxter_tutor.tutoring.machine.STRATEGIES`;
        none by default, as in the paper). Copies the subtasks, the whole motion and the
        reference into the new session (one atomic step) and takes its lock.
        """
        if condition not in CONDITIONS:
            raise SessionError(
                f"condition must be semantic or control, not {condition!r}",
                hint="--condition semantic or --condition control",
            )
        if not participant or not participant.strip():
            raise SessionError("the participant needs an id", hint="--participant P01")
        if proficiency is not None and not 1 <= int(proficiency) <= 5:
            raise SessionError(
                f"proficiency must be a whole number from 1 to 5, not {proficiency!r}"
            )
        unknown = [x for x in strategies if x not in STRATEGIES]
        if unknown:
            raise SessionError(
                f"unknown teaching strategy {unknown[0]!r}",
                hint=f"the strategies are: {', '.join(STRATEGIES)}",
            )
        SessionFolder(root, name)  # validates the name before any work
        t = load_expert_task(expert, root)
        t0 = (clock or clock_now)()
        meta = {
            "task": t.task,
            "parts": t.parts,
            "arm": t.arm,
            "participant": participant.strip(),
            "condition": condition,
            "phase": "day1",
            "expert": expert,
            "strategies": list(dict.fromkeys(strategies)),
            "proficiency_given": None if proficiency is None else int(proficiency),
            "started_at": format_time(t0),
        }
        return cls._create(
            name,
            meta,
            _task_files(t),
            t.subtasks,
            root,
            clock,
            reference=(t.reference, t.reference_subtasks, t.source),
            whole=t.whole,
        )

    @classmethod
    def create_retention(
        cls,
        participant: str,
        *,
        root: str | Path | None = None,
        name: str | None = None,
        day1: str | None = None,
        clock: Clock | None = None,
        min_gap: float | None = None,
    ) -> NoviceSession:
        """The retention test of ``participant``: a new session (default name
        ``<day-1 name>-retention``), or the unfinished one if it exists already.

        The day-1 session (``day1``, else found by participant id) must be finished. The gap
        since its performance is recorded (``gap_days``); below ``min_gap`` days
        (:func:`min_gap_days`) ``warnings`` says so, and the test runs anyway.
        """
        day1_name = day1 or find_day1_session(participant, root)
        with cls.open(day1_name, root=root) as d1:
            if d1.phase != "day1":
                raise SessionError(f"session '{day1_name}' is not a day-1 session")
            if d1.participant != participant:
                raise SessionError(
                    f"session '{day1_name}' belongs to participant '{d1.participant}', "
                    f"not '{participant}'"
                )
            if not d1.finished:
                raise SessionError(
                    f"participant '{participant}' has not finished day 1 (session '{day1_name}')",
                    hint=f"finish it with `baxter-tutor novice --session {day1_name}`",
                )
            performed_at = d1.performed_at
            d1_meta = d1.meta
            proficiency = d1.tutoring.proficiency
            replays = d1.tutoring.total_replays
            watched = d1.tutoring.watched_seconds
            files: dict[str, str | bytes] = {}
            for rel in (SUBTASKS, WHOLE, REFERENCE, REFERENCE_JSON):
                if (d1.folder.path / rel).exists():
                    files[rel] = d1.folder.file(rel).read_bytes()
            for s in d1.subtasks:
                rel = _subtask_file(s.index)
                files[rel] = d1.folder.file(rel).read_bytes()
            subtasks = list(d1.subtasks)
            tut = d1.tutoring
            reference = (tut.gold, list(tut.gold_subtasks), str(d1.meta.get("reference", "")))
            whole = tut.whole
        rname = name or f"{day1_name}-retention"
        folder = SessionFolder(root, rname)
        if folder.exists():
            found = cls.open(rname, root=root, clock=clock)
            if found.phase != "retention" or found.participant != participant:
                found.close()
                raise SessionError(f"session '{rname}' exists and is not this retention test")
            if found.finished:
                found.close()
                raise SessionError(
                    f"participant '{participant}' has already done the retention test "
                    f"(session '{rname}')"
                )
            return found
        t = (clock or clock_now)()
        assert performed_at is not None
        gap = days_between(performed_at, t)
        minimum = min_gap_days(min_gap)
        warnings = []
        if gap < minimum:
            warnings.append(
                f"only {gap:.2f} days have passed since day 1 of participant '{participant}' "
                f"(the minimum is {minimum:g}; the paper's retention test came at least two "
                "days later). The test runs and the real gap is recorded."
            )
        meta = {
            "task": d1_meta.get("task", "the task"),
            "parts": d1_meta.get("parts", []),
            "arm": d1_meta.get("arm", "left"),
            "participant": participant,
            "condition": d1_meta["condition"],
            "phase": "retention",
            "expert": d1_meta.get("expert"),
            "strategies": list(d1_meta.get("strategies") or ()),
            "proficiency_given": proficiency,
            "started_at": format_time(t),
            "day1_session": day1_name,
            "day1_performed_at": performed_at,
            "day1_replays": replays,
            "day1_watched_seconds": watched,
            "gap_days": gap,
            "min_gap_days": minimum,
        }
        return cls._create(
            rname, meta, files, subtasks, root, clock, warnings, reference=reference, whole=whole
        )

    @classmethod
    def open(
        cls, name: str, root: str | Path | None = None, *, clock: Clock | None = None
    ) -> NoviceSession:
        """Reopen a saved novice session at its pending question (replays the journal)."""
        return cls._open(name, root, clock=clock)

    @classmethod
    def _check_meta(cls, folder: SessionFolder, meta: dict[str, Any]) -> None:
        for key in ("participant", "condition", "phase"):
            if not isinstance(meta.get(key), str):
                raise SessionFileError(folder.meta_path, f"'{key}' is missing or not a string")

    @classmethod
    def _rebuild(
        cls,
        folder: SessionFolder,
        lock: SessionLock,
        meta: dict[str, Any],
        warnings: list[str],
        **kw: Any,
    ) -> NoviceSession:
        side = str(meta.get("arm", "left"))
        subtasks = _read_subtasks(folder, side)
        reference = _read_reference(folder, side)
        whole = _read_arm(folder.path / WHOLE, side) if (folder.path / WHOLE).exists() else None
        try:
            tutoring = cls._machine(meta, subtasks, reference, whole)
        except TutoringError as exc:
            raise SessionFileError(folder.meta_path, exc.message) from None
        start_effects = tutoring.start()
        return cls(
            folder, lock, meta, tutoring, start_effects, clock=kw["clock"], warnings=warnings
        )

    def _replayed(self, rec: dict[str, Any]) -> None:
        self._clocks.append(str(rec.get("clock") or rec.get("time")))

    def _unreadable_recording(self, rel: str, line: int, exc: OSError) -> SessionFileError:
        return SessionFileError(
            self.folder.journal_path, f"the recording {rel} is unusable: {exc}", line=line
        )

    # ------------------------------------------------------------------ state
    # pending, finished, state, n_inputs: SessionBase.
    @property
    def subtasks(self) -> tuple[TeachingSubtask, ...]:
        return self.tutoring.subtasks

    @property
    def semantic(self) -> bool:
        return self.condition == "semantic"

    @property
    def shows_subtasks(self) -> bool:
        """Day 1 shows labelled subtasks (semantic) or the whole motion (control)."""
        return self.tutoring.shows_subtasks

    @property
    def whole(self) -> Trajectory:
        """The whole learned motion the control condition shows."""
        return self.tutoring.whole

    @property
    def task(self) -> str:
        return self.tutoring.task

    @property
    def total_replays(self) -> int:
        return self.tutoring.total_replays

    @property
    def replays(self) -> dict[int, int]:
        """Replays asked per subtask index (0-based), only those asked at least once."""
        return {k: n for k, n in enumerate(self.tutoring.replay_counts) if n}

    @property
    def performed_at(self) -> str | None:
        """The session clock's time of the recorded performance (ISO), or None."""
        perf = self.tutoring.performance
        if perf is None:
            return None
        for h, c in zip(self.tutoring.history, self._clocks, strict=False):
            if h["type"] == "demonstration" and h.get("file") == perf.file:
                return c
        return None

    def caption(self, index: int) -> str:
        """What is shown beside the playback of subtask ``index`` in this condition."""
        return self.subtasks[index].caption(self.condition)

    # ------------------------------------------------------------------ inputs
    # start(), feed_answer(text) / feed(text), feed_demonstration(traj) / feed_demo(traj):
    # SessionBase (journal first, then the tutoring, then the derived files; an attempt is
    # scored as read back from its file, so a replay sees the same numbers).
    def prompt_effects(self) -> list[Effect]:
        """What puts the pending question back (the Ask, and the recording request)."""
        return self.tutoring.prompt_effects()

    def _wanted_joints(self) -> Sequence[str]:
        return self.tutoring.gold.joint_names

    def _append(self, record: dict[str, Any]) -> None:
        # Every record carries the session clock's time, so a replay sees the same times.
        stamp = format_time(self._clock())
        super()._append({**record, "clock": stamp})
        self._clocks.append(stamp)

    # Convenience for front ends (the TUI's novice screen).
    def replay(self, index: int) -> list[Effect]:
        """Ask to see subtask ``index`` (0-based) again: ``feed_answer("replay N")``."""
        return self.feed_answer(f"replay {int(index) + 1}")

    def practice(self, traj: Trajectory) -> list[Effect]:
        """A whole practice attempt: ``practice`` (unless already awaited) then the recording."""
        effects: list[Effect] = []
        if self.tutoring.stage != "practice":
            effects += self.feed_answer("practice")
        return effects + self.feed_demonstration(traj)

    def perform(self, traj: Trajectory) -> list[Effect]:
        """The recorded performance: ``perform`` (on day 1, unless awaited) then the recording."""
        effects: list[Effect] = []
        if self.tutoring.stage not in ("perform", "retention"):
            effects += self.feed_answer("perform")
        return effects + self.feed_demonstration(traj)

    # ------------------------------------------------------------------ files
    def scores(self) -> dict[str, Any]:
        """The scores.json document (JSON-ready)."""
        t = self.tutoring
        perf = t.performance
        keys = [s.key for s in perf.score.subtasks] if perf else []
        doc: dict[str, Any] = {
            "schema_version": SCORES_SCHEMA_VERSION,
            "session": self.name,
            "participant": self.participant,
            "condition": self.condition,
            "phase": self.phase,
            "expert": self.meta.get("expert"),
            "proficiency": t.proficiency,
            "replays": (
                int(self.meta.get("day1_replays", 0))
                if self.phase == "retention"
                else t.total_replays
            ),
            "shown": "subtasks" if t.shows_subtasks else "whole task",
            "strategies": list(t.strategies),
            "reference": self.meta.get("reference"),
            "watched_seconds": (
                float(self.meta.get("day1_watched_seconds", 0.0))
                if self.phase == "retention"
                else t.watched_seconds
            ),
            "replays_per_subtask": list(t.replay_counts),
            "replay_log": [k + 1 for k in t.replay_log],
            "subtasks": [s.to_json() for s in t.subtasks],
            "practice": [a.to_json() for a in t.practice_attempts],
            "performance": None
            if perf is None
            else {**perf.to_json(), "recorded_at": self.performed_at},
            "subtask_keys": keys,
            "started_at": self.meta.get("started_at"),
            "retention_gap_days": self.meta.get("gap_days"),
            "day1_session": self.meta.get("day1_session"),
            "finished": t.finished,
            "journal_records": self._n_records,
        }
        return doc

    def _write_scores(self) -> None:
        self.folder.write_json(SCORES, self.scores())

    def _persist(self, effects: Sequence[Effect] = (), *, force: bool = False) -> None:
        """Rewrite what the last input changed. scores.json: after a scored attempt (and on
        open). meta.json (``state``, ``inputs``, ``pending``, ``proficiency``, ``replays``):
        when the state or the proficiency changes, after a scored attempt, and on open; a
        replay alone changes neither (each is one journal line, the source of truth), which
        keeps the replay-heavy first day to one fsynced write per replay."""
        saves = [w for e in effects if isinstance(e, Save) for w in e.what]
        t = self.tutoring
        state = _state_of(t)
        if force or "scores" in saves:
            self._write_scores()
        if (
            force
            or "scores" in saves
            or state != self._meta_state
            or (t.proficiency != self._meta_proficiency)
        ):
            self.folder.update_meta(
                state=state,
                inputs=self._n_records,
                pending=_pending_json(t),
                proficiency=t.proficiency,
                replays=t.total_replays,
            )
            self._meta_state = state
            self._meta_proficiency = t.proficiency

    # ------------------------------------------------------------------ closing
    # close() and the context manager: SessionBase.
    def __enter__(self) -> NoviceSession:
        return self

    def __repr__(self) -> str:
        return (
            f"NoviceSession({self.name!r}, {self.participant!r}, {self.condition!r}, "
            f"{self.phase!r}, state={self.state!r}, inputs={self._n_records})"
        )
