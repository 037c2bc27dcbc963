"""Moving the arm off the UI loop: playback, jumps to a pose, recordings, paced lines.

A screen hands a batch of :class:`Motion` items to :meth:`MotionRunner.run_motions`; one
thread worker carries them out in order. A new batch cancels the previous one (answering
while the robot still plays stops that playback); a lock makes the new worker wait the few
milliseconds until the old one has let go of the arm.

Each motion may carry chat ``lines`` that are written when the worker reaches it, so what
the robot says keeps pace with what it shows ("Subtask 3 of 12: ..." appears as subtask 3
starts, not with the other eleven at once). A ``say`` motion is only lines. Lines of a batch
that is cancelled before reaching them are written at once, so the chat still holds
everything the robot said.

Frames are rendered at ``fps`` from the worker and posted as coalescing messages, so the
UI shows the newest picture and the worker never waits for the UI. With ``realtime=False``
(tests, benchmarks) playback is not paced by the wall clock and frames are chosen by
simulated time, so the same batch always ends in the same picture.
"""

from __future__ import annotations

import itertools
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from textual import work
from textual.message import Message
from textual.worker import get_current_worker

from baxter_tutor.robot.trajectory import Trajectory
from baxter_tutor.tui.chat_log import ChatLog
from baxter_tutor.tui.joint_readout import JointReadout
from baxter_tutor.tui.recorder import Recorder
from baxter_tutor.tui.robot_view import RobotPanel

#: (who, text) of one chat line: who is ``robot``, ``you`` or ``note``.
Line = tuple[str, str]


@dataclass
class Motion:
    """One thing for the arm to do: ``kind`` is ``"play"`` (``trajectory``), ``"goto"``
    (``pose``, shape ``(7,)``), ``"record"`` (``recorder``) or ``"say"`` (nothing: only its
    ``lines``). ``caption`` is shown beside the robot view while it runs; ``lines`` are
    written to the chat when it starts; ``tag`` is handed back in :class:`MotionDone`."""

    kind: str
    trajectory: Trajectory | None = None
    pose: np.ndarray | None = None
    recorder: Recorder | None = None
    caption: str = ""
    tag: Any = None
    lines: list[Line] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)
    #: set on the UI thread once its lines are in the chat
    shown: bool = False
    batch: int = 0


@dataclass
class PlaybackStats:
    """Counters of the last playback (the benchmark reads them)."""

    frames: int = 0
    renders: int = 0
    wall: float = 0.0
    stopped: str | None = None


class MotionDone(Message):
    """A motion finished: ``result`` is the recording (for ``record``) or None."""

    def __init__(self, motion: Motion, result: Trajectory | None, stopped: str | None) -> None:
        super().__init__()
        self.motion = motion
        self.result = result
        self.stopped = stopped


class MotionStarted(Message):
    """A motion of the batch begins (posted from the worker): the novice screen moves its
    highlight to the subtask being played (``motion.tag``)."""

    def __init__(self, motion: Motion) -> None:
        super().__init__()
        self.motion = motion


class CaptionChanged(Message):
    """The caption beside the robot view changes (posted from the worker)."""

    def __init__(self, text: str) -> None:
        super().__init__()
        self.text = text


_BATCHES = itertools.count(1)


class MotionRunner:
    """Mixin for a Screen with a :class:`RobotPanel`, a :class:`JointReadout` and a
    :class:`ChatLog`.

    Needs the app to provide ``host`` (SimHost), ``playback_speed``, ``realtime``, ``fps``.
    Screens override the hooks :meth:`motion_started`, :meth:`motion_done` and
    :meth:`batch_finished` (all on the UI thread). ``playing`` is True while a batch that
    plays something runs.
    """

    _motion_lock: threading.Lock
    last_playback: PlaybackStats

    def _init_motion(self) -> None:
        self._motion_lock = threading.Lock()
        self.last_playback = PlaybackStats()
        self._batch: list[Motion] = []
        self._batch_id = 0
        self.playing = False

    # ---- hooks (UI thread)
    def motion_started(self, motion: Motion) -> None:
        """A motion of the current batch begins (its lines are already written)."""

    def motion_done(self, message: MotionDone) -> None:
        """A motion finished (``message.result`` is the recording of a ``record``)."""

    def batch_finished(self) -> None:
        """The last motion of the current batch is done (not called when it is cancelled)."""

    def write_lines(self, lines: Sequence[Line]) -> None:
        chat = self.query_one(ChatLog)  # type: ignore[attr-defined]
        for who, text in lines:
            {"robot": chat.robot, "you": chat.expert}.get(who, chat.note)(text)

    def _show_lines(self, motion: Motion) -> None:
        if not motion.shown:
            motion.shown = True
            if motion.lines:
                self.write_lines(motion.lines)

    def _flush_batch(self) -> None:
        """Write the lines of the motions the current batch has not reached yet."""
        for motion in self._batch:
            self._show_lines(motion)
        self._batch = []
        self.playing = False

    @property
    def busy(self) -> bool:
        """Whether a batch of motions is still running (or waiting to run)."""
        return any(
            w.group == "motion" and w.node is self and not w.is_finished
            for w in self.workers  # type: ignore[attr-defined]
        )

    # ---- UI thread
    def run_motions(self, motions: Sequence[Motion]) -> None:
        """Carry out ``motions`` in order in a thread worker (cancels the previous batch,
        whose lines not reached yet are written first). Lines before the first motion that
        moves the arm are written at once."""
        self._flush_batch()
        batch = list(motions)
        while batch and batch[0].kind == "say":
            self._show_lines(batch.pop(0))
        if not batch:
            return
        self._batch_id = next(_BATCHES)
        for motion in batch:
            motion.batch = self._batch_id
        batch.append(Motion("say", tag="end", batch=self._batch_id))
        self._batch = batch
        self.playing = any(m.kind == "play" for m in batch)
        panel = self.query_one(RobotPanel)  # type: ignore[attr-defined]
        readout = self.query_one(JointReadout)  # type: ignore[attr-defined]
        self._motion_worker(batch, panel.view, readout)

    def cancel_motions(self, *, flush: bool = True) -> None:
        """Stop the batch (the arm stays where it is); its remaining lines are written
        (unless ``flush`` is False: the screen is closing)."""
        if flush:
            self._flush_batch()
        else:
            self._batch, self.playing = [], False
        self.workers.cancel_group(self, "motion")  # type: ignore[attr-defined]

    def on_caption_changed(self, message: CaptionChanged) -> None:
        message.stop()
        self.query_one(RobotPanel).show_label(message.text)  # type: ignore[attr-defined]

    def on_motion_started(self, message: MotionStarted) -> None:
        message.stop()
        motion = message.motion
        if motion.batch != self._batch_id or motion.shown:
            return  # a cancelled batch's, or already written when it was cancelled
        self._show_lines(motion)
        if motion.kind == "say" and motion.tag == "end":
            self._batch = []
            self.playing = False
            self.batch_finished()
            return
        self.motion_started(motion)

    def on_motion_done(self, message: MotionDone) -> None:
        message.stop()
        if message.motion.kind == "say":
            return
        self.motion_done(message)

    # ---- worker thread
    @work(thread=True, exclusive=True, group="motion", exit_on_error=False)
    def _motion_worker(self, motions: list[Motion], view: Any, readout: JointReadout) -> None:
        """The widgets are looked up on the UI thread and handed in, so a screen that is
        closed while the arm moves never makes this thread query a dead DOM."""
        worker = get_current_worker()
        self._view, self._readout = view, readout
        with self._motion_lock:
            for motion in motions:
                if worker.is_cancelled:
                    break
                self.post_message(MotionStarted(motion))  # type: ignore[attr-defined]
                if motion.caption:
                    self.post_message(CaptionChanged(motion.caption))  # type: ignore[attr-defined]
                result: Trajectory | None = None
                stopped: str | None = None
                if motion.kind == "say":
                    continue
                if motion.kind == "play" and motion.trajectory is not None:
                    stopped = self._play(motion.trajectory, lambda: worker.is_cancelled)
                elif motion.kind == "goto" and motion.pose is not None:
                    self._goto(motion.pose)
                elif motion.kind == "record" and motion.recorder is not None:
                    result = motion.recorder.run(lambda: worker.is_cancelled)
                if worker.is_cancelled:
                    break  # an abandoned batch (and its recording) is not delivered
                self.post_message(MotionDone(motion, result, stopped))  # type: ignore[attr-defined]

    def _panel_parts(self) -> tuple[Any, JointReadout]:
        return self._view, self._readout

    def _goto(self, pose: np.ndarray) -> None:
        view, readout = self._panel_parts()
        q = self.app.host.set_positions(pose)  # type: ignore[attr-defined]
        view.render_now()
        readout.push(q)

    def _play(self, trajectory: Trajectory, cancelled: Callable[[], bool]) -> str | None:
        app = self.app  # type: ignore[attr-defined]
        view, readout = self._panel_parts()
        host = app.host
        speed = float(app.playback_speed)
        realtime = bool(app.realtime)
        interval = 1.0 / float(app.fps)
        dt = host.control_dt
        stats = PlaybackStats()
        wall0 = time.perf_counter()
        next_frame = 0.0
        frame = None
        for k, frame in enumerate(host.play(trajectory, speed)):
            if cancelled():
                break
            stats.frames += 1
            now = (time.perf_counter() - wall0) if realtime else k * dt
            if now >= next_frame or frame.stopped:
                view.render_now()
                readout.push(frame.positions)
                stats.renders += 1
                next_frame = max(next_frame + interval, now)
            if realtime:
                delay = wall0 + (k + 1) * dt - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)  # pacing the playback to the control rate
        if frame is not None and not cancelled():
            view.render_now()
            readout.push(frame.positions)
            stats.renders += 1
            stats.stopped = frame.stopped
        stats.wall = time.perf_counter() - wall0
        self.last_playback = stats
        return stats.stopped
