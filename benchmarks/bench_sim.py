"""Speed of the simulated Baxter (not a test; CI does not run it).

Prints: physics steps per second (stepSimulation) of the Baxter model against an empty
world and pybullet_data's r2d2; jog steps per second with and without the collision check;
the playback real-time factor of a 20 s trajectory; render frames per second at 160x96 and
320x192. ``--write-docs`` also replaces the "Simulation" section of docs/performance.md.

Usage: python benchmarks/bench_sim.py [--write-docs]
"""

from __future__ import annotations

import platform
import sys
import time
from collections.abc import Callable
from importlib.metadata import version
from pathlib import Path

import numpy as np
import pybullet as p
import pybullet_data

from baxter_tutor.robot.joints import POSES, joint_names
from baxter_tutor.robot.sim import PyBulletArm, default_urdf_path
from baxter_tutor.robot.teleop import jog_step
from baxter_tutor.robot.trajectory import Trajectory

DOC = Path(__file__).resolve().parents[1] / "docs" / "performance.md"
UNTUCK = POSES["untuck"]["left"]


def rate(fn: Callable[[], None], min_seconds: float = 1.0, batch: int = 50) -> float:
    """Calls per second of ``fn``, measured over at least ``min_seconds``."""
    fn()  # warm up
    n, t0 = 0, time.perf_counter()
    while True:
        for _ in range(batch):
            fn()
        n += batch
        elapsed = time.perf_counter() - t0
        if elapsed >= min_seconds:
            return n / elapsed


def step_rate(load: Callable[[int], None]) -> float:
    cid = p.connect(p.DIRECT)
    try:
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=cid)
        p.setGravity(0, 0, -9.81, physicsClientId=cid)
        p.setTimeStep(0.01, physicsClientId=cid)
        load(cid)
        return rate(lambda: p.stepSimulation(physicsClientId=cid), batch=200)
    finally:
        p.disconnect(physicsClientId=cid)


def load_baxter(cid: int) -> None:
    body = p.loadURDF(
        str(default_urdf_path()),
        useFixedBase=True,
        flags=p.URDF_USE_INERTIA_FROM_FILE,
        physicsClientId=cid,
    )
    for j, v in zip(range(5, 13), UNTUCK, strict=False):
        p.resetJointState(body, j, float(v), physicsClientId=cid)


def main(write_docs: bool) -> None:
    rows: list[tuple[str, str, str]] = []

    plane = step_rate(lambda cid: p.loadURDF("plane.urdf", physicsClientId=cid))
    r2d2 = step_rate(
        lambda cid: (
            p.loadURDF("plane.urdf", physicsClientId=cid),
            p.loadURDF("r2d2.urdf", (0, 0, 0.5), physicsClientId=cid),
        )
    )
    baxter = step_rate(load_baxter)
    rows.append(("stepSimulation, plane only", f"{plane:,.0f} steps/s", "empty-world cost"))
    rows.append(("stepSimulation, r2d2 on a plane (baseline)", f"{r2d2:,.0f} steps/s", "1.00"))
    rows.append(
        ("stepSimulation, Baxter (44 joints)", f"{baxter:,.0f} steps/s", f"{baxter / r2d2:.2f}")
    )
    rows.append(("  as real-time factor at 100 Hz", f"{baxter / 100:,.0f}x", ""))

    with PyBulletArm("left") as arm:
        cid, body = arm.client_id, arm.robot_id
        idx = [arm.link_index(f"left_{n}") for n in (
            "upper_shoulder", "lower_shoulder", "upper_elbow", "lower_elbow",
            "upper_forearm", "lower_forearm", "wrist")]  # fmt: skip
        q = UNTUCK.copy()
        v = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0])
        state = {"k": 0}

        def raw_jog() -> None:
            nonlocal q
            state["k"] += 1
            q, _, _ = jog_step(q, v if (state["k"] // 100) % 2 == 0 else -v)
            for j, a in zip(idx, q, strict=True):
                p.resetJointState(body, j, float(a), physicsClientId=cid)

        def checked_jog() -> None:
            state["k"] += 1
            arm.jog(v if (state["k"] // 100) % 2 == 0 else -v)

        raw = rate(raw_jog)
        arm.set_positions(UNTUCK)
        state["k"] = 0
        checked = rate(checked_jog)
        rows.append(("jog_step + resetJointState (baseline)", f"{raw:,.0f} steps/s", "1.00"))
        ratio = f"{checked / raw:.2f}"
        rows.append(("PyBulletArm.jog with collision check", f"{checked:,.0f} steps/s", ratio))
        rows.append(("  as real-time factor at 100 Hz", f"{checked / 100:,.0f}x", ""))

        times = np.arange(2001) * 0.01
        s = 0.5 - 0.5 * np.cos(2 * np.pi * times / 20.0)
        q1 = UNTUCK + np.array([0.3, -0.2, 0.2, -0.4, 0.3, -0.3, 0.4])
        traj = Trajectory(times, UNTUCK + s[:, None] * (q1 - UNTUCK), tuple(joint_names("left")))
        for speed in (1.0, 2.0):
            arm.set_positions(UNTUCK)
            t0 = time.perf_counter()
            frames = list(arm.play(traj, speed=speed))
            wall = time.perf_counter() - t0
            assert frames[-1].stopped is None
            sim = frames[-1].sim_time
            rows.append(
                (f"playback of a 20 s trajectory, speed {speed:g}",
                 f"{sim / wall:,.0f} sim s per wall s",
                 f"{len(frames)} frames in {wall:.2f} s; {traj.duration / wall:,.0f} traj s/s")
            )  # fmt: skip

        arm.set_positions(UNTUCK)
        for w, h in ((160, 96), (320, 192)):
            fps = rate(lambda w=w, h=h: arm.render(w, h), batch=5)
            rows.append((f"render {w}x{h} (ER_TINY_RENDERER)", f"{fps:,.1f} frames/s", ""))

    width = max(len(r[0]) for r in rows)
    for name, value, ratio in rows:
        print(f"{name:<{width}}  {value:>26}  {ratio}")
    if write_docs:
        write_section(rows)


def write_section(rows: list[tuple[str, str, str]]) -> None:
    machine = (
        f"{platform.machine()}, {platform.python_implementation()} {platform.python_version()}"
    )
    lines = [
        "## Simulation",
        "",
        f"`python benchmarks/bench_sim.py` on the development container ({machine}, "
        f"pybullet {version('pybullet')}, one core used, DIRECT mode). Ratios are against the "
        "baseline row above them in the same run.",
        "",
        "| measure | figure | ratio / note |",
        "|---|---|---|",
        *[f"| {n.strip()} | {v} | {r} |" for n, v, r in rows],
        "",
        "Jogging and playback are kinematic (`resetJointState`), so their cost is the joint",
        "writes plus the collision distance queries (8 arm links x 3 obstacles per pose);",
        "physics stepping is not needed for them. All of these run far above the 100 Hz",
        "control rate; rendering is the slow part, so a front end should render only the",
        "frames it shows (a strip of key frames, or the TUI's refresh rate), not every period.",
        "",
    ]
    text = (
        DOC.read_text() if DOC.exists() else "# Performance\n\nMeasured speeds of baxter_tutor.\n\n"
    )
    start = text.find("## Simulation")
    if start < 0:
        new = text.rstrip("\n") + "\n\n" + "\n".join(lines)
    else:
        end = text.find("\n## ", start + 1)
        new = text[:start] + "\n".join(lines) + ("" if end < 0 else text[end + 1 :])
    DOC.write_text(new)
    print(f"wrote the Simulation section of {DOC}")


if __name__ == "__main__":
    main("--write-docs" in sys.argv[1:])
