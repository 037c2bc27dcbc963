"""Robot commands: ``play``, ``convert``, ``simulate-demos``."""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import click

from baxter_tutor.cli import main
from baxter_tutor.cli.options import FORCE, FiniteFloat, output
from baxter_tutor.common.errors import CollisionError, InputFileError

if TYPE_CHECKING:  # joints imports numpy: the module stays light until a command runs
    from baxter_tutor.robot.joints import Side
    from baxter_tutor.robot.trajectory import Trajectory

#: A joint whose range over a recording is below this (rad) has not moved (the learning's
#: threshold for "a constant recording").
MOVE_THRESHOLD = 0.02


def _read_whole(path: Path) -> Trajectory:
    """Every joint of a Baxter SDK CSV or of a control script's motion."""
    from baxter_tutor.robot.control_script import load_control_script, run_control_script
    from baxter_tutor.robot.sdk_csv import read_sdk_csv

    if path.suffix.lower() in (".ctl", ".txt"):
        traj, _ = run_control_script(load_control_script(path))
        return traj
    return read_sdk_csv(path)


def choose_arm(traj: Trajectory, requested: str | None) -> tuple[str, str | None]:
    """The arm to play and a note for the user (``None`` when there is nothing to say).

    Without ``requested``: the arm that moves (range above :data:`MOVE_THRESHOLD` in some
    joint); the left one when both or neither move, saying so. With it: that arm, with a note
    when it is still while the other one moves.
    """
    import numpy as np

    present = [side for side in ("left", "right") if side in traj.sides]
    moving = [
        side
        for side in present
        if np.any(np.ptp(traj.arm(side).positions, axis=0) > MOVE_THRESHOLD)
    ]
    if requested is not None:
        other = "right" if requested == "left" else "left"
        if requested in present and requested not in moving and other in moving:
            return requested, (
                f"the {requested} arm is still in this recording and the {other} arm moves "
                f"(use --arm {other} to play it)"
            )
        return requested, None
    if len(present) == 1:
        return present[0], None
    if moving == ["right"]:
        return "right", "the left arm is still and the right arm moves: playing the right arm"
    if moving == ["left"] or not present:
        return "left", None
    if moving:
        return "left", "both arms move: playing the left arm (use --arm right for the other)"
    return "left", "neither arm moves: playing the left arm"


def load_motion(path: Path | None, arm: str | None) -> tuple[Trajectory, str, str, str | None]:
    """``(trajectory of the arm, its name, the arm, a note)`` from a Baxter SDK CSV or a
    control script (``None``: the gold motion); ``arm`` ``None`` picks the arm that moves."""
    if path is None:
        from baxter_tutor.data import gold_trajectory

        return gold_trajectory().arm("left"), "the gold standard", "left", None
    traj = _read_whole(path)
    side, note = choose_arm(traj, arm)
    if side not in traj.sides and path.suffix.lower() not in (".ctl", ".txt"):
        from baxter_tutor.robot.sdk_csv import read_sdk_csv

        read_sdk_csv(path, arm=side)  # raises the reader's message for the missing arm
    try:
        return traj.arm(side), str(path), side, note
    except KeyError as err:
        raise InputFileError(path, f"no {side} arm joints in the file") from err


@main.command()
@click.argument("file", required=False, type=click.Path(path_type=Path))
@click.option(
    "--arm",
    type=click.Choice(["left", "right"]),
    default=None,
    help="The arm to play (default: the one that moves in FILE).",
)
@click.option(
    "--speed",
    type=FiniteFloat(0, open=True),
    default=1.0,
    show_default=True,
    help="Playback speed factor.",
)
@click.option(
    "--frames",
    "frames_out",
    type=click.Path(path_type=Path, dir_okay=False),
    help="Write a strip of rendered frames to this PNG.",
)
@click.option(
    "--n-frames",
    type=click.IntRange(1, 1000),
    default=6,
    show_default=True,
    help="Frames in the strip (with --frames).",
)
@FORCE
def play(
    file: Path | None,
    arm: str | None,
    speed: float,
    frames_out: Path | None,
    n_frames: int,
    force: bool,
) -> None:
    """Play a Baxter SDK recording (or a control script) on the simulated Baxter, headless.

    With no FILE, plays the bundled gold standard "Hello, please". Without --arm, plays the
    arm that moves in FILE (and says so when the other one is still).
    """
    import numpy as np
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    if speed <= 0:
        raise click.BadParameter("must be positive", param_hint="--speed")
    if (
        frames_out is None
        and click.get_current_context().get_parameter_source("n_frames")
        == click.core.ParameterSource.COMMANDLINE
    ):
        raise click.BadParameter("is for the strip of --frames FILE.png", param_hint="--n-frames")
    strip = None
    if frames_out is not None:
        strip = output(frames_out, inputs=[file] if file else [], force=force)
    if arm == "right" and file is None:
        raise click.BadParameter("the gold standard is a left-arm motion", param_hint="--arm")
    # Read (and check) the file before the simulator loads: a bad file fails fast, and
    # pybullet's import banner never precedes the error.
    traj, name, arm, note = load_motion(file, arm)
    console = Console(stderr=True)
    if note is not None:
        console.print(f"note: {note}")
    # said at once, before PyBullet and the URDF load (the slow part of the start)
    click.echo(
        f"playing {name}: {traj.duration:.2f} s of the {arm} arm at speed {speed:g} "
        "(starting the simulator)",
        err=True,
    )
    from baxter_tutor.robot.sim import PyBulletArm, save_strip

    robot = PyBulletArm(cast("Side", arm))
    picks: list = []
    try:
        n_total = int(np.ceil(traj.duration / (speed * robot.control_dt) - 1e-9)) + 1
        wanted = {round(i * (n_total - 1) / max(n_frames - 1, 1)) for i in range(n_frames)}
        stopped = None
        wall0 = time.perf_counter()
        last = None
        with Progress(
            TextColumn("[bold]playing[/] {task.description}"),
            BarColumn(),
            TextColumn("{task.fields[t]:>6.2f} s"),
            TimeRemainingColumn(),
            console=console,
            transient=True,
        ) as progress:
            task = progress.add_task(name, total=n_total, t=0.0)
            for k, frame in enumerate(robot.play(traj, speed=speed)):
                last = frame
                if frames_out is not None and (k in wanted or frame.stopped):
                    picks.append(robot.render(320, 240))
                progress.update(task, advance=1, t=frame.traj_time - traj.start)
                if frame.stopped:
                    stopped = frame.stopped
        wall = time.perf_counter() - wall0
        sim = last.sim_time if last is not None else 0.0
        if strip is not None and picks:
            _save_strip(save_strip, strip.path, picks)
        click.echo(
            f"played {name} ({arm} arm, speed {speed:g}): {sim:.2f} s simulated in {wall:.2f} s"
            f" ({sim / max(wall, 1e-9):.0f}x real time)"
            + (f"; frames -> {strip.path}{strip.note}" if strip is not None and picks else "")
        )
        if stopped and last is not None:
            raise CollisionError(f"playback stopped at t = {last.traj_time:.2f} s: {stopped}")
    finally:
        robot.close()


def _save_strip(save_strip: Any, path: Path, picks: list) -> None:
    """The strip PNG, written atomically (drawn into a temp folder first)."""
    import tempfile

    from baxter_tutor.common.files import atomic_write_bytes

    with tempfile.TemporaryDirectory() as tmp:
        drawn = Path(tmp) / "strip.png"
        save_strip(drawn, picks, columns=min(len(picks), 3))
        atomic_write_bytes(path, drawn.read_bytes())


@main.command()
@click.argument("script", type=click.Path(path_type=Path))
@click.option(
    "-o", "--output", "out_path", type=click.Path(path_type=Path, dir_okay=False), required=True
)
@FORCE
def convert(script: Path, out_path: Path, force: bool) -> None:
    """Turn a control script into a Baxter SDK joint_recorder CSV."""
    from baxter_tutor.robot.control_script import load_control_script, run_control_script
    from baxter_tutor.robot.sdk_csv import write_sdk_csv

    target = output(out_path, inputs=[script], force=force)
    parsed = load_control_script(script)
    # Start one control period after 0: the SDK trajectory playback adds the arm's current
    # pose as a point at t = 0, so a file starting at 0 would give it two points there.
    traj, spans = run_control_script(parsed, t0=0.01)
    write_sdk_csv(target.path, traj)
    click.echo(
        f"{script} -> {target.path}: {len(spans)} control inputs, {traj.n_steps} rows, "
        f"{traj.duration:.2f} s{target.note}"
    )


@main.command("simulate-demos")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--experts", "n_experts", type=int, default=1, show_default=True)
@click.option("--demos", "n_demos", type=int, default=4, show_default=True)
@click.option("--script", type=click.Path(path_type=Path), help="Control script (default: gold).")
@click.option("--out", type=click.Path(path_type=Path, file_okay=False), required=True)
def simulate_demos(seed: int, n_experts: int, n_demos: int, script: Path | None, out: Path) -> None:
    """Write simulated expert demonstrations (CSV) and the truth of their boundaries (JSON)."""
    from baxter_tutor.data import load_gold_script
    from baxter_tutor.robot.control_script import load_control_script
    from baxter_tutor.study.experts import write_bundle

    if n_experts < 1 or n_demos < 1:
        raise click.BadParameter("need at least one expert and one demonstration")
    from baxter_tutor.robot.sim import PyBulletArm

    parsed = load_control_script(script) if script else load_gold_script()
    arm = PyBulletArm(parsed.arm)
    try:
        written = write_bundle(
            out,
            script=parsed,
            seed=seed,
            experts=n_experts,
            demos=n_demos,
            collision_check=arm.check_collision,
        )
    finally:
        arm.close()
    click.echo(f"wrote {len(written)} files under {out}")
