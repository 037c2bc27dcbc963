"""``baxter-tutor app``: the terminal app (also what ``baxter-tutor`` alone runs).

When stdin is not a terminal there is nobody to press keys, so the same expert session runs
as a transcript instead (answers read line by line from stdin), and stderr says so.
"""

from __future__ import annotations

import sys
from pathlib import Path

import click

from baxter_tutor.cli import main
from baxter_tutor.cli.options import FiniteFloat
from baxter_tutor.common.errors import ExitCode


def _run_transcript(sessions_dir: Path | None) -> int:
    try:
        from baxter_tutor.transcript import runner as transcript
    except ModuleNotFoundError as err:
        if err.name != "baxter_tutor.transcript.runner":
            raise
        click.echo(
            "baxter-tutor: stdin is not a terminal, so the app would run the transcript mode, "
            "but the transcript runner (baxter_tutor.transcript.runner) is not built yet",
            err=True,
        )
        return 2
    click.echo("baxter-tutor: stdin is not a terminal: running the transcript mode", err=True)
    run = getattr(transcript, "run_stdin", None) or getattr(transcript, "main", None)
    if run is None:
        click.echo("baxter-tutor: the transcript runner has no entry point", err=True)
        return 2
    result = run(sessions_dir=sessions_dir) if sessions_dir is not None else run()
    return int(result or 0)


@main.command("app")
@click.option(
    "--sessions-dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Folder of saved sessions (default: $BAXTER_TUTOR_SESSIONS or ./sessions).",
)
@click.option(
    "--speed",
    type=FiniteFloat(0, open=True),
    default=1.0,
    show_default=True,
    help="Playback speed.",
)
@click.option(
    "--fps",
    type=FiniteFloat(0, open=True),
    default=30.0,
    show_default=True,
    help="Robot view frame rate.",
)
@click.option("--no-gamepad", is_flag=True, help="Do not look for a gamepad.")
@click.option(
    "--tui/--transcript",
    "force_tui",
    default=None,
    help="Force the terminal app or the transcript mode (default: by whether stdin is a tty).",
)
def app(
    sessions_dir: Path | None,
    speed: float,
    fps: float,
    no_gamepad: bool,
    force_tui: bool | None,
) -> None:
    """Open the terminal app: expert and novice sessions, resume, the bundled demo."""
    if speed <= 0:
        raise click.BadParameter("must be positive", param_hint="--speed")
    if fps <= 0:
        raise click.BadParameter("must be positive", param_hint="--fps")
    use_tui = sys.stdin.isatty() if force_tui is None else force_tui
    if not use_tui:
        sys.exit(_run_transcript(sessions_dir))
    from baxter_tutor.tui.app import BaxterTutorApp

    BaxterTutorApp(
        sessions_dir=sessions_dir, playback_speed=speed, fps=fps, gamepad=not no_gamepad
    ).run()
    sys.exit(int(ExitCode.OK))


def expert_in_app(
    *,
    name: str | None,
    sessions_dir: Path | None,
    demos: list | None = None,
    task: str = "Hello, please",
    parts: list[str] | tuple[str, ...] = ("Hello", "Please"),
    arm: str = "left",
    **_: object,
) -> int:
    """``baxter-tutor expert`` in a terminal: the app opened on a new expert session."""
    from baxter_tutor.tui.app import BaxterTutorApp

    if arm != "left":
        click.echo("baxter-tutor: the terminal app drives the left arm only", err=True)
        return int(ExitCode.BAD_INPUT)
    BaxterTutorApp(
        sessions_dir=sessions_dir,
        demos=demos,
        task=task,
        parts=tuple(parts),
        start=("expert", name),
    ).run()
    return int(ExitCode.OK)


def resume_in_app(*, name: str, sessions_dir: Path | None, **_: object) -> int:
    """``baxter-tutor resume NAME`` in a terminal: the app opened on that session, on the
    screen of its kind (expert or novice)."""
    from baxter_tutor.tui.app import BaxterTutorApp

    BaxterTutorApp(sessions_dir=sessions_dir, start=("resume", name)).run()
    return int(ExitCode.OK)


def novice_in_app(
    *,
    sessions_dir: Path | None,
    name: str | None = None,
    expert: str | None = None,
    participant: str | None = None,
    condition: str | None = None,
    proficiency: int | None = None,
    retention: str | None = None,
    day1: str | None = None,
    min_gap: float | None = None,
    strategies: tuple[str, ...] = (),
    **_: object,
) -> int:
    """``baxter-tutor novice`` in a terminal: the app opened on the novice screen.

    ``retention`` (a participant id): that participant's retention test; otherwise a new
    day-1 session taught from ``expert`` (named ``name`` or ``novice-<participant>``), or the
    existing session of that name resumed. ``strategies`` (teaching strategies, e.g.
    ``practice-feedback``) go to a new session; ``min_gap`` is checked as the transcript
    checks it. Missing options are a usage error (exit code 2).
    """
    from baxter_tutor.session.opener import plan_novice

    # The one novice opener decides what the options mean (and refuses bad ones) before
    # the app starts; the app opens the session in a worker.
    plan = plan_novice(
        name=name,
        expert=expert,
        participant=participant,
        condition=condition,
        proficiency=proficiency,
        retention=retention,
        day1=day1,
        min_gap=min_gap,
        strategies=strategies,
        root=sessions_dir,
    )
    start = plan.start()
    options: dict[str, object] = {}
    if plan.action == "retention":
        options = {"day1": plan.day1}
    elif plan.action == "create":
        options = {
            "expert": plan.expert,
            "participant": plan.participant,
            "condition": plan.condition,
            "proficiency": plan.proficiency,
            "strategies": tuple(plan.strategies),
        }
    from baxter_tutor.tui.app import BaxterTutorApp

    BaxterTutorApp(sessions_dir=sessions_dir, start=start, start_options=options).run()
    return int(ExitCode.OK)
