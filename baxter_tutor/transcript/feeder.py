"""The transcript runner: carries out a session's effects as text and feeds it inputs.

Why: one object turns what a session machine emits (say, ask, play, record, return) into the
dialogue-only stdout (``Baxter: ...`` lines, or one JSON object per effect) and moves the
simulated arm, and turns each :class:`~baxter_tutor.transcript.reading.TranscriptItem` into an
answer or a demonstration for the session (which journals it before anything else happens).
The novice runner (:mod:`baxter_tutor.transcript.novice`) subclasses it for its wording.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import IO, Any

import numpy as np

from baxter_tutor.common.errors import (
    BaxterTutorError,
    ControlScriptError,
    ExitCode,
    TrajectoryFileError,
    TranscriptError,
)
from baxter_tutor.common.text import json_safe, safe_block, safe_line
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
from baxter_tutor.transcript.reading import TranscriptItem
from baxter_tutor.transcript.sim import TranscriptSim

__all__ = ["DEFAULT_SPEED", "TranscriptRunner"]

#: Playback speed factor of the simulated segments in transcript mode (nobody watches them;
#: the collision check runs on every frame, i.e. every ``speed`` x 10 ms of motion).
DEFAULT_SPEED = 4.0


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
        self.sim = TranscriptSim(session.side, self.speed) if sim else None
        self.base_dir = Path(base_dir) if base_dir is not None else Path.cwd()
        self.source = source
        self.verbose = verbose
        self.voice = voice
        self.strict_collisions = strict_collisions
        self._request: RequestDemonstration | None = None
        self.consumed = 0  #: inputs fed in this run

    # ---------------------------------------------------------------- output
    def _line(self, text: str) -> None:
        # Labels, names and file names in the dialogue come from people: a control or
        # direction character in them is shown escaped, never obeyed by the terminal.
        self.out.write(safe_line(text) + "\n")
        self.out.flush()

    def _json(self, obj: dict[str, Any]) -> None:
        self.out.write(json_safe(json.dumps(obj, ensure_ascii=False, allow_nan=False)) + "\n")
        self.out.flush()

    def diag(self, text: str) -> None:
        """A diagnostic line on stderr."""
        self.err.write(f"baxter-tutor: {safe_block(text)}\n")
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
