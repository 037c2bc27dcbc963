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

The package is split by responsibility: :mod:`~baxter_tutor.transcript.reading` (lines to
inputs), :mod:`~baxter_tutor.transcript.sim` (the simulated arm),
:mod:`~baxter_tutor.transcript.feeder` (the runner: effects out, inputs in),
:mod:`~baxter_tutor.transcript.drive` (one session run start to end),
:mod:`~baxter_tutor.transcript.oracle` (the simulated expert answering) and this module, the
expert entry point, which also re-exports the public names of the others.

Front end: may import pybullet (lazily, only when the simulator is on).
"""

from __future__ import annotations

import sys
from collections.abc import Iterable, Sequence
from datetime import datetime
from pathlib import Path
from typing import IO, Any

from baxter_tutor.common.errors import SessionError
from baxter_tutor.robot.trajectory import Trajectory
from baxter_tutor.transcript.drive import diag_to, drive_session, make_voice
from baxter_tutor.transcript.feeder import DEFAULT_SPEED, TranscriptRunner
from baxter_tutor.transcript.oracle import oracle_items
from baxter_tutor.transcript.reading import (
    MAX_LINE_CHARS,
    TranscriptItem,
    iter_lines,
    read_items,
    read_transcript_file,
)

__all__ = [
    "DEFAULT_SPEED",
    "MAX_LINE_CHARS",
    "TranscriptItem",
    "TranscriptRunner",
    "auto_session_name",
    "diag_to",
    "drive_session",
    "iter_lines",
    "make_voice",
    "read_items",
    "read_transcript_file",
    "run",
    "run_stdin",
]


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
    pose. Returns 0 (finished) or 3 (input ended first; the session is saved). Raises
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
    return drive_session(
        session,
        TranscriptRunner,
        lines,
        items=oracle_items(session) if oracle else None,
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


def run_stdin(sessions_dir: str | Path | None = None) -> int:
    """A new expert session on the bundled demonstrations, answered from stdin (what
    ``baxter-tutor`` alone does when stdin is not a terminal)."""
    return run(None, root=sessions_dir)
