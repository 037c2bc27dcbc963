"""The terminal app's speed: launch to the first question, the robot view's frame rate,
input latency. Every figure is measured in this run, beside the baseline it is divided by.

All of it runs the real app headless under Textual's Pilot:

* **launch to the first question** (issue 16: under 0.8 s warm): from constructing
  :class:`BaxterTutorApp` on a new expert session to "Is the motion correct?" in the question
  panel, on the 4 bundled demonstrations. The first run pays the imports, and once its first
  question is drawn the app loads the learning's compiled kernels in a thread
  (``warm_learning``); the warm runs are the next ones in the same process, after that thread
  has finished. Baseline: creating the same
  session without the app (``ExpertDriver.create``: learning and the session's files) in the
  same process, so the ratio is what the app adds on top of the session layer.
* **robot view frames per second** (issue 16: at least 25 fps with a 118 x 66 pixel view):
  pictures drawn by the widget per wall second during a real-time playback of the gold
  standard on the demo screen, at the app's default frame rate. Baselines: that requested
  rate (the ratio says how much of it is delivered), and the rate one core could render and
  convert pictures of that size with nothing else to do (render + half-block conversion,
  timed in the same run).
* **input latency** during a real-time keyboard demonstration: from a key event entering
  the app to the first jog (joint command) that carries it, split into UI dispatch and the
  wait for the recorder's control loop.

    .venv/bin/python benchmarks/bench_tui.py [--launches 5] [--presses 200] [--write]

``--write`` replaces this script's section of docs/performance.md (only that section).
"""

from __future__ import annotations

import argparse
import asyncio
import os
import random
import re
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402
from _report import PERF, command, load, machine, write_section  # noqa: E402
from textual import events  # noqa: E402

from baxter_tutor.tui import robot_view  # noqa: E402
from baxter_tutor.tui.app import DEFAULT_FPS, BaxterTutorApp  # noqa: E402
from baxter_tutor.tui.demo import DemoScreen  # noqa: E402
from baxter_tutor.tui.expert import ExpertScreen, SessionReady  # noqa: E402
from baxter_tutor.tui.robot_view import RobotView, image_to_strips  # noqa: E402

#: The terminal size at which the demo screen's robot view is 118 x 66 pixels (issue 16).
FPS_SIZE = (160, 48)
FPS_PIXELS = (118, 66)
LAUNCH_SIZE = (160, 48)
#: Issue 16's targets.
LAUNCH_TARGET = 0.8
FPS_TARGET = 25.0


async def launch_to_question(root: Path, name: str) -> tuple[float, float]:
    """Wall and process-CPU seconds from App() to the first question in the question
    panel (CPU of every thread: learning, the app, the simulator)."""
    ready = asyncio.Event()

    def hook(message: object) -> None:
        if isinstance(message, SessionReady):
            ready.set()

    t0, c0 = time.perf_counter(), time.process_time()
    app = BaxterTutorApp(sessions_dir=root, gamepad=False, start=("expert", name))
    async with app.run_test(size=LAUNCH_SIZE, message_hook=hook) as pilot:
        await asyncio.wait_for(ready.wait(), 300)
        screen = app.screen
        assert isinstance(screen, ExpertScreen)
        while "Is the motion correct?" not in str(screen.query_one("#question").content):
            await pilot.pause(0)
        elapsed = time.perf_counter() - t0, time.process_time() - c0
        screen.cancel_motions()
    return elapsed


def session_alone(root: Path, name: str) -> tuple[float, float]:
    """Wall and process-CPU seconds to create the same session without the app (learning
    and the session's files)."""
    from baxter_tutor.tui.driver import ExpertDriver

    t0, c0 = time.perf_counter(), time.process_time()
    driver = ExpertDriver.create(name, root=root)
    elapsed = time.perf_counter() - t0, time.process_time() - c0
    driver.close()
    return elapsed


async def playback_fps(root: Path, fps: float) -> dict[str, float | str]:
    """Frames drawn per second while the gold standard plays in real time (demo screen)."""
    app = BaxterTutorApp(sessions_dir=root, gamepad=False, fps=fps)
    async with app.run_test(size=FPS_SIZE) as pilot:
        await pilot.pause()
        await pilot.press("d")
        screen = app.screen
        assert isinstance(screen, DemoScreen)
        view = screen.query_one(RobotView)
        await pilot.pause(0)
        shown0 = view.frames_shown
        t0 = time.perf_counter()
        await app.workers.wait_for_complete()
        wall = time.perf_counter() - t0
        await pilot.pause()
        stats = screen.last_playback
        shown = view.frames_shown - shown0
        w, h = view.pixel_size()
        host = app.host
        # the pictures of a playback: the gold standard every 40 ms, rendered and then
        # converted in order from an empty row cache, as the playback worker does
        from baxter_tutor.data import gold_trajectory

        gold = gold_trajectory().arm("left")
        poses = gold.positions[:: max(1, round(1.0 / (fps * 0.01)))][:80]
        images = []
        t = time.perf_counter()
        for q in poses:
            host.set_positions(q)
            images.append(host.render(w, h))
        render_s = (time.perf_counter() - t) / len(poses)
        robot_view._ROW_CACHE.clear()
        t = time.perf_counter()
        for img in images:
            image_to_strips(img)
        strips_s = (time.perf_counter() - t) / len(images)
    return {
        "wall": wall,
        "sim": stats.frames * 0.01,
        "shown": shown,
        "posted": stats.renders,
        "fps_shown": shown / stats.wall,
        "fps_posted": stats.renders / stats.wall,
        "render_ms": render_s * 1000,
        "strips_ms": strips_s * 1000,
        "capacity": 1.0 / (render_s + strips_s),
        "pixels": f"{w}x{h}",
    }


async def input_latency(root: Path, presses: int, seed: int = 0) -> dict[str, np.ndarray]:
    """Key event -> handled by the screen -> first jog carrying it (ms), during a recording."""
    rng = random.Random(seed)
    ready = asyncio.Event()

    def hook(message: object) -> None:
        if isinstance(message, SessionReady):
            ready.set()

    app = BaxterTutorApp(sessions_dir=root, gamepad=False, start=("expert", "latency"))
    async with app.run_test(size=LAUNCH_SIZE, message_hook=hook) as pilot:
        await asyncio.wait_for(ready.wait(), 300)
        screen = app.screen
        assert isinstance(screen, ExpertScreen)
        await pilot.pause(0)
        for key in ("n", "enter"):  # "no": the robot asks for a demonstration
            app.post_message(events.Key(key, "n" if key == "n" else "\r"))
            await pilot.pause(0)
        while screen.recorder is None:
            await pilot.pause(0)
        rec = screen.recorder
        posted = []
        for k in range(presses):
            key = "8" if k % 2 == 0 else "7"  # s1 up / down, so no joint limit is reached
            posted.append(time.perf_counter())
            app.post_message(events.Key(key, key))
            await asyncio.sleep(rng.uniform(0.025, 0.06))  # random phase of the 10 ms period
        await asyncio.sleep(0.05)
        app.post_message(events.Key("escape", None))  # cancel: nothing is kept
        while screen.recorder is not None or screen.feeding:
            await pilot.pause(0.01)
    # the first press starts the recording (it waits for the first move), so it has no
    # earlier control tick to wait for; every press is still counted
    n = min(len(posted), len(rec.press_times), len(rec.command_times))
    post = np.array(posted[:n])
    handled = np.array(rec.press_times[:n])
    cmd = np.array(rec.command_times[:n])
    return {
        "dispatch": (handled - post) * 1000,
        "tick": (cmd - handled) * 1000,
        "total": (cmd - post) * 1000,
    }


def _row(name: str, x: np.ndarray) -> str:
    p = np.percentile(x, [50, 95, 99])
    over = float(np.mean(x > 10.0) * 100)
    return (
        f"| {name} | {len(x)} | {p[0]:.2f} | {p[1]:.2f} | {p[2]:.2f} | {x.max():.2f} |"
        f" {over:.1f} % |"
    )


def _verdict(ok: bool) -> str:
    return "meets" if ok else "misses"


async def main_async(args: argparse.Namespace) -> str:
    load_start = load()
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "sessions"
        first = await launch_to_question(root, "bench-0")
        for thread in threading.enumerate():  # the app's one-time loading, then warm runs
            if thread.name == "warm learning":
                thread.join()
        launches, alone = [], []
        for i in range(1, max(2, args.launches)):  # interleaved: the same load for both
            launches.append(await launch_to_question(root, f"bench-{i}"))
            alone.append(session_alone(root, f"alone-{i}"))
        fps = await playback_fps(root, args.fps)
        lat = await input_latency(root, args.presses)
    warm_med = statistics.median(w for w, _ in launches)
    alone_med = statistics.median(w for w, _ in alone)
    ratio = statistics.median(a[0] / b[0] for a, b in zip(launches, alone, strict=True))
    cpu_ratio = statistics.median(a[1] / b[1] for a, b in zip(launches, alone, strict=True))
    cpu_med = statistics.median(c for _, c in launches)
    alone_cpu = statistics.median(c for _, c in alone)
    drawn = float(fps["fps_shown"])
    pixels_ok = fps["pixels"] == f"{FPS_PIXELS[0]}x{FPS_PIXELS[1]}"
    lines = [
        f"Measured with `{command()}` ({machine()}; load {load_start:.1f} at the start). "
        "The real app runs headless under Textual's Pilot.",
        "",
        "| measure | figure | baseline in the same run | ratio | target |",
        "|---|---|---|---|---|",
        f"| launch to the first question, warm (median of {len(launches)}) | {warm_med:.2f} s "
        f"| the same session created without the app: {alone_med:.2f} s "
        f"(run after each launch) | {ratio:.2f}x (median of the pairs) "
        f"| < {LAUNCH_TARGET} s: {_verdict(warm_med < LAUNCH_TARGET)} |",
        f"| CPU time of that launch (every thread) | {cpu_med:.2f} s "
        f"| the session alone: {alone_cpu:.2f} s | {cpu_ratio:.2f}x | |",
        f"| launch to the first question, first in the process | {first[0]:.2f} s "
        f"| | {first[0] / alone_med:.2f}x | (imports included) |",
        f"| robot view, pictures drawn per second during playback | {drawn:.1f} fps "
        f"| the requested {args.fps:g} fps | {drawn / args.fps:.2f} "
        f"| >= {FPS_TARGET:g} fps at {FPS_PIXELS[0]}x{FPS_PIXELS[1]}: "
        f"{_verdict(drawn >= FPS_TARGET and pixels_ok)} |",
        f"| pictures rendered by the playback worker per second | {fps['fps_posted']:.1f} fps "
        f"| one core rendering and converting, nothing else: {fps['capacity']:.0f} fps "
        f"| {float(fps['fps_posted']) / float(fps['capacity']):.2f} | |",
        f"| one render ({fps['pixels']} pixels, tiny renderer, worker thread) "
        f"| {fps['render_ms']:.2f} ms | | | |",
        f"| one half-block conversion (worker thread; consecutive playback pictures, the "
        f"row cache starting empty) | {fps['strips_ms']:.2f} ms | | | |",
        "",
        f"Launch: App() on a new expert session at {LAUNCH_SIZE[0]} x {LAUNCH_SIZE[1]} cells "
        'to "Is the motion correct?" in the question panel. Learning on the 4 bundled '
        "demonstrations starts in a thread when the app loads, before any screen is built, "
        "so the app's own start (Textual, the expert screen, the simulator for the robot "
        "view) runs beside it: a launch cannot be shorter than the session's creation, and "
        "the ratio is what the app adds to it. CPU time counts the work whatever the "
        "machine's load; wall time grows with the load. Frames: the demo "
        f"screen at {FPS_SIZE[0]} x {FPS_SIZE[1]} cells (its robot view is {fps['pixels']} "
        f"pixels), {fps['shown']} pictures drawn over a {fps['sim']:.1f} s real-time playback "
        "of the gold standard; each picture is rendered and converted to half-block strips "
        "in the playback worker and reaches the widget as a coalescing message, so the UI "
        "thread only swaps the strips in.",
        "",
        "Input latency during a real-time keyboard demonstration (key events posted to the app "
        "at random phases of the 10 ms control period; milliseconds):",
        "",
        "| path | samples | median ms | p95 ms | p99 ms | max ms | > 10 ms |",
        "|---|---|---|---|---|---|---|",
        _row("key event -> handled by the screen (UI dispatch)", lat["dispatch"]),
        _row("handled -> first jog with it (recorder loop)", lat["tick"]),
        _row("key event -> joint command (total)", lat["total"]),
        "",
        "The recorder's 100 Hz loop waits on a condition variable that a key press signals, "
        "so a press is jogged at once instead of waiting out the rest of the 10 ms period. "
        "The UI dispatch is what Textual adds: reading the key event and calling the screen's "
        "handler on the event loop; its tail is the loop being busy with a repaint.",
    ]
    return "\n".join(lines)


def write(text: str) -> None:
    """Replace this script's section; an older, unmarked "## TUI" section goes with it."""
    doc = PERF.read_text()
    if "<!-- bench:tui -->" not in doc:
        old = re.compile(r"^## TUI\n.*?(?=^## |\Z)", re.S | re.M)
        doc = old.sub("## TUI\n\n<!-- bench:tui -->\n<!-- /bench:tui -->\n\n", doc, count=1)
        PERF.write_text(doc)
    write_section("tui", "TUI", text)


def main() -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--presses", type=int, default=200)
    parser.add_argument("--launches", type=int, default=5)
    parser.add_argument("--fps", type=float, default=DEFAULT_FPS)
    parser.add_argument("--write", action="store_true")
    args = parser.parse_args()
    text = asyncio.run(main_async(args))
    print(text)
    if args.write:
        write(text)
        print(f"wrote the TUI section of {PERF}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
