"""The ``baxter-tutor`` command line (click).

Each area registers its commands from its own module (``robot``, ``learn``, ...); this module
owns the group and the one place where user errors become a message and an exit code.

A command's module is imported only when that command runs (:data:`_COMMANDS`): a command
that only reads a CSV then starts without the simulator, the dialogue or the study code, so
``segment`` answers in a fraction of a second. ``--help`` imports them all to list them.
"""

from __future__ import annotations

import errno
import importlib
import os
import sys
from typing import Any, NoReturn

import click

from baxter_tutor import __version__
from baxter_tutor.common.errors import BaxterTutorError, ExitCode, StreamClosedError

_NO_SPACE = (errno.ENOSPC, errno.EFBIG, errno.EDQUOT)


class _ClosedStream:
    """Stands in for a standard stream the process was started without (``<&-``, ``>&-``):
    reading or writing it is a clear error (exit code STREAM_CLOSED), not a silent no-op or
    an AttributeError."""

    def __init__(self, name: str, hint: str) -> None:
        self.name = name
        self.hint = hint

    def _closed(self) -> NoReturn:
        raise StreamClosedError(f"standard {self.name} is closed", hint=self.hint)

    def write(self, text: str) -> int:
        self._closed()

    def read(self, *args: Any) -> Any:
        self._closed()

    readline = read

    @property
    def buffer(self) -> Any:
        self._closed()

    def fileno(self) -> int:
        raise OSError(errno.EBADF, f"standard {self.name} is closed")

    def isatty(self) -> bool:
        return False

    def flush(self) -> None:
        pass


def _guard_streams() -> None:
    if sys.stdin is None:
        sys.stdin = _ClosedStream("input", "give the answers with --script FILE, or pipe them in")
    if sys.stdout is None:
        sys.stdout = _ClosedStream(
            "output", "run the command with its output going somewhere (a file: > out.txt)"
        )


def _silence_stdout() -> None:
    """After stdout failed: send what is still buffered to /dev/null, so the interpreter's
    last flush does not print a second, confusing error."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.close(devnull)
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - lives until exit
    except OSError:
        pass


def _stream_failure(exc: OSError) -> BaxterTutorError | None:
    """The error to report for an OSError that escaped a command, or None (a bug): writing
    stdout failed (a full disk, a file-size limit, a reader that went away)."""
    from baxter_tutor.common.errors import NoSpaceError

    if exc.errno == errno.EPIPE:
        return StreamClosedError(
            "stopped: the program reading the output went away (a closed pipe, e.g. `| head`)",
            hint="everything recorded up to here is saved; run the command again to see the rest",
        )
    if exc.errno in _NO_SPACE:
        return NoSpaceError(
            f"cannot write the output: {exc.strerror or exc} (the disk is full or a "
            "file-size limit was hit)",
            hint="free some space or write elsewhere; everything recorded is saved",
        )
    return None


#: Each command and the modules of ``baxter_tutor.cli`` that define it (``experiment``'s
#: subcommands live in two). ``tests/test_cli_start.py`` checks this against the commands
#: the modules register.
_COMMANDS: dict[str, tuple[str, ...]] = {
    "app": ("app",),
    "expert": ("dialogue",),
    "resume": ("dialogue",),
    "tree": ("dialogue",),
    "export": ("dialogue",),
    "sessions": ("dialogue",),
    "learn": ("learn",),
    "segment": ("learn",),
    "score": ("learn",),
    "calibrate": ("learn",),
    "play": ("robot",),
    "convert": ("robot",),
    "simulate-demos": ("robot",),
    "novice": ("tutor",),
    "retention": ("tutor",),
    "report": ("tutor",),
    "experiment": ("experiment", "tutor"),
}


def _load(modules: tuple[str, ...]) -> None:
    for name in modules:
        importlib.import_module(f"baxter_tutor.cli.{name}")


class _Group(click.Group):
    """A click group that turns project errors into one clear line and their exit code, and
    imports a command's module only when the command is asked for."""

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        _load(_COMMANDS.get(cmd_name, ()))  # a no-op once imported
        return super().get_command(ctx, cmd_name)

    def list_commands(self, ctx: click.Context) -> list[str]:
        _load(tuple(dict.fromkeys(m for ms in _COMMANDS.values() for m in ms)))
        return super().list_commands(ctx)

    def invoke(self, ctx: click.Context) -> object:
        _guard_streams()
        try:
            try:
                return super().invoke(ctx)
            finally:
                # A full disk shows up when the last buffered output is written: here, where
                # it can be reported, not at the interpreter's exit.
                sys.stdout.flush()
        except BaxterTutorError as err:
            if isinstance(err, StreamClosedError):
                _silence_stdout()
            click.echo(f"baxter-tutor: error: {err}", err=True)
            ctx.exit(int(err.exit_code))
        except KeyboardInterrupt:
            click.echo("baxter-tutor: interrupted", err=True)
            ctx.exit(130)
        except OSError as exc:
            failure = _stream_failure(exc)
            if failure is None:
                raise
            _silence_stdout()
            click.echo(f"baxter-tutor: error: {failure}", err=True)
            ctx.exit(int(failure.exit_code))


@click.group(cls=_Group, invoke_without_command=True)
@click.version_option(__version__, prog_name="baxter-tutor")
@click.pass_context
def main(ctx: click.Context) -> None:
    """A simulated Baxter that learns "Hello, please" from an expert and teaches it to novices.

    With no command, opens the terminal app (or, when stdin is not a terminal, runs the
    expert dialogue as a transcript).
    """
    if ctx.invoked_subcommand is None:
        default = main.get_command(ctx, "app")
        if default is None:
            click.echo(ctx.get_help())
            ctx.exit(int(ExitCode.OK))
        ctx.invoke(default)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
