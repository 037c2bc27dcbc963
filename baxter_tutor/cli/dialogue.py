"""Dialogue commands: ``expert``, ``resume``, ``tree``, ``export``, ``sessions``.

``expert`` and ``resume`` run an :class:`~baxter_tutor.session.expert.ExpertSession`; when
stdin is not a terminal, or with ``--script FILE`` or ``--oracle``, they run it as a
transcript (:mod:`baxter_tutor.transcript.runner`; docs/transcripts.md). In a terminal they hand
over to the terminal app if it offers a hook for it (``baxter_tutor.cli.app.expert_in_app``
/ ``resume_in_app``), else they run the transcript mode on the terminal itself.
docs/cli.md, "Dialogue commands", documents the options and exit codes.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import click

from baxter_tutor.cli import main
from baxter_tutor.cli.options import FORCE, FiniteFloat, output
from baxter_tutor.common.errors import ExitCode, InputFileError, SessionError
from baxter_tutor.common.text import safe_block

# ----------------------------------------------------------------------------- options
# Shared by the transcript commands here and in cli/tutor.py (each keeps its own help words
# where they say something different).
SESSIONS_DIR = click.option(
    "--sessions-dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Folder of saved sessions (default: $BAXTER_TUTOR_SESSIONS or ./sessions).",
)
_SESSIONS_DIR = SESSIONS_DIR
JSONL = click.option("--jsonl", is_flag=True, help="Print one JSON object per event.")
NO_SIM = click.option("--no-sim", is_flag=True, help="Do not simulate the arm.")
SKIP_ANSWERED = click.option(
    "--skip-answered",
    is_flag=True,
    help="The transcript is the whole one the session started with: skip the inputs "
    "already saved (each is checked against the journal).",
)
STRICT_COLLISIONS = click.option(
    "--strict-collisions",
    is_flag=True,
    help="Stop the run (exit code 5) when an inline-script demonstration would make the "
    "simulated arm collide, instead of keeping it up to the last safe pose.",
)


def script_option(help: str) -> Any:
    return click.option(
        "--script",
        "script",
        type=click.Path(dir_okay=False, path_type=Path),
        default=None,
        help=help,
    )


def speed_option(help: str) -> Any:
    return click.option("--speed", type=FiniteFloat(0, open=True), default=None, help=help)


def verbose_option(help: str) -> Any:
    return click.option("-v", "--verbose", is_flag=True, help=help)


def voice_option(help: str) -> Any:
    return click.option("--voice", is_flag=True, help=help)


def apply_options(f: Any, options: list[Any]) -> Any:
    """Decorate ``f`` with ``options``, the first shown first in --help."""
    for opt in reversed(options):
        f = opt(f)
    return f


def _transcript_options(f: Any) -> Any:
    return apply_options(
        f,
        [
            script_option("Read the answers from this transcript file instead of stdin."),
            JSONL,
            click.option(
                "--oracle",
                is_flag=True,
                help="Let the simulated expert answer (from the session's gold standard).",
            ),
            SESSIONS_DIR,
            speed_option(
                "Playback speed of the simulated segments (default 4 in transcript mode)."
            ),
            NO_SIM,
            verbose_option("A line on stderr for every input once it is saved."),
            voice_option("Speak the robot's lines with espeak-ng (if installed)."),
            STRICT_COLLISIONS,
        ],
    )


def run_transcript_file(
    run: Any, script: Path | None, speed: float | None, terminal_note: str | None = None, **kw: Any
) -> int:
    """``run(lines, **kw)`` (``transcript.run`` or ``run_novice``) on ``--script FILE`` (its
    folder is where ``demo`` paths are taken from) or stdin, at ``--speed`` (default 4).
    ``terminal_note`` goes to stderr first when the inputs come from a terminal."""
    from baxter_tutor.transcript import runner as transcript

    if speed is not None and speed <= 0:
        raise click.BadParameter("must be positive", param_hint="--speed")
    kw["speed"] = transcript.DEFAULT_SPEED if speed is None else speed
    if script is not None:
        with transcript.read_transcript_file(script) as fh:
            return run(fh, source=str(script), base_dir=script.parent, **kw)
    if terminal_note is not None and sys.stdin.isatty():
        click.echo(terminal_note, err=True)
    return run(None, **kw)


# ----------------------------------------------------------------------------- commands
_TERMINAL_NOTE = "baxter-tutor: transcript mode on the terminal: type one answer per line"


def _app_hook(name: str) -> Any:
    """A function the terminal app offers for this command, or None."""
    try:
        from baxter_tutor.cli import app as app_module
    except ImportError:
        return None
    return getattr(app_module, name, None)


def _demos_from(paths: tuple[Path, ...]) -> tuple[list[Any] | None, list[str] | None]:
    """Read ``--demos`` (files, or folders of *.csv) as trajectories; names = file stems."""
    if not paths:
        return None, None
    from baxter_tutor.robot.sdk_csv import read_sdk_csv

    files: list[Path] = []
    for p in paths:
        if p.is_dir():
            found = sorted(p.glob("*.csv"))
            if not found:
                raise InputFileError(p, "holds no .csv recordings")
            files.extend(found)
        else:
            files.append(p)
    return [read_sdk_csv(f) for f in files], [f.stem for f in files]


def _run_transcript(
    hook_name: str,
    hook_kw: dict[str, Any],
    *,
    script: Path | None,
    oracle: bool,
    speed: float | None,
    no_sim: bool,
    sessions_dir: Path | None,
    **kw: Any,
) -> None:
    """Hand a terminal over to the app's hook ``hook_name`` when it offers one; otherwise
    (or for a script, the oracle, a pipe) run the session as a transcript with the
    transcript options (``kw``: jsonl, verbose, voice, strict_collisions, and the command's
    own). Exits."""
    if script is None and not oracle and sys.stdin.isatty():
        hook = _app_hook(hook_name)
        if hook is not None:
            sys.exit(int(hook(**hook_kw) or 0))
        click.echo(_TERMINAL_NOTE, err=True)
    from baxter_tutor.transcript import runner as transcript

    sys.exit(
        run_transcript_file(
            transcript.run, script, speed, oracle=oracle, sim=not no_sim, root=sessions_dir, **kw
        )
    )


@main.command("expert")
@click.option("--session", "name", default=None, help="Session name (default: expert-<time>).")
@click.option(
    "--demos",
    multiple=True,
    type=click.Path(exists=True, path_type=Path),
    help="A Baxter SDK CSV demonstration, or a folder of them (repeat for more). "
    "Default: the bundled demonstrations.",
)
@click.option("--task", default="Hello, please", show_default=True, help="The primary task.")
@click.option(
    "--parts",
    default="Hello,Please",
    show_default=True,
    help="The task's parts (secondary tasks), comma-separated.",
)
@click.option("--arm", type=click.Choice(["left", "right"]), default="left", show_default=True)
@click.option(
    "--gold",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    default=None,
    help="The task's gold standard, a control script (.ctl) or a Baxter SDK CSV: stored in the "
    "session; novices taught from it are scored against it, and --oracle answers from it "
    "(a .ctl). Default: the bundled gold with the bundled demonstrations, else none.",
)
@_transcript_options
def expert(
    name: str | None,
    demos: tuple[Path, ...],
    task: str,
    parts: str,
    arm: str,
    gold: Path | None,
    **options: Any,
) -> None:
    """Run an expert session: the robot learns from the demonstrations, then asks about
    each segment of the learned motion.

    With --session NAME of an existing session, continues it (like `resume`). When stdin
    is not a terminal (or with --script / --oracle) the answers are read line by line.
    """
    part_list = [p.strip() for p in parts.split(",") if p.strip()]
    if not part_list:
        raise click.BadParameter("give at least one part", param_hint="--parts")
    if name is not None:
        from baxter_tutor.session.names import validate_session_name

        validate_session_name(name)
    trajs, names = _demos_from(demos)
    _run_transcript(
        "expert_in_app",
        dict(
            name=name,
            sessions_dir=options["sessions_dir"],
            demos=trajs,
            task=task,
            parts=part_list,
            arm=arm,
        ),
        name=name,
        demos=trajs,
        demo_names=names,
        task=task,
        parts=part_list,
        arm=arm,
        gold=gold,
        **options,
    )


@main.command("resume")
@click.argument("name")
@SKIP_ANSWERED
@_transcript_options
def resume(name: str, skip_answered: bool, **options: Any) -> None:
    """Continue a saved session at its pending question."""
    from baxter_tutor.session.folder import SessionFolder

    sessions_dir = options["sessions_dir"]
    folder = SessionFolder(sessions_dir, name)  # refuses a name that is not a plain name
    if not folder.path.is_dir():
        folder.open()  # SessionNotFound with the known names
    # (not open() on an existing session: it would remove the temp files of a killed writer
    # before the session reports them in its warnings)
    if _kind(folder) == "novice":
        _resume_novice(name, skip_answered, options)
    _run_transcript(
        "resume_in_app",
        dict(name=name, sessions_dir=sessions_dir),
        name=name,
        resume=True,
        skip_answered=skip_answered,
        **options,
    )


def _kind(folder: Any) -> str | None:
    """The session's kind from its meta.json, or None when that cannot be read (opening the
    session then reports why)."""
    from baxter_tutor.common.errors import BaxterTutorError

    try:
        return str(folder.read_meta().get("kind"))
    except BaxterTutorError:
        return None


def _resume_novice(name: str, skip_answered: bool, options: dict[str, Any]) -> None:
    """``resume NAME`` of a novice session: what ``novice --session NAME`` does. Exits."""
    if options.get("oracle"):
        raise click.BadParameter(
            "the simulated expert answers expert sessions only", param_hint="--oracle"
        )
    from baxter_tutor.cli.tutor import novice_command

    novice_command(
        name=name,
        script=options["script"],
        jsonl=options["jsonl"],
        voice=options["voice"],
        sessions_dir=options["sessions_dir"],
        speed=options["speed"],
        no_sim=options["no_sim"],
        skip_answered=skip_answered,
        verbose=options["verbose"],
        strict_collisions=options["strict_collisions"],
    )


def _saved_hierarchy(name: str, sessions_dir: Path | None) -> tuple[Any, Any]:
    """The session's hierarchy as of its journal (replayed if the derived files lag behind
    and nobody has the session open), and its folder."""
    from baxter_tutor.dialogue.hierarchy import SemanticHierarchy
    from baxter_tutor.session.expert import JOURNAL_TYPES, ExpertSession
    from baxter_tutor.session.folder import SessionFolder
    from baxter_tutor.session.journal import Journal
    from baxter_tutor.session.lock import lock_holder
    from baxter_tutor.session.store import load_json

    folder = SessionFolder(sessions_dir, name).open()
    meta = folder.read_meta()
    if meta["kind"] != "expert":
        raise SessionError(f"session '{name}' is a {meta['kind']} session; it has no hierarchy")
    records = Journal.read(folder.journal_path, types=JOURNAL_TYPES).records
    behind = meta.get("inputs") != len(records) or not folder.hierarchy_path.exists()
    if behind:
        holder = lock_holder(folder.path)
        if holder is None:
            opened = ExpertSession.open(name, root=sessions_dir)  # replays, rewrites
            opened.close()
            for w in opened.warnings:
                click.echo(f"baxter-tutor: warning: {safe_block(w)}", err=True)
        else:
            click.echo(
                f"baxter-tutor: session '{name}' is in use by {holder.describe()}; showing its "
                "last saved state",
                err=True,
            )
    doc = load_json(folder.hierarchy_path)
    return SemanticHierarchy.from_json(doc, folder.hierarchy_path), folder


@main.command("tree")
@click.argument("session")
@click.option(
    "--png",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Also draw the tree as a PNG in the style of the paper's Figure 1.",
)
@FORCE
@_SESSIONS_DIR
def tree(session: str, png: Path | None, force: bool, sessions_dir: Path | None) -> None:
    """Show the semantic hierarchy of a session as a tree."""
    from rich.console import Console

    from baxter_tutor.dialogue.hierarchy_views import rich_tree

    target = None if png is None else output(png, force=force, sessions_dir=sessions_dir)
    hier, _ = _saved_hierarchy(session, sessions_dir)
    Console().print(rich_tree(hier))
    if target is not None:
        _draw_png(hier, target.path)
        click.echo(f"tree drawn in {target.path}{target.note}", err=True)


def _draw_png(hier: Any, path: Path) -> None:
    """The tree's PNG, written atomically (drawn into a temp folder first)."""
    import tempfile

    from baxter_tutor.common.files import atomic_write_bytes
    from baxter_tutor.dialogue.hierarchy_views import draw_png

    with tempfile.TemporaryDirectory() as tmp:
        drawn = Path(tmp) / "tree.png"
        draw_png(hier, drawn)
        atomic_write_bytes(path, drawn.read_bytes())


@main.command("export")
@click.argument("session")
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["csv", "graphml", "dot", "json"]),
    required=True,
    help="csv: the semantic motion (Baxter SDK CSV); graphml/dot/json: the hierarchy.",
)
@click.option(
    "-o",
    "--output",
    "out_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Write here (default: stdout).",
)
@FORCE
@_SESSIONS_DIR
def export(
    session: str, fmt: str, out_path: Path | None, force: bool, sessions_dir: Path | None
) -> None:
    """Export a session's semantic motion or hierarchy."""
    import json
    import tempfile

    from baxter_tutor.common.files import atomic_write_text
    from baxter_tutor.dialogue.hierarchy_views import to_dot, to_graphml

    target = None if out_path is None else output(out_path, force=force, sessions_dir=sessions_dir)
    hier, folder = _saved_hierarchy(session, sessions_dir)
    if fmt == "csv":
        if not folder.semantic_path.exists():
            raise SessionError(
                f"session '{session}' has no semantic motion yet: no motion has been kept",
                hint=f"answer more questions with `baxter-tutor resume {session}`",
            )
        text = folder.read_bytes(folder.SEMANTIC).decode("utf-8")
    elif fmt == "json":
        text = json.dumps(hier.to_json(), indent=1) + "\n"
    elif fmt == "dot":
        text = to_dot(hier)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            p = Path(tmp) / "h.graphml"
            to_graphml(hier, p)
            text = p.read_text(encoding="utf-8")
    if target is None:
        click.echo(text, nl=not text.endswith("\n"))
    else:
        atomic_write_text(target.path, text)
        click.echo(f"{fmt} of session '{session}' written to {target.path}{target.note}", err=True)


@main.command("sessions")
@_SESSIONS_DIR
def sessions(sessions_dir: Path | None) -> None:
    """List the saved sessions with their state."""
    from rich.console import Console
    from rich.table import Table
    from rich.text import Text

    from baxter_tutor.common.text import safe_line
    from baxter_tutor.session.folder import list_sessions
    from baxter_tutor.session.names import sessions_root

    def cell(value: object) -> Text:
        # Folder names and meta.json fields are not ours: no markup, no control characters.
        return Text(safe_line(str(value)))

    root = sessions_root(sessions_dir)
    infos = list_sessions(root)
    console = Console()
    if not infos:
        console.print(cell(f"no saved sessions in {root}"))
        return
    table = Table(title=cell(f"sessions in {root}"))
    for col in ("name", "kind", "state", "last change", "problem"):
        table.add_column(col, overflow="fold")
    for info in infos:
        state = info.state or ""
        if info.in_use is not None:
            state += f" (in use by {info.in_use.describe()})"
        updated = (info.updated or "")[:19].replace("T", " ")
        table.add_row(
            *(cell(v) for v in (info.name, info.kind or "?", state, updated, info.problem or ""))
        )
    console.print(table)


__all__ = ["ExitCode"]
