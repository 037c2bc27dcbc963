"""Option checks shared by the commands: finite numbers, and outputs that cannot destroy.

Why here: every command that takes a speed, a frame rate or a number of days takes it the
same way (``nan`` and ``inf`` are refused by click before any work, exit code 2), and every
command that writes a file (``export -o``, ``convert -o``, ``learn -o``, ``tree --png``,
``play --frames``) goes through :func:`output` first: never over one of its inputs, never
inside a session's folder, never over a read-only file, and over an existing file only with
``--force`` (docs/cli.md, "Outputs").
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import click

from baxter_tutor.common.files import OutputTarget, prepare_output

__all__ = ["FORCE", "FiniteFloat", "output"]


class FiniteFloat(click.ParamType):
    """A float that is a real number (not ``nan``/``inf``), above ``minimum`` (``open``: and
    not equal to it)."""

    name = "number"

    def __init__(self, minimum: float | None = None, *, open: bool = False) -> None:
        self.minimum = minimum
        self.open = open

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        if isinstance(value, float) and math.isfinite(value):
            number = value
        else:
            try:
                number = float(value)
            except (TypeError, ValueError):
                self.fail(f"{value!r} is not a number", param, ctx)
            if not math.isfinite(number):
                self.fail(f"{value!r} is not a finite number", param, ctx)
        if self.minimum is not None:
            if number < self.minimum or (self.open and number == self.minimum):
                word = "more than" if self.open else "at least"
                self.fail(f"{value!r}: it must be {word} {self.minimum:g}", param, ctx)
        return number


#: ``--force``: replace an existing output file (never an input or a session's file).
FORCE = click.option(
    "--force",
    is_flag=True,
    help="Replace the output file if it exists (never an input, a session's file or a "
    "read-only file).",
)


def output(
    path: Path,
    *,
    inputs: Sequence[Path] = (),
    force: bool = False,
    sessions_dir: Path | None = None,
) -> OutputTarget:
    """Check an output path before the command does any work (see the module docstring).

    ``sessions_dir``: the command's ``--sessions-dir`` (default: the sessions folder of
    ``$BAXTER_TUTOR_SESSIONS`` or ``./sessions``), inside whose session folders nothing is
    written.
    """
    from baxter_tutor.session.names import sessions_root

    return prepare_output(path, inputs=inputs, protected=[sessions_root(sessions_dir)], force=force)
