"""The ``baxter-tutor`` command line (click).

Each area registers its commands from its own module (``robot``, ``learn``, ...); this module
owns the group and the one place where user errors become a message and an exit code.
"""

from __future__ import annotations

import sys

import click

from baxter_tutor import __version__
from baxter_tutor.common.errors import BaxterTutorError, ExitCode


class _Group(click.Group):
    """A click group that turns project errors into one clear line and their exit code."""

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


def _register() -> None:
    """Import the command modules; each adds its commands to :data:`main`."""
    import importlib

    for name in ("robot", "learn", "dialogue", "app", "tutor", "experiment"):
        try:
            importlib.import_module(f"baxter_tutor.cli.{name}")
        except ModuleNotFoundError as err:  # an area not built yet
            if err.name != f"baxter_tutor.cli.{name}":
                raise


_register()

if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
