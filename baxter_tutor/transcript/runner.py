"""The plain transcript front end: an expert session driven line by line from a text stream.

Why: a session must be scriptable (tests, benchmarks, another program driving it, a person
typing into a pipe) with exactly the dialogue the TUI runs. The runner reads one input at a
time, feeds it to an :class:`~baxter_tutor.session.expert.ExpertSession` (which journals it
before anything else happens) and writes the robot's side of the dialogue to stdout.
docs/transcripts.md is the user documentation; the rules in short:

- **stdout carries the dialogue only**: ``Baxter: <utterance>`` for what the robot says and
  asks, ``Baxter (...)`` for what it does (plays a segment, returns, records) and its notes;
  with ``jsonl=True`` one JSON object per effect instead. Everything else (the session name,
  progress, warnings, how to resume) goes to stderr, so stdout is deterministic.
- **input**: one answer per line; blank lines and lines starting with ``#`` are skipped; a
  demonstration is ``demo PATH.csv`` (a Baxter SDK recording, relative to the transcript
  file's folder, or to the current folder for stdin) or an inline control script between a
  line ``script`` and a line ``end`` (without a ``start`` line it starts where the robot asks).
- **a bad line stops the run** with a :class:`~baxter_tutor.common.errors.TranscriptError` naming
  its line (exit code 2); everything before it is saved and the session resumes at the same
  question. Answers the dialogue does not accept are not bad lines: the robot re-asks.
- **end of input** before the session is finished: exit code 3 (INCOMPLETE), the session is
  saved and ``baxter-tutor resume NAME`` continues it.
- **a collision** in an inline-script demonstration (simulator on) is not a bad line: the
  demonstration stops at the last safe pose, a note says so, and the shortened one is fed to
  the session, which carries on (``strict_collisions``: exit code 5 instead).

The novice front end (:mod:`baxter_tutor.transcript.novice`) is this runner with its own
wording, driven by the same :func:`drive_session`.

Front end: may import pybullet (lazily, only when the simulator is on).
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import os
import re
import sys
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import IO, Any, Literal

import numpy as np

from baxter_tutor.common.errors import (
    BaxterTutorError,
    CollisionError,
    ControlScriptError,
    ExitCode,
    SessionError,
    TrajectoryFileError,
    TranscriptError,
    open_user_file,
)
from baxter_tutor.dialogue.effects import (
    Ask,
    Effect,
    Finished,
    Note,
    Play,
    RequestDemonstration,
    ReturnTo,
    Save,
    Say,
)
from baxter_tutor.dialogue.machine import DialogueError
from baxter_tutor.robot.joints import LOWER, UPPER
from baxter_tutor.robot.trajectory import Trajectory

__all__ = [
    "DEFAULT_SPEED",
    "MAX_LINE_CHARS",
    "TranscriptItem",
    "TranscriptRunner",
    "auto_session_name",
    "diag_to",
    "drive_session",
    "iter_lines",
    "read_items",
    "run",
    "run_stdin",
]

#: Longest transcript line accepted (characters). A longer line is almost surely not an
#: answer (a binary file or a runaway generator) and stops the run with its line number.
MAX_LINE_CHARS = 10_000
#: Playback speed factor of the simulated segments in transcript mode (nobody watches them;
#: the collision check runs on every frame, i.e. every ``speed`` x 10 ms of motion).
DEFAULT_SPEED = 4.0
_MAX_LINE_BYTES = 4 * MAX_LINE_CHARS + 2
_DEMO_RE = re.compile(r"demo(?:\s+(?P<path>.*))?\s*$", re.DOTALL)

ItemKind = Literal["answer", "demo", "script"]


@dataclass(frozen=True)
class TranscriptItem:
    """One input read from a transcript.

    ``kind``: ``answer`` (``text`` is the answer), ``demo`` (``text`` is the CSV path as
    written) or ``script`` (``body`` the lines between ``script`` and ``end``). ``line`` is the
    1-based line it starts on, ``end_line`` the last line it used.
    """

    kind: ItemKind
    line: int
    text: str = ""
    body: tuple[str, ...] = ()
    end_line: int = 0


# ----------------------------------------------------------------------------- reading
def iter_lines(stream: IO[bytes] | Iterable[bytes | str]) -> Iterator[bytes | str]:
    """Lines of a binary stream read lazily (one ``readline`` at a time, each capped so a
    huge line is never held whole), or the items of an iterable of lines as they are."""
    readline = getattr(stream, "readline", None)
    if readline is None:
        yield from stream
        return
    while True:
        raw = readline(_MAX_LINE_BYTES)
        if not raw:
            return
        if len(raw) >= _MAX_LINE_BYTES and not raw.endswith(b"\n"):
            # Too long: hand the runner this piece (it stops there) and stop reading.
            yield raw
            return
        yield raw


def _decode(raw: bytes | str, source: str, number: int) -> str:
    if isinstance(raw, bytes):
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise TranscriptError(
                source,
                f"is not UTF-8 text (byte 0x{raw[exc.start]:02x} at column {exc.start + 1})",
                line=number,
                hint="save the transcript as UTF-8 plain text",
            ) from None
    else:
        text = raw
    if text.endswith("\n"):
        text = text[:-1]
    if text.endswith("\r"):
        text = text[:-1]
    if len(text) > MAX_LINE_CHARS or (isinstance(raw, bytes) and len(raw) >= _MAX_LINE_BYTES):
        raise TranscriptError(
            source,
            f"the line is longer than {MAX_LINE_CHARS} characters",
            line=number,
            hint="one answer per line; is this a binary file?",
        )
    if "\x00" in text:
        raise TranscriptError(
            source,
            "the line holds a NUL character (is this a binary file?)",
            line=number,
            hint="a transcript is plain text, one answer per line",
        )
    if number == 1 and text.startswith("\ufeff"):
        text = text[1:]
    return text


def read_items(
    lines: Iterable[bytes | str], source: str = "<stdin>", *, first_line: int = 1
) -> Iterator[TranscriptItem]:
    """Parse transcript lines into inputs, lazily (an item is yielded as soon as its last line
    is read, so a program can answer questions one at a time through a pipe).

    Raises :class:`TranscriptError` (naming ``source`` and the line) for a line that is not
    UTF-8, too long or holds NUL, ``demo`` without a path, and a ``script`` block without its
    ``end``.
    """
    number = first_line - 1
    it = iter(lines)
    for raw in it:
        number += 1
        text = _decode(raw, source, number)
        stripped = text.strip()
        if not stripped or stripped.startswith("#"):
            continue
        if stripped == "script":
            start = number
            body: list[str] = []
            for raw2 in it:
                number += 1
                inner = _decode(raw2, source, number)
                if inner.strip() == "end":
                    break
                body.append(inner)
            else:
                raise TranscriptError(
                    source,
                    "the inline control script is not closed: no line 'end' after 'script'",
                    line=start,
                    hint="end the demonstration with a line holding only 'end'",
                )
            yield TranscriptItem("script", start, body=tuple(body), end_line=number)
            continue
        m = _DEMO_RE.fullmatch(stripped)
        if m is not None and (stripped == "demo" or stripped[4:5].isspace()):
            path = (m.group("path") or "").strip()
            if not path:
                raise TranscriptError(
                    source,
                    "'demo' needs the path of a Baxter SDK CSV recording",
                    line=number,
                    hint="write e.g. 'demo recordings/wave.csv'",
                )
            yield TranscriptItem("demo", number, text=path, end_line=number)
            continue
        yield TranscriptItem("answer", number, text=stripped, end_line=number)


# ----------------------------------------------------------------------------- simulator
@contextlib.contextmanager
def _stdout_to_stderr() -> Iterator[None]:
    """Send file descriptor 1 to stderr for a moment: pybullet prints its build time on
    stdout (from C) when imported, which would break the dialogue-only stdout."""
    try:
        sys.stdout.flush()
    except (OSError, ValueError):
        pass
    try:
        saved = os.dup(1)
    except OSError:
        yield
        return
    try:
        os.dup2(2, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


class _Sim:
    """The simulated arm, created at the first effect that moves it."""

    def __init__(self, side: str, speed: float) -> None:
        self.side = side
        self.speed = speed
        self._arm: Any = None

    @property
    def arm(self) -> Any:
        if self._arm is None:
            with _stdout_to_stderr():
                from baxter_tutor.robot.sim import PyBulletArm

                self._arm = PyBulletArm(self.side)  # type: ignore[arg-type]
        return self._arm

    def play(self, traj: Trajectory) -> tuple[float, str] | None:
        """Play; ``(time, reason)`` if the arm stopped before a collision, else None."""
        last = None
        for frame in self.arm.play(traj, speed=self.speed):
            last = frame
            if frame.stopped:
                return float(frame.traj_time), str(frame.stopped)
        del last
        return None

    def move_to(self, pose: np.ndarray) -> None:
        self.arm.set_positions(np.asarray(pose, dtype=float))

    def close(self) -> None:
        if self._arm is not None:
            self._arm.close()
            self._arm = None


# ----------------------------------------------------------------------------- names
def auto_session_name(root: str | Path | None = None, prefix: str = "expert") -> str:
    """``expert-YYYYMMDD-HHMMSS`` (local time), with ``-2``, ``-3``... if that exists."""
    from baxter_tutor.session.names import sessions_root

    base = sessions_root() if root is None else Path(root)
    stem = f"{prefix}-{datetime.now().strftime('%Y%m%d-%H%M%S')}"
    name, k = stem, 1
    while (base / name).exists():
        k += 1
        name = f"{stem}-{k}"
    return name


# ----------------------------------------------------------------------------- runner
def _fmt_t(t: float) -> str:
    return f"{t:.2f}"


class TranscriptRunner:
    """Carries out effects (stdout lines, the simulator) and feeds inputs to a session.

    ``session``: an open :class:`ExpertSession`. ``out``/``err``: text streams (stdout gets
    only the dialogue). ``jsonl``: one JSON object per effect instead of text. ``sim``: play
    on a PyBullet arm (collisions become a line); ``speed`` its playback factor.
    ``base_dir``: where ``demo`` paths are resolved. ``source``: the transcript's name in
    messages. ``verbose``: a stderr line per input once it is durably recorded.
    ``voice``: a :class:`~baxter_tutor.robot.voice.Voice` (``--voice``) that speaks the robot's
    lines and, during playback, the label of a known motion; None: silent. Speech never
    changes what is printed. ``strict_collisions``: an inline-script demonstration that
    would collide stops the run (CollisionError, exit 5) instead of being kept up to its
    last safe pose.

    Subclasses (the novice runner) change the wording through the class attributes and
    :meth:`_text` / :meth:`speech`.
    """

    #: What a recording is called in "... was given, but the robot asked ...", and the hint.
    DEMO_GIVEN = "a demonstration"
    #: ... and in "Baxter (note): the <DEMO_NOUN> stopped at T s (line N): REASON".
    DEMO_NOUN = "demonstration"
    DEMO_HINT = (
        "give 'demo FILE.csv' or a script ... end block only after 'no', when the "
        "robot says 'Please show me the demonstration?'"
    )

    def __init__(
        self,
        session: Any,
        *,
        out: IO[str],
        err: IO[str],
        jsonl: bool = False,
        sim: bool = True,
        speed: float = DEFAULT_SPEED,
        base_dir: str | Path | None = None,
        source: str = "<stdin>",
        verbose: bool = False,
        voice: Any = None,
        strict_collisions: bool = False,
    ) -> None:
        if not (speed > 0 and np.isfinite(speed)):
            raise BaxterTutorError(f"playback speed must be a positive number, got {speed!r}")
        self.session = session
        self.out = out
        self.err = err
        self.jsonl = jsonl
        self.speed = float(speed)
        self.sim = _Sim(session.side, self.speed) if sim else None
        self.base_dir = Path(base_dir) if base_dir is not None else Path.cwd()
        self.source = source
        self.verbose = verbose
        self.voice = voice
        self.strict_collisions = strict_collisions
        self._request: RequestDemonstration | None = None
        self.consumed = 0  #: inputs fed in this run

    # ---------------------------------------------------------------- output
    def _line(self, text: str) -> None:
        self.out.write(text + "\n")
        self.out.flush()

    def _json(self, obj: dict[str, Any]) -> None:
        self._line(json.dumps(obj, ensure_ascii=False, allow_nan=False))

    def diag(self, text: str) -> None:
        """A diagnostic line on stderr."""
        self.err.write(f"baxter-tutor: {text}\n")
        self.err.flush()

    def emit(self, effects: Sequence[Effect]) -> None:
        """Carry out effects in order: print them, move the simulated arm."""
        for e in effects:
            if isinstance(e, RequestDemonstration):
                self._request = e
            if self.jsonl:
                if not isinstance(e, Save):
                    self._json(e.to_json())
            else:
                text = self._text(e)
                if text is not None:
                    self._line(text)
            self._speak(e)
            self._simulate(e)

    def speech(self, e: Effect) -> str | None:
        """What ``--voice`` says for an effect: the robot's lines, and a replayed known
        motion's label while it plays."""
        if isinstance(e, Say):
            return e.text
        if isinstance(e, Ask):
            return e.question
        if isinstance(e, Play) and e.label is not None:
            return e.label
        return None

    def _speak(self, e: Effect) -> None:
        if self.voice is None:
            return
        text = self.speech(e)
        if text:
            # One line after the other: wait for the previous one (speech paces the run only
            # when it is asked for), then start this one in the background.
            self.voice.wait(timeout=60)
            self.voice.say(text)

    def _text(self, e: Effect) -> str | None:
        if isinstance(e, Say):
            return f"Baxter: {e.text}"
        if isinstance(e, Ask):
            return f"Baxter: {e.question}"
        if isinstance(e, Note):
            return f"Baxter (note): {e.text}"
        if isinstance(e, Play):
            if e.label is not None:
                return f'Baxter (plays its stored motion "{e.label}")'
            return (
                f"Baxter (plays segment {e.segment_index}: "
                f"{_fmt_t(e.start)} s to {_fmt_t(e.end)} s)"
            )
        if isinstance(e, RequestDemonstration):
            return (
                f"Baxter (ready to record a demonstration for segment {e.segment_index}, "
                "from where the last subtask ended)"
            )
        if isinstance(e, ReturnTo):
            return "Baxter (returns to where the last subtask ended)"
        if isinstance(e, Finished):
            return f"Baxter (finished): {e.summary}"
        return None  # Save: the session has already written everything

    def _simulate(self, e: Effect) -> None:
        if self.sim is None:
            return
        if isinstance(e, Play):
            stopped = self.sim.play(e.trajectory)
            if stopped is not None:
                t, reason = stopped
                if self.jsonl:
                    self._json(
                        {
                            "kind": "collision",
                            "segment_index": e.segment_index,
                            "time": t,
                            "reason": reason,
                        }
                    )
                else:
                    self._line(f"Baxter (note): the arm stopped at {_fmt_t(t)} s: {reason}")
        elif isinstance(e, RequestDemonstration):
            self.sim.move_to(e.start_pose)
        elif isinstance(e, ReturnTo):
            self.sim.move_to(e.pose)

    # ---------------------------------------------------------------- input
    def _bad(self, item: TranscriptItem, problem: str, hint: str | None = None) -> TranscriptError:
        return TranscriptError(self.source, problem, line=item.line, hint=hint)

    def _need_demo_request(self, item: TranscriptItem) -> None:
        ask = self.session.pending
        if ask is None or ask.awaiting != "demonstration":
            asked = "nothing (the session is finished)" if ask is None else repr(ask.question)
            raise self._bad(
                item, f"{self.DEMO_GIVEN} was given, but the robot asked {asked}", self.DEMO_HINT
            )

    def _demo_from_file(self, item: TranscriptItem) -> Trajectory:
        from baxter_tutor.robot.sdk_csv import read_sdk_csv

        path = Path(item.text).expanduser()
        if not path.is_absolute():
            path = self.base_dir / path
        try:
            return read_sdk_csv(path)
        except BaxterTutorError as exc:
            raise self._bad(
                item,
                f"demo {item.text}: {exc.message}",
                exc.hint or "give the path of a Baxter SDK joint_recorder CSV",
            ) from None

    def _demo_from_script(self, item: TranscriptItem) -> Trajectory:
        from baxter_tutor.robot.control_script import parse_control_script, run_control_script

        def first_word(line: str) -> str:
            code = line.partition("#")[0].split()
            return code[0] if code else ""

        words = {first_word(b) for b in item.body}
        start_line = ""
        if "start" not in words:
            req = self._request
            if req is None:  # pragma: no cover - a demonstration is always requested first
                raise self._bad(item, "no start pose is known for this demonstration")
            pose = np.clip(np.asarray(req.start_pose, dtype=float), LOWER, UPPER)
            start_line = "start " + " ".join(repr(float(x)) for x in pose)
        # Keep the transcript's line numbers: the script's line k is the transcript's line k
        # (the 'script' keyword's own line carries the start pose).
        text = "\n" * (item.line - 1) + start_line + "\n" + "\n".join(item.body) + "\n"
        try:
            script = parse_control_script(text, self.source)
        except ControlScriptError as exc:
            raise TranscriptError(
                self.source,
                f"inline control script: {exc.problem}",
                line=exc.line if exc.line is not None else item.line,
                hint=exc.hint,
            ) from None
        if "arm" not in words and script.arm != self.session.side:
            script = dataclasses.replace(script, arm=self.session.side)
        arm = self.sim.arm if self.sim is not None else None
        if self.strict_collisions:
            traj, _ = run_control_script(script, arm=arm)
            return traj
        traj, _, stop = run_control_script(script, arm=arm, on_collision="stop")
        if stop is not None:
            if traj.n_steps < 2:  # refused at once: nothing safe to keep
                raise stop.error()
            self._demonstration_stopped(stop)
        return traj

    def _demonstration_stopped(self, stop: Any) -> None:
        """Say that the simulator refused a step of an inline-script demonstration and that
        what comes before it (up to the last safe pose) is what the session is given."""
        if self.jsonl:
            req = self._request
            self._json(
                {
                    "kind": "collision",
                    "during": "demonstration",
                    "segment_index": None if req is None else req.segment_index,
                    "line": stop.line,
                    "time": stop.time,
                    "reason": stop.reason,
                }
            )
        else:
            self._line(
                f"Baxter (note): the {self.DEMO_NOUN} stopped at {_fmt_t(stop.time)} s "
                f"(line {stop.line}): {stop.reason}"
            )
        self.diag(
            f"warning: {stop.message}; the {self.DEMO_NOUN} was kept up to the last safe pose "
            f"({_fmt_t(stop.time)} s), and the lines after it answer about the shortened one "
            "(--strict-collisions stops the run there instead)"
        )

    def feed(self, item: TranscriptItem) -> list[Effect]:
        """Feed one input to the session (journalled before this returns) and return its
        effects (not yet carried out)."""
        if item.kind == "answer":
            effects = self.session.feed_answer(item.text)
            what = f"answer {item.text!r}"
        else:
            self._need_demo_request(item)
            traj = (
                self._demo_from_file(item) if item.kind == "demo" else self._demo_from_script(item)
            )
            try:
                effects = self.session.feed_demonstration(traj)
            except (DialogueError, TrajectoryFileError) as exc:
                raise self._bad(
                    item, f"the demonstration was refused: {exc.message}", exc.hint
                ) from None
            what = "demonstration"
        self.consumed += 1
        if self.verbose:
            self.diag(f"recorded line {item.line}: {what} (input {self.session.n_inputs})")
        return effects

    def run(self, items: Iterator[TranscriptItem], *, opening: bool = True) -> int:
        """Start (or re-prompt), then feed items until the session finishes or input ends.

        Returns ExitCode.OK when finished, ExitCode.INCOMPLETE when input ended first.
        Raises TranscriptError / CollisionError for a bad line (after saving).
        """
        if opening:
            self.emit(self.session.start())
        while not self.session.finished:
            item = next(items, None)
            if item is None:
                return int(ExitCode.INCOMPLETE)
            self.emit(self.feed(item))
        return int(ExitCode.OK)

    def close(self) -> None:
        if self.voice is not None:
            self.voice.wait(timeout=60)
            self.voice.close()
        if self.sim is not None:
            self.sim.close()


def _skip_answered(
    items: Iterator[TranscriptItem], session: Any, source: str
) -> Iterator[TranscriptItem]:
    """Skip the inputs the session's journal already holds (the transcript is the whole one
    from the start), checking each skipped answer against the journal."""
    from baxter_tutor.session.journal import Journal

    records = Journal.read(session.folder.journal_path).records
    if any(r["type"] == "undo" for r in records):
        raise SessionError(
            f"session '{session.name}' holds undone answers, so its journal no longer lines up "
            "with a transcript",
            hint="resume without --skip-answered, giving only the remaining answers",
        )
    for rec in records:
        item = next(items, None)
        if item is None:
            return iter(())
        want = "answer" if item.kind == "answer" else "demonstration"
        if rec["type"] != want or (want == "answer" and rec.get("text") != item.text):
            got = rec.get("text") if rec["type"] == "answer" else "a demonstration"
            raise TranscriptError(
                source,
                f"this line does not match input {rec['seq']} of the session's journal ({got!r})",
                line=item.line,
                hint="--skip-answered needs the same transcript the session was run with",
            )
    return items


def _oracle_items(
    oracle: Any, session: Any, echo: Callable[[list[str]], None]
) -> Iterator[TranscriptItem]:
    """Inputs answered by the simulated expert, one per pending question."""
    n = 0
    while not session.finished:
        lines = list(oracle.answer_pending(session.dialogue))
        if not lines:  # pragma: no cover - the oracle always answers
            return
        echo(lines)
        yield from read_items(lines, "<oracle>", first_line=n + 1)
        n += len(lines)


def run(
    lines: Iterable[bytes | str] | IO[bytes] | None = None,
    *,
    name: str | None = None,
    resume: bool = False,
    demos: Sequence[Trajectory] | None = None,
    demo_names: Sequence[str] | None = None,
    task: str = "Hello, please",
    parts: Sequence[str] = ("Hello", "Please"),
    arm: str = "left",
    root: str | Path | None = None,
    source: str = "<stdin>",
    base_dir: str | Path | None = None,
    out: IO[str] | None = None,
    err: IO[str] | None = None,
    jsonl: bool = False,
    sim: bool = True,
    speed: float = DEFAULT_SPEED,
    oracle: bool = False,
    skip_answered: bool = False,
    verbose: bool = False,
    voice: bool = False,
    strict_collisions: bool = False,
    gold: Any = None,
) -> int:
    """Run an expert session from transcript ``lines`` (what ``baxter-tutor expert`` and
    ``resume`` do when stdin is not a terminal, or with ``--script``).

    ``name``: the session (new unless ``resume``; an existing name without ``resume`` is
    resumed too, as ``--session`` does; None: an automatic ``expert-YYYYMMDD-HHMMSS``).
    ``oracle``: the simulated expert answers instead of ``lines``. ``skip_answered``: the
    transcript is the whole one the session started with; inputs already journalled are
    skipped. ``voice``: speak the robot's lines with espeak-ng (one stderr message and no
    speech when it is not installed). ``strict_collisions``: an inline-script demonstration
    that would collide stops the run (exit 5) instead of being kept up to its last safe
    pose. ``gold``: the task's gold standard for a new session (``ExpertSession.create``).
    Returns 0 (finished) or 3 (input ended first; the session is saved). Raises
    :class:`BaxterTutorError` subclasses for everything else, after saving what was given.
    """
    from baxter_tutor.session.expert import ExpertSession
    from baxter_tutor.session.folder import SessionFolder

    out = sys.stdout if out is None else out
    err = sys.stderr if err is None else err
    diag = diag_to(err)
    existing = name is not None and SessionFolder(root, name).exists()
    if resume or existing:
        if name is None:
            raise SessionError("resume needs a session name")
        session = ExpertSession.open(name, root=root)
        diag(
            f"resuming session '{session.name}' in {session.folder.root} "
            f"({session.n_inputs} inputs recorded; state {session.state})"
        )
    else:
        if name is None:
            name = auto_session_name(root)
        diag(f"learning from the demonstrations for session '{name}' ...")
        session = ExpertSession.create(
            name,
            demos,
            task=task,
            parts=parts,
            root=root,
            demo_names=demo_names,
            arm=arm,
            gold=gold,
        )
        diag(f"created session '{session.name}' in {session.folder.root}")
        learned = session.learned
        if learned is not None:
            for o in learned.outliers:
                diag(f"warning: {o.message}")
    items = None
    if oracle:

        def items(runner: TranscriptRunner) -> Iterator[TranscriptItem]:
            return _oracle_items(_make_oracle(session), session, _echo(runner))

    return drive_session(
        session,
        TranscriptRunner,
        lines,
        items=items,
        again=f"baxter-tutor resume {session.name}",
        done=[
            f"session '{session.name}' finished: hierarchy, learned and semantic motions "
            f"are in {session.folder.path}"
        ],
        out=out,
        err=err,
        source=source,
        skip_answered=skip_answered,
        voice=voice,
        jsonl=jsonl,
        sim=sim,
        speed=speed,
        base_dir=base_dir,
        verbose=verbose,
        strict_collisions=strict_collisions,
    )


def diag_to(err: IO[str]) -> Callable[[str], None]:
    """A function writing ``baxter-tutor: TEXT`` lines on ``err`` (flushed)."""

    def diag(text: str) -> None:
        err.write(f"baxter-tutor: {text}\n")
        err.flush()

    return diag


def drive_session(
    session: Any,
    runner_cls: type[TranscriptRunner],
    lines: Iterable[bytes | str] | IO[bytes] | None,
    *,
    again: str,
    done: Sequence[str],
    out: IO[str],
    err: IO[str],
    source: str = "<stdin>",
    items: Callable[[TranscriptRunner], Iterator[TranscriptItem]] | None = None,
    skip_answered: bool = False,
    voice: bool = False,
    **runner_kw: Any,
) -> int:
    """Run an open ``session`` (expert or novice) as a transcript, then close it.

    Shows the session's warnings, makes a ``runner_cls`` (the other options are its), feeds
    it the inputs (``items(runner)`` when given, else ``lines`` parsed, with
    ``skip_answered``), and says on stderr how it ended: a bad line (re-raised after the
    message), input ended first (``again`` is the command that continues) or finished
    (the ``done`` lines). Returns ExitCode.OK or ExitCode.INCOMPLETE.
    """
    diag = diag_to(err)
    for w in session.warnings:
        diag(f"warning: {w}")
    runner = None
    try:
        runner = runner_cls(
            session, out=out, err=err, source=source, voice=make_voice(voice, err), **runner_kw
        )
        if items is not None:
            inputs = items(runner)
        else:
            inputs = read_items(
                iter_lines(lines if lines is not None else sys.stdin.buffer), source
            )
            if skip_answered:
                inputs = _skip_answered(inputs, session, source)
        try:
            code = runner.run(inputs)
        except (TranscriptError, CollisionError) as exc:
            line = getattr(exc, "line", None)
            where = f"line {line}" if line is not None else "the bad input"
            diag(
                f"stopped at {where}; everything before it is saved in session "
                f"'{session.name}' ({session.n_inputs} inputs). Fix it and continue with "
                f"`{again}`"
            )
            raise
        if code == ExitCode.INCOMPLETE:
            ask = session.pending
            diag(
                f"input ended before the session finished; session '{session.name}' is saved "
                f"({session.n_inputs} inputs). The robot is waiting for: "
                f"{ask.question if ask else '-'}"
            )
            diag(f"continue with `{again}`")
        else:
            for text in done:
                diag(text)
        return code
    finally:
        if runner is not None:
            runner.close()
        session.close()


def make_voice(enabled: bool, err: IO[str] | None = None) -> Any:
    """A :class:`~baxter_tutor.robot.voice.Voice` for ``--voice`` (None when not asked for). When
    espeak-ng is missing the Voice says so once on ``err`` and stays silent."""
    if not enabled:
        return None
    from baxter_tutor.robot.voice import Voice

    return Voice(True, stderr=err)


def _echo(runner: TranscriptRunner) -> Callable[[list[str]], None]:
    """Print the simulated expert's inputs as ``Expert: ...`` lines (oracle mode only)."""

    def echo(lines: list[str]) -> None:
        if lines and lines[0].strip() == "script":
            body = [ln for ln in lines[1:-1] if ln.strip() and not ln.strip().startswith("#")]
            text = f"(demonstrates with the gamepad: {len(body)} control lines)"
        else:
            text = " / ".join(lines)
        if runner.jsonl:
            runner._json({"kind": "expert", "lines": list(lines)})
        else:
            runner._line(f"Expert: {text}")

    return echo


def _make_oracle(session: Any) -> Any:
    from baxter_tutor.study.oracle import oracle_for_session

    return oracle_for_session(session)


def run_stdin(sessions_dir: str | Path | None = None) -> int:
    """A new expert session on the bundled demonstrations, answered from stdin (what
    ``baxter-tutor`` alone does when stdin is not a terminal)."""
    return run(None, root=sessions_dir)


def read_transcript_file(path: str | Path) -> IO[bytes]:
    """Open a transcript file for :func:`run` (TranscriptError if it cannot be read)."""
    return open_user_file(
        path, TranscriptError, what="a transcript", missing_hint="check the path of the transcript"
    )


# An in-memory text stream type for tests that call run(out=...).
StringIO = io.StringIO
