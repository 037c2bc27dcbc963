"""Parsing control scripts: text to :class:`~baxter_tutor.robot.control_script.ControlScript`,
every problem a :class:`~baxter_tutor.common.errors.ControlScriptError` naming its line
(docs/control-scripts.md lists them).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from baxter_tutor.common.errors import ControlScriptError
from baxter_tutor.common.files import open_user_file
from baxter_tutor.robot.control_script.model import (
    DEFAULT_RATE,
    DIRECTIVES,
    MAX_DURATION,
    MAX_TOTAL_DURATION,
    ControlInput,
    ControlScript,
    Wait,
)
from baxter_tutor.robot.joints import LOWER, POSES, SHORT_NAMES, UPPER, VELOCITY, Side

__all__ = ["MAX_SCRIPT_BYTES", "load_control_script", "parse_control_script"]

#: Largest control script file read (a script is a few lines per second of motion).
MAX_SCRIPT_BYTES = 16 * 1024 * 1024

_UNSIGNED = r"(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
_NUMBER_RE = re.compile(rf"[+-]?{_UNSIGNED}", re.ASCII)
_UNSIGNED_RE = re.compile(_UNSIGNED, re.ASCII)
_DURATION_RE = re.compile(rf"({_UNSIGNED})(s|ms)?", re.ASCII)
_JOINT_RE = re.compile(r"([A-Za-z_][A-Za-z0-9_]*?)([+-])(.*)", re.ASCII | re.DOTALL)
_IDENT_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*", re.ASCII)
_JOINT_LIST = " ".join(SHORT_NAMES)


class _Parser:
    def __init__(self, path: str | Path | None) -> None:
        self.path = None if path is None else str(path)
        self.arm: Side | None = None
        self.arm_line = 0
        self.start: np.ndarray | str | None = None
        self.start_line = 0
        self.rate = DEFAULT_RATE
        self.rate_line: int | None = None
        self.part: str | None = None
        self.steps: list[ControlInput | Wait] = []
        self.total = 0.0
        self.saw_code = False

    def fail(self, line: int | None, problem: str, hint: str) -> ControlScriptError:
        return ControlScriptError(self.path, problem, line=line, hint=hint)

    # -------------------------------------------------------------- helpers
    def duration(self, token: str, line: int) -> float:
        m = _DURATION_RE.fullmatch(token)
        if not m:
            raise self.fail(
                line,
                f"bad duration {_show(token)}",
                "a duration is a positive time like 1.2s, 800ms or 1.5 (seconds), and ends "
                "the line",
            )
        value = float(m.group(1)) / (1000.0 if m.group(2) == "ms" else 1.0)
        if not value > 0:
            raise self.fail(
                line,
                f"bad duration {_show(token)}: it must be more than 0",
                "remove the line, or give a positive time like 0.5s",
            )
        if value > MAX_DURATION:
            raise self.fail(
                line,
                f"bad duration {_show(token)}: {value:g} s is longer than {MAX_DURATION:g} s",
                "did you mean milliseconds (800ms)?",
            )
        return value

    def need_start(self, line: int) -> None:
        if self.start is None:
            raise self.fail(
                line,
                "missing start: a control input comes before any 'start' line",
                "begin the script with 'start untuck' (a pose name) or 'start' and 7 angles",
            )

    # -------------------------------------------------------------- directives
    def directive(self, word: str, args: list[str], rest: str, line: int) -> None:
        if word in ("arm", "start") and self.steps:
            raise self.fail(
                line,
                f"'{word}' must come before the first control input",
                f"move the '{word}' line to the top of the script",
            )
        if word == "arm":
            if self.arm is not None:
                raise self.fail(
                    line,
                    f"'arm' given twice (first on line {self.arm_line})",
                    "a script drives one arm; keep one 'arm' line",
                )
            if len(args) != 1 or args[0] not in ("left", "right"):
                raise self.fail(
                    line,
                    f"bad arm {_show(rest)}: expected 'left' or 'right'",
                    "write 'arm left' or 'arm right'",
                )
            self.arm = "left" if args[0] == "left" else "right"
            self.arm_line = line
        elif word == "start":
            if self.start is not None:
                raise self.fail(
                    line,
                    f"'start' given twice (first on line {self.start_line})",
                    "keep one 'start' line",
                )
            self.start = self.start_value(args, line)
            self.start_line = line
        elif word == "rate":
            if len(args) != 1 or not _UNSIGNED_RE.fullmatch(args[0]):
                raise self.fail(
                    line,
                    f"bad rate {_show(rest)}: expected one speed in rad/s",
                    "write e.g. 'rate 0.5' (a positive speed; the sign goes on each joint)",
                )
            value = float(args[0])
            if not 0 < value <= float(VELOCITY.max()):
                raise self.fail(
                    line,
                    f"bad rate {args[0]}: it must be more than 0 and at most "
                    f"{VELOCITY.max():g} rad/s",
                    "shoulder and elbow joints allow 1.5 rad/s, wrist joints 4.0 rad/s",
                )
            self.rate = value
            self.rate_line = line
        elif word == "part":
            if not rest:
                raise self.fail(line, "'part' needs a name", "write e.g. 'part Hello'")
            self.part = rest
        elif word == "wait":
            if len(args) == 2 and args[1] in ("s", "ms"):
                args = [args[0] + args[1]]
            if len(args) != 1:
                raise self.fail(
                    line,
                    f"bad wait {_show(rest)}: expected one duration",
                    "write e.g. 'wait 0.5s'",
                )
            self.need_start(line)
            self.add(Wait(line=line, duration=self.duration(args[0], line)))

    def start_value(self, args: list[str], line: int) -> np.ndarray | str:
        if len(args) == 1 and _IDENT_RE.fullmatch(args[0]):
            if args[0] not in POSES:
                raise self.fail(
                    line,
                    f"unknown pose name {_show(args[0])}",
                    f"use one of {', '.join(POSES)}, or 7 angles in rad",
                )
            return args[0]
        tokens = " ".join(args).replace(",", " ").split()
        bad = next((t for t in tokens if not _NUMBER_RE.fullmatch(t)), None)
        if bad is not None:
            raise self.fail(
                line,
                f"bad start value {_show(bad)}: not a number",
                f"give a pose name ({', '.join(POSES)}) or 7 angles in rad",
            )
        if len(tokens) != 7:
            raise self.fail(
                line,
                f"wrong number of start values: {len(tokens)}, expected 7 (s0 s1 e0 e1 w0 w1 w2)",
                "give all 7 joint angles in rad, or a pose name such as untuck",
            )
        q = np.array([float(t) for t in tokens])
        for k, name in enumerate(SHORT_NAMES):
            if not LOWER[k] <= q[k] <= UPPER[k]:
                raise self.fail(
                    line,
                    f"start outside limits: {name} = {float(q[k])!r} rad is outside "
                    f"[{LOWER[k]:.4f}, {UPPER[k]:.4f}]",
                    "Baxter cannot reach that angle; angles are in radians, not degrees",
                )
        return q

    # -------------------------------------------------------------- control input
    def control_input(self, tokens: list[str], label: str | None, line: int) -> None:
        if len(tokens) >= 3 and tokens[-1] in ("s", "ms") and _UNSIGNED_RE.fullmatch(tokens[-2]):
            tokens = [*tokens[:-2], tokens[-2] + tokens[-1]]
        if len(tokens) < 2:
            raise self.fail(
                line,
                f"missing duration after {_show(tokens[0])}",
                "end the line with how long the input is held, e.g. 's1- 1.2s'",
            )
        *joint_tokens, dur_token = tokens
        if not _DURATION_RE.fullmatch(dur_token) and _JOINT_RE.fullmatch(dur_token):
            raise self.fail(
                line,
                f"missing duration: the line ends with {_show(dur_token)}",
                "end the line with how long the input is held, e.g. 's1- e1+ 1.2s'",
            )
        if not _DURATION_RE.fullmatch(dur_token) and joint_tokens:
            if _UNSIGNED_RE.fullmatch(joint_tokens[-1]):
                dur_token = f"{joint_tokens[-1]} {dur_token}"
            self.duration(dur_token, line)  # raises "bad duration"
        rates: dict[str, float] = {}
        for tok in joint_tokens:
            if _DURATION_RE.fullmatch(tok):
                raise self.fail(
                    line,
                    f"duration {_show(tok)} in the middle of the line",
                    "one duration per line, after the joints: 's1- e1+ 1.2s'",
                )
            name, signed = self.joint_token(tok, line)
            if name in rates:
                raise self.fail(
                    line,
                    f"joint {name} appears twice on one line",
                    "name each joint once per control input",
                )
            rates[name] = signed
        duration = self.duration(dur_token, line)
        self.need_start(line)
        self.add(
            ControlInput(line=line, rates=rates, duration=duration, label=label, part=self.part)
        )

    def add(self, step: ControlInput | Wait) -> None:
        """Append a step, refusing the one that takes the script past its total limit."""
        total = self.total + step.duration
        if total > MAX_TOTAL_DURATION:
            raise self.fail(
                step.line,
                f"the script lasts too long: this line brings it to {total:g} s, more than "
                f"the {MAX_TOTAL_DURATION:g} s a script may last",
                "a demonstration lasts seconds: check the durations (800ms, not 800s)",
            )
        self.total = total
        self.steps.append(step)

    def joint_token(self, tok: str, line: int) -> tuple[str, float]:
        m = _JOINT_RE.fullmatch(tok)
        if m is None:
            ident = _IDENT_RE.match(tok)
            name = ident.group(0) if ident else ""
            if name in SHORT_NAMES:
                raise self.fail(
                    line,
                    f"bad direction in {_show(tok)}: {name} needs '+' or '-'",
                    f"write {name}+ or {name}- (optionally with a speed, e.g. {name}-0.4)",
                )
            raise self.fail(
                line,
                f"unknown joint {_show(tok)}",
                f"joints are {_JOINT_LIST}, each with + or -, e.g. 's1-'",
            )
        name, sign, mag = m.groups()
        if name not in SHORT_NAMES:
            hint = f"joints are {_JOINT_LIST}, each with + or -, e.g. 's1-'"
            if "_" in name:
                hint += "; the arm is chosen by the 'arm' line, not in the joint name"
            raise self.fail(line, f"unknown joint {_show(name)}", hint)
        k = SHORT_NAMES.index(name)
        if mag:
            if not _UNSIGNED_RE.fullmatch(mag):
                raise self.fail(
                    line,
                    f"bad direction or rate in {_show(tok)}",
                    f"write {name}+ or {name}-, optionally followed by a speed: {name}-0.4",
                )
            value = float(mag)
            if not value > 0:
                raise self.fail(
                    line,
                    f"bad rate in {_show(tok)}: it must be more than 0",
                    "leave the joint out of the line, or give a positive speed",
                )
            source = ""
        else:
            value = self.rate
            source = (
                f" (the rate set on line {self.rate_line})"
                if self.rate_line is not None
                else " (the default rate)"
            )
        if value > VELOCITY[k]:
            raise self.fail(
                line,
                f"rate above the velocity limit: {name} at {value:g} rad/s{source}; "
                f"{name} allows at most {VELOCITY[k]:g} rad/s",
                f"use a speed up to {VELOCITY[k]:g} rad/s for {name}",
            )
        return name, value if sign == "+" else -value

    # -------------------------------------------------------------- whole script
    def parse(self, text: str) -> ControlScript:
        lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
        for n, raw in enumerate(lines, start=1):
            code, hashmark, comment = raw.partition("#")
            code = code.strip()
            if not code:
                continue
            self.saw_code = True
            label = comment.strip() if hashmark and comment.strip() else None
            tokens = code.split()
            word = tokens[0]
            if word in DIRECTIVES:
                rest = code[len(word) :].strip()
                self.directive(word, tokens[1:], rest, n)
            elif _JOINT_RE.fullmatch(word) or word in SHORT_NAMES:
                self.control_input(tokens, label, n)
            elif _DURATION_RE.fullmatch(word) or _NUMBER_RE.fullmatch(word):
                raise self.fail(
                    n,
                    f"no joint before the duration {_show(word)}",
                    "name the joints first ('s1- 1.2s'), or write 'wait 1.2s' for a pause",
                )
            else:
                raise self.fail(
                    n,
                    f"unknown directive {_show(word)}",
                    f"lines are a directive ({', '.join(DIRECTIVES)}), a control input like "
                    "'s1- e1+ 1.2s', or a # comment",
                )
        if not self.saw_code:
            raise self.fail(
                None,
                "empty script: no directives and no control inputs",
                "start with 'start untuck', then control inputs like 's1- 1.2s'",
            )
        if not any(isinstance(s, ControlInput) for s in self.steps):
            raise self.fail(
                None,
                "no control inputs: the script never moves a joint",
                "add lines like 's1- e1+ 1.2s' after the 'start' line",
            )
        arm: Side = self.arm or "left"
        start = self.start
        q = POSES[start][arm] if isinstance(start, str) else start
        parts: list[str] = []
        for s in self.steps:
            if isinstance(s, ControlInput) and s.part is not None and s.part not in parts:
                parts.append(s.part)
        return ControlScript(
            arm=arm, start=np.array(q), steps=tuple(self.steps), parts=tuple(parts), path=self.path
        )


def _show(token: str, limit: int = 40) -> str:
    return repr(token if len(token) <= limit else token[:limit] + "...")


def parse_control_script(text: str, path: str | Path | None = None) -> ControlScript:
    """Parse a control script's text; ``path`` only names it in errors.

    Raises :class:`~baxter_tutor.common.errors.ControlScriptError` with the 1-based line of the
    first problem (``docs/control-scripts.md`` lists them).
    """
    if "\x00" in text:
        raise ControlScriptError(
            path,
            "is a binary file, not a control script (it holds a NUL character)",
            line=text.count("\n", 0, text.index("\x00")) + 1,
            hint="a control script is plain text, e.g. the bundled hello_please script",
        )
    if text.startswith("\ufeff"):
        text = text[1:]
    return _Parser(path).parse(text)


def load_control_script(path: str | Path) -> ControlScript:
    """Read and parse a control script file (UTF-8 text)."""
    p = Path(path)
    with open_user_file(
        p,
        ControlScriptError,
        what="a control script",
        max_bytes=MAX_SCRIPT_BYTES,
        missing_hint="check the path of the control script",
        directory_hint="give the path of one script file",
        read_hint="check the file's permissions",
    ) as fh:
        raw = fh.read(MAX_SCRIPT_BYTES + 1)
    if len(raw) > MAX_SCRIPT_BYTES:
        raise ControlScriptError(p, f"is larger than {MAX_SCRIPT_BYTES} bytes; not a script")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ControlScriptError(
            p,
            f"is not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start})",
            line=raw.count(b"\n", 0, exc.start) + 1,
            hint="save the script as UTF-8 plain text",
        ) from None
    return parse_control_script(text, p)
