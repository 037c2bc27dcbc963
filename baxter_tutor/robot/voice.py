"""Spoken prompts (``--voice``): the robot's lines and the subtask labels read out by espeak-ng.

The paper's participants found it hard to watch the robot and the monitor at once (its
section 5.1.2); speaking the labels during playback frees their eyes. Speech is optional:
when espeak-ng is not installed a single message on stderr says so and everything else runs
unchanged. espeak-ng is run as a subprocess without a shell, the text on its stdin (so a
line starting with '-' is never read as an option). ``BAXTER_TUTOR_ESPEAK`` names another
program (or a missing one, to test the fallback).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import IO

from baxter_tutor.common.errors import DeviceError

ENV_PROGRAM = "BAXTER_TUTOR_ESPEAK"
MISSING_MESSAGE = (
    "--voice: espeak-ng is not installed; continuing without speech (apt-get install espeak-ng)"
)
_warned = False


def program() -> str:
    """The speech program's name: ``$BAXTER_TUTOR_ESPEAK`` or ``espeak-ng``."""
    return os.environ.get(ENV_PROGRAM) or "espeak-ng"


def available() -> bool:
    """True when the speech program is on the PATH."""
    return shutil.which(program()) is not None


def _reset_warning() -> None:
    """Forget that the missing-program message was shown (for tests)."""
    global _warned
    _warned = False


class Voice:
    """Speaks text when ``enabled`` and espeak-ng is available; otherwise does nothing.

    ``say`` returns at once (the process runs in the background); a new line interrupts
    the previous one still being spoken by default, because the newest prompt (the label of
    the subtask now playing) is the one that matters. ``close`` stops any speech.
    """

    available = staticmethod(available)

    def __init__(
        self,
        enabled: bool,
        *,
        speed: int = 160,
        voice: str | None = None,
        stderr: IO[str] | None = None,
    ) -> None:
        self.enabled = bool(enabled)
        self.speed = int(speed)
        self.voice = voice
        self._stderr = stderr
        self._proc: subprocess.Popen[bytes] | None = None
        self._exe: str | None = None
        if self.enabled:
            self._exe = shutil.which(program())
            if self._exe is None:
                self._warn()

    @property
    def active(self) -> bool:
        """Speech requested and possible."""
        return self.enabled and self._exe is not None

    def _warn(self) -> None:
        global _warned
        if not _warned:
            print(MISSING_MESSAGE, file=self._stderr or sys.stderr, flush=True)
            _warned = True

    def _args(self) -> list[str]:
        assert self._exe is not None
        args = [self._exe, "-s", str(self.speed)]
        if self.voice:
            args += ["-v", self.voice]
        return args

    def say(self, text: str, *, interrupt: bool = True) -> bool:
        """Start speaking ``text`` in the background; False when nothing is spoken."""
        if not self.active or not text.strip():
            return False
        if interrupt:
            self.stop()
        try:
            proc = subprocess.Popen(
                [*self._args(), "--stdin"],
                stdin=subprocess.PIPE,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )
        except OSError:
            self._exe = None
            self._warn()
            return False
        assert proc.stdin is not None
        try:
            proc.stdin.write(text.encode("utf-8"))
            proc.stdin.close()
        except BrokenPipeError:
            pass
        self._proc = proc
        return True

    def to_wav(self, text: str, path: str | Path, *, timeout: float = 30.0) -> Path | None:
        """Write ``text`` as speech to the WAV file ``path`` (waits); None when unavailable.

        Raises :class:`~baxter_tutor.common.errors.DeviceError` when espeak-ng fails.
        """
        if self._exe is None:
            self._exe = shutil.which(program())
            if self._exe is None:
                self._warn()
                return None
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        try:
            res = subprocess.run(
                [*self._args(), "-w", str(p), "--stdin"],
                input=text.encode("utf-8"),
                capture_output=True,
                timeout=timeout,
                check=False,
            )
        except (OSError, subprocess.TimeoutExpired) as exc:
            raise DeviceError(f"espeak-ng could not write {p}: {exc}") from None
        if res.returncode != 0 or not p.exists():
            msg = res.stderr.decode("utf-8", "replace").strip() or f"exit code {res.returncode}"
            raise DeviceError(f"espeak-ng could not write {p}: {msg}")
        return p

    def speaking(self) -> bool:
        """True while the last line is still being spoken."""
        return self._proc is not None and self._proc.poll() is None

    def wait(self, timeout: float | None = None) -> None:
        """Block until the current line is finished (used at exit and in tests)."""
        if self._proc is not None:
            try:
                self._proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.stop()

    def stop(self) -> None:
        """Stop the line being spoken, if any (only our own process)."""
        proc, self._proc = self._proc, None
        if proc is not None and proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=2)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()

    def close(self) -> None:
        self.stop()

    def __enter__(self) -> Voice:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
