"""Tutoring commands: ``novice``, ``retention``, ``report`` and ``experiment teaching``.

``novice`` runs a :class:`~baxter_tutor.session.novice.NoviceSession` as a transcript
(:mod:`baxter_tutor.transcript.novice`; docs/tutoring.md): day 1 from a finished expert
session, or with ``--retention ID`` the participant's retention test. ``report`` is the
study's analysis over a folder of sessions; ``experiment teaching`` simulates the whole study.
"""

from __future__ import annotations

import sys
from datetime import datetime
from pathlib import Path
from typing import Any

import click

from baxter_tutor.cli import main
from baxter_tutor.cli.dialogue import (
    JSONL,
    NO_SIM,
    SESSIONS_DIR,
    SKIP_ANSWERED,
    STRICT_COLLISIONS,
    apply_options,
    run_transcript_file,
    script_option,
    speed_option,
    verbose_option,
    voice_option,
)
from baxter_tutor.cli.experiment import assumptions_table, experiment
from baxter_tutor.cli.options import FiniteFloat

MODEL_TITLE = "Simulated novice model: every parameter (the same for both groups)"
PROTOCOL_TITLE = "Simulated study protocol: the settings and standing assumptions"


def _clock(now: str | None) -> Any:
    if now is None:
        return None
    from baxter_tutor.tutoring.clock import parse_time

    fixed: datetime = parse_time(now, "--now")
    return lambda: fixed


def _run_novice(script: Path | None, **kwargs: Any) -> int:
    from baxter_tutor.transcript.novice import run_novice

    return run_transcript_file(
        run_novice,
        script,
        kwargs.pop("speed"),
        "baxter-tutor: transcript mode on the terminal: type one command per line "
        "(help lists them)",
        **kwargs,
    )


def _day1_options() -> list[Any]:
    """Options that only a new day-1 session takes (retention gets them from day 1)."""
    from baxter_tutor.tutoring.machine import STRATEGIES

    return [
        click.option(
            "--from",
            "expert",
            default=None,
            metavar="EXPERT_SESSION",
            help="The finished expert session whose learned task is taught.",
        ),
        click.option("--participant", default=None, help="The participant's id (e.g. P01)."),
        click.option(
            "--condition",
            type=click.Choice(["semantic", "control"]),
            default=None,
            help="semantic: the subtasks with their labels and tree; control: the whole "
            "motion only (no subtasks, no labels), as the paper ran it.",
        ),
        click.option(
            "--proficiency",
            type=click.IntRange(1, 5),
            default=None,
            help="Self-reported gamepad proficiency 1-5 (else the robot asks).",
        ),
        click.option(
            "--strategy",
            "strategies",
            multiple=True,
            type=click.Choice(list(STRATEGIES)),
            help="A teaching strategy on top of the paper's protocol (repeatable): "
            "practice-feedback says after each practice attempt what was furthest off. "
            "Off by default; the paper gave no feedback.",
        ),
        click.option(
            "--retention",
            "retention",
            default=None,
            metavar="ID",
            help="Run participant ID's retention test (no demonstration).",
        ),
    ]


def _common_options(session_help: str) -> list[Any]:
    """Options of both `novice` and `retention`."""
    return [
        click.option("--session", "name", default=None, help=session_help),
        click.option(
            "--day1",
            default=None,
            metavar="NAME",
            help="For the retention test: the day-1 session, if the participant has several.",
        ),
        click.option(
            "--min-gap-days",
            "min_gap",
            type=FiniteFloat(0),
            default=None,
            help="Warn when the retention test comes sooner than this (default 2, or "
            "$BAXTER_TUTOR_MIN_GAP_DAYS).",
        ),
        script_option("Read the inputs from this transcript file instead of stdin."),
        JSONL,
        voice_option("Speak the robot's lines and the labels with espeak-ng (if installed)."),
        SESSIONS_DIR,
        speed_option("Playback speed (default 4)."),
        NO_SIM,
        SKIP_ANSWERED,
        verbose_option("A stderr line per saved input."),
        STRICT_COLLISIONS,
        click.option(
            "--now",
            default=None,
            hidden=True,
            help="Tests and simulations only: take this ISO time as the clock.",
        ),
    ]


def _novice(**kw: Any) -> None:
    script = kw.pop("script")
    for key in ("expert", "participant", "condition", "proficiency", "retention"):
        kw.setdefault(key, None)
    kw.setdefault("strategies", ())
    if script is None and not kw["jsonl"] and sys.stdin.isatty():
        # A person at a terminal gets the app's novice screen on the same session object.
        from baxter_tutor.cli.dialogue import _app_hook

        hook = _app_hook("novice_in_app")
        if hook is not None:
            sys.exit(
                hook(
                    sessions_dir=kw["sessions_dir"],
                    name=kw["name"],
                    expert=kw["expert"],
                    participant=kw["participant"],
                    condition=kw["condition"],
                    proficiency=kw["proficiency"],
                    retention=kw["retention"],
                    day1=kw["day1"],
                    min_gap=kw["min_gap"],
                    strategies=tuple(kw["strategies"]),
                )
            )
    code = _run_novice(
        script,
        name=kw["name"],
        expert=kw["expert"],
        participant=kw["participant"],
        condition=kw["condition"],
        proficiency=kw["proficiency"],
        retention=kw["retention"],
        day1=kw["day1"],
        root=kw["sessions_dir"],
        jsonl=kw["jsonl"],
        voice=kw["voice"],
        speed=kw["speed"],
        sim=not kw["no_sim"],
        verbose=kw["verbose"],
        skip_answered=kw["skip_answered"],
        clock=_clock(kw["now"]),
        min_gap=kw["min_gap"],
        strict_collisions=kw["strict_collisions"],
        strategies=tuple(kw["strategies"]),
    )
    sys.exit(code)


def novice_command(**given: Any) -> None:
    """Run ``novice`` with these options (the others at their defaults): what ``resume NAME``
    of a novice session does. Exits."""
    kw: dict[str, Any] = dict.fromkeys(
        (
            "name",
            "expert",
            "participant",
            "condition",
            "proficiency",
            "retention",
            "day1",
            "min_gap",
            "script",
            "sessions_dir",
            "speed",
            "now",
        )
    )
    kw.update(jsonl=False, voice=False, no_sim=False, skip_answered=False, verbose=False)
    kw.update(strict_collisions=False, strategies=())
    kw.update(given)
    _novice(**kw)


def _novice_command(f: Any) -> Any:
    return apply_options(
        f,
        _day1_options()
        + _common_options(
            "Session name (default novice-<participant>; an existing one is resumed)."
        ),
    )


def _retention_command(f: Any) -> Any:
    return apply_options(
        f, _common_options("Name of the retention session (default <day-1 session>-retention).")
    )


@main.command("novice")
@_novice_command
def novice(**kw: Any) -> None:
    """Teach a novice the task a finished expert session learned (day 1), or run a
    participant's retention test with --retention ID.

    Day 1: the robot asks the gamepad proficiency (unless --proficiency) and demonstrates
    the task: in the semantic condition subtask by subtask with each label and its place in
    the task, in the control condition the whole motion with no labels. Then it takes
    commands: replay, practice, perform. The inputs are read line by line (stdin or
    --script); docs/tutoring.md.
    """
    _novice(**kw)


@main.command("retention")
@click.argument("participant_id", metavar="ID")
@_retention_command
def retention(participant_id: str, **kw: Any) -> None:
    """The retention test of participant ID (the same as `novice --retention ID`): the
    instructions (labels, or the joints to move), then one performance from memory."""
    kw["retention"] = participant_id
    _novice(**kw)


@main.command("report")
@click.argument("sessions_dir", type=click.Path(file_okay=False, path_type=Path), required=False)
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Write study.csv, experts.csv, report.json and the figures (PNG) here.",
)
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON on stdout.")
def report(sessions_dir: Path | None, out_dir: Path | None, as_json: bool) -> None:
    """The study's report over the sessions in SESSIONS_DIR (default: the sessions folder):
    per group mean, sd and n; Welch's t-test for day 1 and retention; the ANCOVA with
    proficiency; the experts' paired t-test; Figures 2-4 with --out."""
    from baxter_tutor.session.names import sessions_root

    root = sessions_root(sessions_dir)
    _print_report(root, out_dir, as_json)


def _print_report(root: Path, out_dir: Path | None, as_json: bool) -> Any:
    import json

    from rich.console import Console

    from baxter_tutor.study.report import build_report, rich_problems
    from baxter_tutor.study.stats import rich_tables

    result = build_report(root, out_dir)
    err = Console(stderr=True)
    for name, problem in result.problems:
        err.print(f"baxter-tutor: skipped session '{name}': {problem}", markup=False)
    if as_json:
        click.echo(json.dumps(result.to_json(), indent=2))
    else:
        con = Console()
        n = result.study.n
        con.print(
            f"{len(result.rows)} novice sessions ({n['semantic']} semantic and {n['control']} "
            f"control participants), {len({r['participant'] for r in result.expert_rows})} "
            f"expert sessions, in {root}"
        )
        for t in rich_tables(result.study):
            con.print(t)
        extra = rich_problems(result)
        if extra is not None:
            con.print(extra)
        for note in result.study.notes:
            con.print(f"note: {note}")
        if result.simulation is not None:
            con.print(f"[bold]note:[/] {result.simulation.get('note', 'simulated people')}")
            if result.simulation.get("protocol"):
                con.print(assumptions_table(result.simulation["protocol"], PROTOCOL_TITLE))
            if result.simulation.get("assumptions"):
                con.print(assumptions_table(result.simulation["assumptions"], MODEL_TITLE))
    for key, path in result.files.items():
        err.print(f"wrote {key}: {path}", markup=False)
    return result


@experiment.command("teaching")
@click.option(
    "--semantic", "n_semantic", type=click.IntRange(1, 500), default=20, show_default=True
)
@click.option("--control", "n_control", type=click.IntRange(1, 500), default=18, show_default=True)
@click.option(
    "--seed", type=int, default=0, show_default=True, help="Seed of the simulated people."
)
@click.option(
    "--task",
    "task_key",
    type=click.Choice(["hello-please", "hello-please-listen-to-me"]),
    default="hello-please",
    show_default=True,
    help="The bundled task taught (hello-please-listen-to-me: its expert session is made from "
    "simulated demonstrations of that gold standard).",
)
@click.option(
    "--strategy",
    "strategies",
    multiple=True,
    type=click.Choice(["practice-feedback"]),
    help="A teaching strategy on for both groups (off by default, as in the paper).",
)
@click.option(
    "--practice-rounds",
    type=click.IntRange(0, 20),
    default=None,
    help="Practice attempts each simulated novice makes on day 1 before the recorded "
    "performance (the paper: half an hour of practice; the number is an assumption). "
    "Default: study.teaching.PRACTICE_ROUNDS, printed in the protocol table.",
)
@click.option(
    "--effect",
    type=float,
    default=0.0,
    show_default=True,
    help="Power analysis: the hypothesised effect, a relative error reduction of the "
    "semantic group (0.2 = 20 %% smaller RMSE), added to the simulated outcomes (the sessions "
    "are not changed).",
)
@click.option(
    "--power-pool",
    type=click.IntRange(0, 2000),
    default=0,
    show_default=True,
    help="Power analysis: simulate this many more participants per group in memory as the "
    "populations (0: use the study's own participants).",
)
@click.option(
    "--power-reps",
    type=click.IntRange(50, 100000),
    default=2000,
    show_default=True,
    help="Power analysis: resampled studies per estimate.",
)
@click.option(
    "--paper-effects",
    is_flag=True,
    help="Power analysis: also find the effect giving the paper's p (day 1 0.5, retention "
    "0.18) and the power and n at it.",
)
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Write the report (CSV, JSON, figures) here; the sessions go to OUT/sessions.",
)
@click.option(
    "--sessions-dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Where the simulated sessions are saved (default OUT/sessions, else a temp folder).",
)
@click.option("--workers", type=click.IntRange(1, 16), default=2, show_default=True)
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON on stdout.")
def teaching(
    n_semantic: int,
    n_control: int,
    seed: int,
    task_key: str,
    strategies: tuple[str, ...],
    practice_rounds: int | None,
    effect: float,
    power_pool: int,
    power_reps: int,
    paper_effects: bool,
    out_dir: Path | None,
    sessions_dir: Path | None,
    workers: int,
    as_json: bool,
) -> None:
    """The teaching study (the paper's section 5) on simulated novices, through real
    novice sessions, then the same report as `baxter-tutor report`, the model's assumptions
    and a power analysis.

    The simulated novices have one set of parameters for both groups, and both groups' gamepad
    proficiency is drawn from one population (the paper's pooled mean); the groups differ only
    in what the robot presents. Simulated people cannot confirm the paper.
    """
    import json
    import tempfile

    from rich.console import Console
    from rich.progress import Progress

    from baxter_tutor.study.teaching import (
        EXPERT_NAME,
        PRACTICE_ROUNDS,
        make_bundled_expert,
        power_for_run,
        run_teaching_experiment,
    )

    if not -1.0 < effect < 1.0:
        raise click.BadParameter("must be between -1 and 1 (exclusive)", param_hint="--effect")
    err = Console(stderr=True)
    tmp = None
    if sessions_dir is None:
        if out_dir is not None:
            sessions_dir = out_dir / "sessions"
        else:
            tmp = tempfile.TemporaryDirectory(prefix="baxter-teaching-")
            sessions_dir = Path(tmp.name)
    if (sessions_dir / "novice-S01").exists() or (sessions_dir / "novice-C01").exists():
        from baxter_tutor.common.errors import SessionError

        raise SessionError(
            f"{sessions_dir} already holds simulated participants",
            hint="give an empty --sessions-dir or --out, or report on it with "
            f"`baxter-tutor report {sessions_dir}`",
        )
    try:
        if not (sessions_dir / EXPERT_NAME).exists():
            make_bundled_expert(sessions_dir, task_key)
        with Progress(console=err, transient=True) as progress:
            bar = progress.add_task("participants", total=n_semantic + n_control)
            run = run_teaching_experiment(
                sessions_dir,
                n_semantic=n_semantic,
                n_control=n_control,
                seed=seed,
                out_dir=out_dir,
                workers=workers,
                strategies=strategies,
                practice_rounds=PRACTICE_ROUNDS if practice_rounds is None else practice_rounds,
                progress=lambda i, n: progress.update(bar, completed=i),
            )
        power = power_for_run(
            run, effect=effect, pool=power_pool, reps=power_reps, paper=paper_effects
        )
        secs = ", ".join(f"{k} {v:.1f} s" for k, v in run.seconds.items())
        err.print(f"simulated {n_semantic} + {n_control} participants in {sessions_dir} ({secs})")
        if out_dir is not None:
            from baxter_tutor.common.files import atomic_write_text

            doc = {
                "power": power.to_json(),
                "assumptions": run.assumptions,
                "protocol": run.protocol,
            }
            path = Path(out_dir) / "power.json"
            atomic_write_text(path, json.dumps(doc, indent=2) + "\n")
            run.report.files["power_json"] = str(path)
        if as_json:
            doc = run.report.to_json()
            doc["settings"] = run.settings
            doc["seconds"] = run.seconds
            doc["assumptions"] = run.assumptions
            doc["protocol"] = run.protocol
            doc["power"] = power.to_json()
            click.echo(json.dumps(doc, indent=2))
        else:
            from baxter_tutor.study.power import rich_power_table
            from baxter_tutor.study.stats import rich_tables

            con = Console()
            con.print(
                "[bold]Simulated study[/]: simulated novices, one model for both groups. "
                "Simulated people cannot confirm the paper; the assumptions are below."
            )
            for t in rich_tables(run.report.study):
                con.print(t)
            con.print(rich_power_table(power))
            con.print(assumptions_table(run.protocol, PROTOCOL_TITLE))
            con.print(assumptions_table(run.assumptions, MODEL_TITLE))
        for key, path in run.report.files.items():
            err.print(f"wrote {key}: {path}", markup=False)
    finally:
        if tmp is not None:
            tmp.cleanup()
