"""Spoken prompts: real espeak-ng writes audible speech; without it, one message and no speech."""

from __future__ import annotations

import array
import math
import os
import stat
import sys
import wave

import pytest

from baxter_tutor.robot import voice
from baxter_tutor.robot.voice import MISSING_MESSAGE, Voice


@pytest.fixture(autouse=True)
def _fresh_warning(monkeypatch):
    monkeypatch.delenv(voice.ENV_PROGRAM, raising=False)
    voice._reset_warning()
    yield
    voice._reset_warning()


def _rms(path) -> tuple[float, float]:
    with wave.open(str(path), "rb") as w:
        assert w.getsampwidth() == 2
        frames = w.readframes(w.getnframes())
        seconds = w.getnframes() / w.getframerate()
    samples = array.array("h", frames)
    return math.sqrt(sum(s * s for s in samples) / max(1, len(samples))), seconds


def test_espeak_ng_writes_audible_speech(tmp_path, capsys):
    """The real speech. It fails (never skips) without espeak-ng: .ci/run installs it and
    says so loudly when it cannot, so a run without speech is never counted as passing."""
    assert voice.available(), (
        "espeak-ng is not installed: install it (apt-get install espeak-ng); "
        "--voice cannot be tested without it"
    )
    v = Voice(True)
    assert v.active
    out = v.to_wav("In 'circle down', the shoulder s1 stayed too low.", tmp_path / "line.wav")
    rms, seconds = _rms(out)
    assert seconds > 1.0
    assert rms > 300  # 16-bit samples; silence is 0
    # a line starting with '-' is text, not an option
    rms2, _ = _rms(v.to_wav("-w not an option", tmp_path / "dash.wav"))
    assert rms2 > 300
    assert MISSING_MESSAGE not in capsys.readouterr().err


def _fake_espeak(tmp_path):
    """A stand-in program that records its arguments and stdin (unit test of the call)."""
    prog = tmp_path / "fake-espeak"
    log = tmp_path / "calls.txt"
    prog.write_text(
        f"#!{sys.executable}\n"
        "import sys\n"
        f"open({str(log)!r}, 'a').write(repr(sys.argv[1:]) + ' ' + repr(sys.stdin.read()) + "
        "'\\n')\n"
    )
    prog.chmod(prog.stat().st_mode | stat.S_IXUSR)
    return prog, log


def test_say_runs_the_program_without_a_shell_and_returns(tmp_path, monkeypatch):
    prog, log = _fake_espeak(tmp_path)
    monkeypatch.setenv(voice.ENV_PROGRAM, str(prog))
    with Voice(True, speed=150) as v:
        assert v.say("Hello; rm -rf / && echo $HOME") is True
        v.wait(timeout=20)
    line = log.read_text().strip()
    assert "'-s', '150', '--stdin'" in line
    assert "'Hello; rm -rf / && echo $HOME'" in line  # passed verbatim on stdin
    assert Voice(False).say("nothing") is False


def test_missing_espeak_says_so_once_and_everything_works(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv(voice.ENV_PROGRAM, "no-such-espeak-program")
    assert voice.available() is False and Voice.available() is False
    v = Voice(True)
    assert not v.active
    assert v.say("Hello") is False
    assert v.to_wav("Hello", tmp_path / "x.wav") is None
    assert not (tmp_path / "x.wav").exists()
    v.close()
    Voice(True).say("again")
    err = capsys.readouterr().err
    assert err.count(MISSING_MESSAGE) == 1
    assert "apt-get install espeak-ng" in err


def test_which_is_what_decides(monkeypatch, capsys):
    monkeypatch.setattr(voice.shutil, "which", lambda name: None)
    assert Voice(True).say("Hello") is False
    assert MISSING_MESSAGE in capsys.readouterr().err
    voice._reset_warning()
    assert Voice(False).say("Hello") is False
    assert capsys.readouterr().err == ""  # not asked for: no message


def test_failing_program_raises_device_error(tmp_path, monkeypatch):
    from baxter_tutor.common.errors import DeviceError

    prog = tmp_path / "broken-espeak"
    prog.write_text("#!/bin/sh\necho 'no voice data' >&2\nexit 3\n")
    prog.chmod(prog.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setenv(voice.ENV_PROGRAM, str(prog))
    with pytest.raises(DeviceError, match="no voice data"):
        Voice(True).to_wav("Hello", tmp_path / "y.wav")
    assert os.environ[voice.ENV_PROGRAM] == str(prog)
