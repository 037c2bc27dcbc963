"""Learning commands: ``learn``, ``segment``, ``score``, ``calibrate`` (docs/cli.md)."""

from __future__ import annotations

import json
from pathlib import Path

import click

from baxter_tutor.cli import main
from baxter_tutor.cli.options import FORCE, output
from baxter_tutor.common.errors import LearningError
from baxter_tutor.common.text import plural

_ARM = click.option(
    "--arm", type=click.Choice(["left", "right"]), default="left", show_default=True
)


def _read(path: Path, arm: str):
    """One arm of a Baxter SDK CSV (the reader names the file and line on any problem)."""
    from baxter_tutor.robot.sdk_csv import read_sdk_csv

    return read_sdk_csv(path, arm=arm)


def _segment_table(segments, title: str):
    from rich.table import Table

    table = Table(title=title, title_justify="left")
    for col in ("#", "start s", "end s", "classes", "description"):
        table.add_column(col, justify="right" if col.endswith("s") or col == "#" else "left")
    for s in segments:
        table.add_row(
            str(s.index),
            f"{s.start:.2f}",
            f"{s.end:.2f}",
            "".join(map(str, s.classes)),
            s.description,
        )
    return table


@main.command()
@click.argument("demos", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option(
    "-o", "--output", "out_path", type=click.Path(path_type=Path, dir_okay=False), required=True
)
@click.option("--segments", "segments_out", type=click.Path(path_type=Path, dir_okay=False))
@_ARM
@click.option("--exclude-outliers", is_flag=True, help="Drop flagged outlier demonstrations.")
@click.option(
    "--no-projection",
    is_flag=True,
    help="Write the average itself, not its projection onto ramps and holds.",
)
@click.option(
    "--averaging",
    type=click.Choice(["dba", "tslearn"]),
    default="dba",
    show_default=True,
    help="Our DBA, or tslearn's dtw_barycenter_averaging as a reference (slower).",
)
@FORCE
def learn(
    demos: tuple[Path, ...],
    out_path: Path,
    segments_out: Path | None,
    arm: str,
    exclude_outliers: bool,
    no_projection: bool,
    averaging: str,
    force: bool,
) -> None:
    """Average demonstrations (DBA) into a learned motion, cut at its change points and
    projected onto straight ramps and holds where they fit the demonstrations
    (--no-projection: the average itself). The file keeps the demonstrations' grippers and
    the other arm's mean pose."""
    from rich.console import Console

    from baxter_tutor.common.files import atomic_write_json
    from baxter_tutor.robot.sdk_csv import read_sdk_csv, write_sdk_csv

    if len(demos) < 2:
        raise LearningError(
            f"learning needs at least two demonstrations; got {len(demos)}",
            hint="record the task several times (the paper used four) and pass every file",
        )
    target = output(out_path, inputs=demos, force=force)
    seg_target = None
    if segments_out is not None:
        seg_target = output(segments_out, inputs=(*demos, out_path), force=force)
    trajs = [read_sdk_csv(p) for p in demos]
    # imported after the files are read: a bad file is reported without loading the
    # learning stack (scikit-learn's import is most of a command's start-up)
    from baxter_tutor.learning.pipeline import learn_motion

    learned = learn_motion(
        trajs,
        arm=arm,
        names=[p.name for p in demos],
        exclude_outliers=exclude_outliers,
        project=not no_projection,
        averaging=averaging,
    )
    err = Console(stderr=True)
    for o in learned.outliers:
        err.print(f"[yellow]outlier:[/] {o.message}")
    for name in learned.excluded:
        err.print(f"excluded {name}")
    write_sdk_csv(target.path, learned.robot_trajectory())
    if seg_target is not None:
        atomic_write_json(seg_target.path, learned.segments_json())
    click.echo(
        f"learned {target.path}{target.note} from "
        f"{plural(len(learned.used), 'demonstration')}: "
        f"{learned.trajectory.duration:.2f} s, {plural(len(learned.segments), 'segment')}, "
        f"{plural(len(learned.segments) - 1, 'change point')}"
    )


@main.command()
@click.argument("file", type=click.Path(path_type=Path))
@_ARM
@click.option("--json", "as_json", is_flag=True, help="One JSON object per segment.")
def segment(file: Path, arm: str, as_json: bool) -> None:
    """Cut a recording into action-primitive segments (change points)."""
    from rich.console import Console

    traj = _read(file, arm)  # read first: a bad file fails before the learning stack loads
    from baxter_tutor.learning.segmentation import segment_trajectory, unique_classes

    segments = segment_trajectory(traj)
    if as_json:
        click.echo(json.dumps([s.to_json() for s in segments], indent=1))
        return
    Console().print(
        _segment_table(
            segments,
            f"{file.name}: {plural(len(segments), 'segment')}, "
            f"{plural(len(unique_classes(segments)), 'unique class', 'unique classes')}",
        )
    )


@main.command()
@click.argument("file", type=click.Path(path_type=Path))
@click.option("--gold", type=click.Path(path_type=Path), help="Gold CSV (default: bundled).")
@_ARM
@click.option("--json", "as_json", is_flag=True)
def score(file: Path, gold: Path | None, arm: str, as_json: bool) -> None:
    """RMSE of a recording against the gold standard (both definitions, per joint)."""
    from rich.console import Console
    from rich.table import Table

    attempt = _read(file, arm)  # both read first: a bad file fails before the learning loads
    if gold is None:
        from baxter_tutor.data import gold_trajectory

        gold_traj = gold_trajectory()
    else:
        gold_traj = _read(gold, arm)
    from baxter_tutor.learning.pipeline import score as score_fn

    result = score_fn(attempt, gold_traj, arm=arm)
    if as_json:
        click.echo(json.dumps(result, indent=1))
        return
    table = Table(title=f"{file.name} against {gold.name if gold else 'the gold standard'} (rad)")
    table.add_column("joint")
    table.add_column("time-normalised RMSE", justify="right")
    table.add_column("DTW-aligned RMSE", justify="right")
    tn, dt = result["time_normalised_rmse"], result["dtw_rmse"]
    for j in result["joints"]:
        table.add_row(j, f"{tn['per_joint'][j]:.4f}", f"{dt['per_joint'][j]:.4f}")
    table.add_row("[bold]overall", f"[bold]{tn['overall']:.4f}", f"[bold]{dt['overall']:.4f}")
    Console().print(table)


@main.command()
@click.argument("labelled", type=click.Path(path_type=Path))
@click.option("--json", "as_json", is_flag=True)
def calibrate(labelled: Path, as_json: bool) -> None:
    """Compute the noise threshold eta from a hand-labelled recording (docs/learning.md)."""
    from baxter_tutor.learning.calibration import calibrate_file

    result = calibrate_file(labelled)
    if as_json:
        click.echo(json.dumps(result.to_json(), indent=1))
        return
    click.echo(
        f"eta = {result.eta:.6g} from {labelled} (per-sample agreement with the labels "
        f"{result.accuracy:.3f})"
    )
