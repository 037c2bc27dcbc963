"""An expert session on disk: the dialogue of docs/dialogue.md, persisted so it survives a kill.

Why this layer: the dialogue core (:class:`~baxter_tutor.dialogue.machine.ExpertDialogue`) is
pure and in memory; the storage layer (:mod:`baxter_tutor.session.store`) knows files but not
dialogue. :class:`ExpertSession` joins them with one rule: **every input is journalled
(fsynced) before it changes the state**, and every other file is derived from the journal.
So a session killed at any instant reopens at the exact pending question with every
acknowledged answer in place, and reopening never re-learns (the learned motion and its
segments are stored once, at creation, and read back bit for bit).

Files it writes in ``<sessions root>/<name>/`` (see docs/sessions.md and docs/transcripts.md):
``meta.json`` (kind ``expert``; ``state`` is ``asking``, ``awaiting_demonstration`` or
``finished``), ``demos/demo_NNNN.csv``, ``learned.csv`` (the learned motion: DBA +
projection, no dialogue),
``segments.json``, ``journal.jsonl`` (records ``answer``, ``demonstration``, ``undo``),
``recordings/rec_NNNN.csv``, and the derived ``hierarchy.json``, ``semantic.csv`` and
``motions/segment_NNN.csv``. When the task's gold standard is given (``gold``: a control
script or a recorded CSV; the bundled demonstrations come with the bundled gold) it is stored
as ``gold.ctl`` or ``gold.csv`` and named in meta.json's ``gold``: the novice sessions taught
from this session are scored against it, and the simulated expert answers from it.

Headless core: no textual, pygame, pybullet or click.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from baxter_tutor.common.errors import BaxterTutorError, SessionFileError
from baxter_tutor.common.files import load_json
from baxter_tutor.dialogue.effects import Effect, Note, Save
from baxter_tutor.dialogue.machine import (
    DEFAULT_STILL_THRESHOLD,
    DialogueError,
    ExpertDialogue,
    check_task,
)
from baxter_tutor.dialogue.matching import check_spread, segment_spread
from baxter_tutor.dialogue.phrases import NOTE_NOTHING_TO_UNDO
from baxter_tutor.robot.control_script import ControlScript
from baxter_tutor.robot.sdk_csv import read_sdk_csv_text, sdk_csv_text
from baxter_tutor.robot.trajectory import Trajectory
from baxter_tutor.session.base import (
    STATE_ASKING,
    STATE_DEMONSTRATION,
    STATE_FINISHED,
    SessionBase,
    create_locked,
    new_session_folder,
)
from baxter_tutor.session.base import pending_json as _pending_json
from baxter_tutor.session.base import state_of as _state_of
from baxter_tutor.session.folder import SessionFolder
from baxter_tutor.session.lock import SessionLock

__all__ = [
    "JOURNAL_TYPES",
    "SEGMENTS_SCHEMA_VERSION",
    "STATE_ASKING",
    "STATE_DEMONSTRATION",
    "STATE_FINISHED",
    "ExpertSession",
    "GOLD_CSV",
    "GOLD_SCRIPT",
    "GoldSource",
    "StoredSegment",
    "TaskGold",
    "gold_files",
    "read_gold",
]

#: Journal record types of an expert session.
JOURNAL_TYPES = ("answer", "demonstration", "undo")
#: ``schema_version`` of segments.json.
SEGMENTS_SCHEMA_VERSION = 1
MOTIONS_DIR = "motions"
#: Where an expert session keeps the task's gold standard (one of the two, or neither).
GOLD_SCRIPT = "gold.ctl"
GOLD_CSV = "gold.csv"

#: A gold standard as given to :meth:`ExpertSession.create`: a ``.ctl`` control script or a
#: Baxter SDK ``.csv`` (a path), or a parsed :class:`ControlScript`.
GoldSource = str | Path | ControlScript


@dataclass(frozen=True, eq=False)
class TaskGold:
    """The task's gold standard as an expert session stores it.

    ``trajectory``: the arm's 7 joints from t = 0 (shape ``(n, 7)``); ``script``: the control
    script (labelled inputs) when the gold is one, else None; ``subtasks``: one
    :class:`~baxter_tutor.tutoring.scoring.Subtask` per scripted input, None for a CSV gold
    (no labelled inputs: the novice session places the taught pieces on it).
    """

    file: str
    trajectory: Trajectory
    script: ControlScript | None
    subtasks: list[Any] | None


def gold_files(gold: GoldSource, arm: str) -> dict[str, str]:
    """The file (``{name: text}``) a new expert session stores for ``gold``, checked first:
    a control script must parse and be for ``arm``; a CSV must read as a recording."""
    from baxter_tutor.common.errors import InputFileError
    from baxter_tutor.robot.control_script import format_control_script, load_control_script
    from baxter_tutor.robot.sdk_csv import read_sdk_csv

    if isinstance(gold, ControlScript):
        script, text = gold, format_control_script(gold)
    else:
        path = Path(gold)
        if path.suffix.lower() == ".csv":
            return {GOLD_CSV: sdk_csv_text(read_sdk_csv(path).arm(arm))}
        script = load_control_script(path)
        text = path.read_text(encoding="utf-8")
    if script.arm != arm:
        raise InputFileError(
            script.path or "gold",
            f"is a gold standard for the {script.arm} arm; the session teaches the {arm} arm",
            hint="give a gold standard for the same arm (--arm)",
        )
    return {GOLD_SCRIPT: text}


def read_gold(folder: SessionFolder, side: str) -> TaskGold | None:
    """The gold standard stored in an expert session's folder, or None when it has none."""
    from baxter_tutor.robot.control_script import parse_control_script, run_control_script
    from baxter_tutor.tutoring.scoring import subtasks_from_spans

    name = folder.read_meta().get("gold")
    if name is None:
        return None
    path = folder.file(str(name), source=folder.meta_path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise SessionFileError(
            path, f"cannot be read ({exc.strerror or exc})", hint="restore the gold standard"
        ) from None
    if name == GOLD_CSV:
        traj = read_sdk_csv_text(raw, path).arm(side)
        return TaskGold(GOLD_CSV, traj.relative() if traj.start else traj, None, None)
    if name != GOLD_SCRIPT:
        raise SessionFileError(folder.meta_path, f"'gold' {name!r} is not {GOLD_SCRIPT}")
    script = parse_control_script(raw.decode("utf-8"), path)
    traj, spans = run_control_script(script)
    return TaskGold(GOLD_SCRIPT, traj, script, subtasks_from_spans(spans))


class StoredSegment:
    """A segment read back from segments.json, with the fields the dialogue reads.

    Same attributes as :class:`baxter_tutor.learning.segmentation.Segment` (``index``,
    ``start``, ``end``, ``classes``, ``joint_names``, ``displacement``, ``description``,
    ``moving``, ``duration``); stored here so that reopening a session does not need the
    learning package to rebuild exactly what it made. ``spread`` (per joint, rad, or None):
    the demonstrations' spread over the segment, within which the dialogue matches known
    motions (:mod:`baxter_tutor.dialogue.matching`).
    """

    __slots__ = (
        "classes",
        "description",
        "displacement",
        "end",
        "index",
        "joint_names",
        "spread",
        "start",
    )

    def __init__(
        self,
        index: int,
        start: float,
        end: float,
        classes: Sequence[int],
        joint_names: Sequence[str],
        displacement: Sequence[float],
        description: str,
        spread: Sequence[float] | None = None,
    ) -> None:
        self.index = int(index)
        self.start = float(start)
        self.end = float(end)
        self.classes = tuple(int(c) for c in classes)
        self.joint_names = tuple(str(n) for n in joint_names)
        self.displacement = tuple(float(d) for d in displacement)
        self.description = str(description)
        self.spread = None if spread is None else tuple(float(x) for x in spread)

    @property
    def duration(self) -> float:
        return self.end - self.start

    @property
    def moving(self) -> tuple[str, ...]:
        return tuple(n for n, c in zip(self.joint_names, self.classes, strict=True) if c != 2)

    def to_json(self) -> dict[str, Any]:
        """Full precision (floats as JSON numbers, which round-trip exactly); ``spread`` only
        when known."""
        doc: dict[str, Any] = {
            "index": self.index,
            "start": self.start,
            "end": self.end,
            "classes": list(self.classes),
            "joints": list(self.joint_names),
            "displacement": list(self.displacement),
            "description": self.description,
        }
        if self.spread is not None:
            doc["spread"] = list(self.spread)
        return doc

    @classmethod
    def from_segment(cls, seg: Any, spread: Sequence[float] | None = None) -> StoredSegment:
        """``spread`` (or the segment's own ``spread``, if it has one) is kept with it."""
        return cls(
            seg.index,
            seg.start,
            seg.end,
            seg.classes,
            seg.joint_names,
            getattr(seg, "displacement", (0.0,) * len(seg.classes)),
            seg.description,
            spread if spread is not None else getattr(seg, "spread", None),
        )


def _segments_doc(segments: Sequence[StoredSegment], side: str) -> dict[str, Any]:
    return {
        "schema_version": SEGMENTS_SCHEMA_VERSION,
        "arm": side,
        "segments": [s.to_json() for s in segments],
    }


def _parse_segments(doc: Any, path: Path) -> tuple[str, list[StoredSegment]]:
    def bad(problem: str) -> SessionFileError:
        return SessionFileError(
            path, problem, hint="segments.json was damaged or hand-edited; restore it"
        )

    if not isinstance(doc, dict):
        raise bad("is not a JSON object")
    if doc.get("schema_version") != SEGMENTS_SCHEMA_VERSION:
        raise bad(
            f"has unknown schema version {doc.get('schema_version')!r} "
            f"(this program reads {SEGMENTS_SCHEMA_VERSION})"
        )
    side = doc.get("arm")
    if side not in ("left", "right"):
        raise bad(f"arm {side!r} is not left or right")
    items = doc.get("segments")
    if not isinstance(items, list):
        raise bad("has no 'segments' list")
    out: list[StoredSegment] = []
    for k, item in enumerate(items):
        try:
            seg = StoredSegment(
                item["index"],
                item["start"],
                item["end"],
                item["classes"],
                item["joints"],
                item["displacement"],
                item["description"],
                item.get("spread"),
            )
            if len(seg.classes) != len(seg.joint_names):
                raise ValueError("classes and joints differ in length")
            problem = check_spread(seg.spread, len(seg.joint_names))
            if problem is not None:
                raise ValueError(problem)
        except (KeyError, TypeError, ValueError) as exc:
            raise bad(f"segment {k} is malformed ({exc})") from None
        out.append(seg)
    return side, out


class ExpertSession(SessionBase):
    """One expert session: a locked session folder plus the dialogue rebuilt from its journal.

    Make one with :meth:`create` (learns from demonstrations and saves everything) or
    :meth:`open` (reopens a saved one; never re-learns). Then :meth:`start`, and feed inputs
    with :meth:`feed_answer` / :meth:`feed_demonstration` (aliases :meth:`feed`,
    :meth:`feed_demo`) and :meth:`undo`; each returns the dialogue's effects for the front
    end to carry out, *after* the input is durably journalled. :meth:`close` releases the
    lock; the object is a context manager.

    Attributes: ``name``, ``folder`` (:class:`SessionFolder`), ``dialogue`` (the live
    :class:`ExpertDialogue`: read it, do not feed it directly), ``side`` (the arm),
    ``warnings`` (sentences for the front end to show: a stale lock taken over, a torn
    journal tail ignored, temp files of a killed writer removed), ``learned`` (the
    :class:`~baxter_tutor.learning.pipeline.LearnedMotion` on a freshly created session,
    ``None`` on a reopened one).
    """

    KIND = "expert"
    KIND_PHRASE = "an expert one"
    JOURNAL_TYPES = JOURNAL_TYPES
    ERROR = DialogueError
    NOUN = "demonstration"
    FINISHED_ANSWER = ExpertDialogue.FINISHED
    FINISHED_RECORDING = "the dialogue is finished"
    ARM_HINT_TAIL = ", as the learned motion"
    REPLAY_FINISHED = "the dialogue had finished"
    REPLAY_FINISHED_HINT = "the journal does not belong to this learned motion, or was edited"
    REPLAY_MISMATCH_HINT = REPLAY_FINISHED_HINT

    def __init__(
        self,
        folder: SessionFolder,
        lock: SessionLock,
        dialogue: ExpertDialogue,
        side: str,
        start_effects: list[Effect],
        *,
        learned: Any = None,
        warnings: Sequence[str] = (),
    ) -> None:
        super().__init__(folder, lock, dialogue, side, start_effects, warnings)
        self.dialogue = dialogue
        self.learned = learned
        self._written: dict[str, str] = {}  # relative file -> sha256 of what we last wrote
        self._written_traj: dict[str, Trajectory] = {}  # motions/ file -> trajectory written
        self._meta_state: str | None = None

    # ------------------------------------------------------------------ construction
    @classmethod
    def create(
        cls,
        name: str,
        demos: Sequence[Trajectory] | None = None,
        *,
        task: str = "Hello, please",
        parts: Sequence[str] = ("Hello", "Please"),
        root: str | Path | None = None,
        demo_names: Sequence[str] | None = None,
        arm: str = "left",
        exclude_outliers: bool = False,
        still_threshold: float = DEFAULT_STILL_THRESHOLD,
        gold: GoldSource | None = None,
    ) -> ExpertSession:
        """Learn from ``demos`` (None: the bundled ``default_demos()``) and save a new session.

        ``gold``: the task's gold standard (a ``.ctl`` or ``.csv`` path, or a ControlScript),
        stored in the session; with the bundled demonstrations it defaults to the bundled
        gold standard, otherwise there is none (novices are then scored against the semantic
        motion).

        Writes meta.json, ``demos/demo_NNNN.csv``, learned.csv, segments.json,
        hierarchy.json and an empty journal in one atomic step (the session appears complete
        or not at all), then takes its lock. Raises SessionError if the name exists,
        LearningError if the demonstrations cannot be learned from, DialogueError for a bad
        task or parts.
        """
        new_session_folder(root, name, f"baxter-tutor resume {name}")  # before learning
        check_task(task, parts)  # likewise
        if demos is None:
            from baxter_tutor.data import default_demos, gold_script_path

            demos = list(default_demos())
            if gold is None:
                gold = gold_script_path()
        gold_text = gold_files(gold, arm) if gold is not None else {}
        demos = list(demos)
        from baxter_tutor.learning.pipeline import learn_motion

        names = list(demo_names) if demo_names is not None else None
        learned = learn_motion(demos, arm=arm, names=names, exclude_outliers=exclude_outliers)
        info = {
            "method": "dba",
            "exclude_outliers": bool(exclude_outliers),
            "n_demos": len(demos),
            "demo_names": list(learned.names),
            "used": [int(i) for i in learned.used],
            "excluded": list(learned.excluded),
            "outliers": [o.to_json() for o in learned.outliers],
        }
        session = cls.create_from_learned(
            name,
            learned.robot_trajectory(),
            learned.segments,
            demos=demos,
            task=task,
            parts=parts,
            root=root,
            arm=arm,
            still_threshold=still_threshold,
            learned_info=info,
            gold=gold_text or None,
            spread=learned.spread,
        )
        session.learned = learned
        return session

    @classmethod
    def create_from_learned(
        cls,
        name: str,
        learned: Trajectory,
        segments: Sequence[Any],
        *,
        demos: Sequence[Trajectory] = (),
        task: str = "Hello, please",
        parts: Sequence[str] = ("Hello", "Please"),
        root: str | Path | None = None,
        arm: str = "left",
        still_threshold: float = DEFAULT_STILL_THRESHOLD,
        learned_info: dict[str, Any] | None = None,
        gold: GoldSource | dict[str, str] | None = None,
        spread: Any = None,
    ) -> ExpertSession:
        """Save a new session on an already learned motion (``learned``, shape
        ``(n_steps, >=7)``, with its ``segments``): what :meth:`create` does after learning.

        For callers that learn themselves (the learning experiment) and for tests that need a
        learned motion independent of the pipeline. ``learned_info`` goes to meta.json's
        ``learned``; ``demos`` are saved under demos/; ``gold`` as for :meth:`create` (no
        default here). ``spread`` (shape ``(n_steps, 7)``, over ``learned``'s samples;
        :attr:`LearnedMotion.spread`) gives each segment the demonstrations' spread, within
        which known motions are matched (without it, the dialogue's default spread).
        """
        folder = new_session_folder(root, name, f"baxter-tutor resume {name}")
        if gold is None or isinstance(gold, dict):
            gold_text = dict(gold or {})
        else:
            gold_text = gold_files(gold, arm)
        # the whole robot as given (a learned motion keeps the demonstrations' grippers and
        # the other arm's pose); the dialogue reads the learned arm
        learned_text = sdk_csv_text(learned)
        stored = [
            StoredSegment.from_segment(
                s,
                None
                if spread is None
                else segment_spread(spread, learned.times, float(s.start), float(s.end)),
            )
            for s in segments
        ]
        seg_doc = _segments_doc(stored, arm)
        # Build the dialogue from the stored forms, exactly as open() will, so a session run
        # straight through and one resumed after a kill are the same machine.
        learned_traj = read_sdk_csv_text(learned_text).arm(arm)
        dialogue = ExpertDialogue(
            learned_traj,
            stored,
            task=task,
            parts=tuple(parts),
            still_threshold=still_threshold,
        )
        start_effects = dialogue.start()
        files: dict[str, bytes | str] = {
            SessionFolder.LEARNED: learned_text,
            SessionFolder.SEGMENTS: json.dumps(seg_doc, indent=1, allow_nan=False) + "\n",
            SessionFolder.HIERARCHY: json.dumps(dialogue.hierarchy.to_json(), indent=1) + "\n",
        }
        for k, demo in enumerate(demos):
            files[f"{SessionFolder.DEMOS}/demo_{k + 1:04d}.csv"] = sdk_csv_text(demo)
        files.update(gold_text)
        info = dict(learned_info or {})
        info.update(
            n_steps=int(learned_traj.n_steps),
            duration=float(learned_traj.duration),
            n_segments=len(stored),
        )
        meta: dict[str, Any] = {
            "state": _state_of(dialogue),
            "task": dialogue.hierarchy.task,
            "parts": list(dialogue.hierarchy.parts),
            "arm": arm,
            "still_threshold": float(still_threshold),
            "learned": info,
            "gold": next(iter(gold_text), None),
            "inputs": 0,
            "pending": _pending_json(dialogue),
        }
        lock = create_locked(folder, "expert", meta, files)
        session = cls(folder, lock, dialogue, arm, start_effects)
        session._meta_state = meta["state"]
        return session

    @classmethod
    def open(cls, name: str, root: str | Path | None = None) -> ExpertSession:
        """Reopen a saved session at its pending question.

        Takes the lock (SessionLocked if another process has it), reads the journal (a torn
        last line is ignored and reported in ``warnings``), rebuilds the dialogue from
        learned.csv and segments.json and replays every record into it, then rewrites the
        derived files. A journal that does not fit the learned motion (hand-edited, or from
        another session) raises SessionFileError naming the line.
        """
        return cls._open(name, root)

    @classmethod
    def _rebuild(
        cls,
        folder: SessionFolder,
        lock: SessionLock,
        meta: dict[str, Any],
        warnings: list[str],
        **kw: Any,
    ) -> ExpertSession:
        dialogue, side, start_effects = cls._build_dialogue(folder, meta)
        session = cls(folder, lock, dialogue, side, start_effects, warnings=warnings)
        session._meta_state = meta.get("state")
        return session

    @staticmethod
    def _build_dialogue(
        folder: SessionFolder, meta: dict[str, Any]
    ) -> tuple[ExpertDialogue, str, list[Effect]]:
        seg_doc = load_json(folder.segments_path)
        side, segments = _parse_segments(seg_doc, folder.segments_path)
        try:
            raw = folder.learned_path.read_bytes()
        except OSError as exc:
            raise SessionFileError(
                folder.learned_path,
                f"cannot be read ({exc.strerror or exc})",
                hint="the learned motion is needed to resume; restore learned.csv",
            ) from None
        try:
            learned = read_sdk_csv_text(raw, folder.learned_path).arm(side)
        except BaxterTutorError as exc:
            raise SessionFileError(
                folder.learned_path, str(exc), hint="restore learned.csv from a backup"
            ) from None
        parts = meta.get("parts", ["Hello", "Please"])
        if not isinstance(parts, list) or not all(isinstance(p, str) for p in parts):
            raise SessionFileError(folder.meta_path, f"'parts' {parts!r} is not a list of names")
        threshold = meta.get("still_threshold", DEFAULT_STILL_THRESHOLD)
        if not isinstance(threshold, int | float) or isinstance(threshold, bool):
            raise SessionFileError(folder.meta_path, f"'still_threshold' {threshold!r} is bad")
        try:
            dialogue = ExpertDialogue(
                learned,
                segments,
                task=str(meta.get("task", "Hello, please")),
                parts=tuple(parts),
                still_threshold=float(threshold),
            )
        except DialogueError as exc:
            raise SessionFileError(folder.segments_path, exc.message) from None
        return dialogue, side, dialogue.start()

    # ------------------------------------------------------------------ state
    # pending, finished, state, n_inputs (answers, demonstrations, undos): SessionBase.
    @property
    def hierarchy(self) -> Any:
        return self.dialogue.hierarchy

    @property
    def gold(self) -> TaskGold | None:
        """The task's gold standard stored with this session, or None."""
        return read_gold(self.folder, self.side)

    # ------------------------------------------------------------------ inputs
    # start(), feed_answer(text) / feed(text), feed_demonstration(traj) / feed_demo(traj):
    # SessionBase (journal first, then the dialogue, then the derived files).
    def _wanted_joints(self) -> Sequence[str]:
        return self.dialogue.learned_trajectory.joint_names

    def undo(self) -> list[Effect]:
        """Take back the last input (journalled as an ``undo`` record, so it survives a
        restart). With nothing to undo, returns a Note and writes nothing."""
        self._need_open()
        if not self.dialogue.history:
            return [Note(NOTE_NOTHING_TO_UNDO)]
        self._append({"type": "undo"})
        effects = self.dialogue.undo()
        self._persist(effects, force=True)
        return effects

    # ------------------------------------------------------------------ files
    def _write_if_changed(self, rel: str, text: str) -> None:
        digest = hashlib.sha256(text.encode("utf-8")).hexdigest()
        if self._written.get(rel) == digest and self.folder.file(rel).exists():
            return
        self.folder.write_text(rel, text)
        self._written[rel] = digest

    def _persist(self, effects: Sequence[Effect] = (), *, force: bool = False) -> None:
        """Rewrite what the last input changed: hierarchy.json, semantic.csv, motions/*.csv,
        meta.json's state (all atomic; all derivable again from the journal)."""
        saves = [e for e in effects if isinstance(e, Save)]
        changed = force or bool(saves)
        semantic_changed = force or any("semantic_motion" in e.what for e in saves)
        d = self.dialogue
        if changed:
            self._write_if_changed(
                SessionFolder.HIERARCHY, json.dumps(d.hierarchy.to_json(), indent=1) + "\n"
            )
            wanted = d.trajectories()
            for rel, traj in sorted(wanted.items()):
                # The dialogue keeps the same Trajectory object for a kept subtask: only new
                # (or, after an undo, rebuilt) ones need their CSV text made at all.
                if self._written_traj.get(rel) is not traj or not self.folder.file(rel).exists():
                    self._write_if_changed(rel, sdk_csv_text(traj))
                    self._written_traj[rel] = traj
            motions = self.folder.path / MOTIONS_DIR
            if motions.is_dir():
                for p in motions.glob("segment_*.csv"):
                    rel = f"{MOTIONS_DIR}/{p.name}"
                    if rel not in wanted:  # undone
                        p.unlink(missing_ok=True)
                        self._written.pop(rel, None)
                        self._written_traj.pop(rel, None)
            if d.has_semantic_motion:
                if semantic_changed or not self.folder.semantic_path.exists():
                    text = sdk_csv_text(d.semantic_motion())
                    self._write_if_changed(SessionFolder.SEMANTIC, text)
            elif self.folder.semantic_path.exists():
                self.folder.semantic_path.unlink()
                self._written.pop(SessionFolder.SEMANTIC, None)
        state = _state_of(d)
        fields = {"state": state, "inputs": self._n_records, "pending": _pending_json(d)}
        # Only when something changed: reopening a session without giving it an input must
        # not touch meta.json ("last change" in the sessions table stays the last answer).
        meta = self.folder.read_meta()
        if any(meta.get(k) != v for k, v in fields.items()):
            self.folder.update_meta(**fields)
        self._meta_state = state

    # ------------------------------------------------------------------ closing
    # close() and the context manager: SessionBase.
    def __enter__(self) -> ExpertSession:
        return self

    def __repr__(self) -> str:
        return f"ExpertSession({self.name!r}, state={self.state!r}, inputs={self._n_records})"
