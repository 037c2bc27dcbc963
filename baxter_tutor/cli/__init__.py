"""The ``baxter-tutor`` command line (click).

Each area registers its commands from its own module (``robot``, ``learn``, ...); this module
owns the group and the one place where user errors become a message and an exit code.

A command's module is imported only when that command runs (:data:`_COMMANDS`): a command
that only reads a CSV then starts without the simulator, the dialogue or the study code, so
``segment`` answers in a fraction of a second. ``--help`` imports them all to list them.
"""

from __future__ import annotations

import importlib
import sys

import click

from baxter_tutor import __version__
from baxter_tutor.common.errors import BaxterTutorError, ExitCode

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
        try:
            return super().invoke(ctx)
        except BaxterTutorError as err:
            click.echo(f"baxter-tutor: error: {err}", err=True)
            ctx.exit(int(err.exit_code))
        except KeyboardInterrupt:
            click.echo("baxter-tutor: interrupted", err=True)
            ctx.exit(130)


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
