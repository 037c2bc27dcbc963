"""The terminal app's speed: launch to first question, robot-view frame rate, input latency.

All three run the real app headless under Textual's Pilot at 160 x 48 cells:

* **launch to first question**: from constructing :class:`BaxterTutorApp` on a new expert
  session to the moment "Is the motion correct?" is on screen (learning on the bundled
  demonstrations in a thread worker included; the first run also pays the imports of the
  learning code, scikit-learn among them);
* **robot view frames per second** during a real-time playback of the gold standard: pictures
  drawn by the widget per wall second, with the render (worker thread) and the half-block
  conversion (UI thread) timed per frame;
* **input latency** during a real-time keyboard demonstration: from a key event entering
  the app to the first jog (joint command) that carries it, split into UI dispatch and the
  wait for the recorder's control loop.

    .venv/bin/python benchmarks/bench_tui.py [--presses 200] [--write]

``--write`` replaces the "TUI" section of docs/performance.md (creating it if missing).
"""

from __future__ import annotations

import argparse
import asyncio
import os
import platform
import random
import re
import statistics
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import numpy as np  # noqa: E402
from textual import events  # noqa: E402

from baxter_tutor.tui.app import BaxterTutorApp  # noqa: E402
from baxter_tutor.tui.demo import DemoScreen  # noqa: E402
from baxter_tutor.tui.expert import ExpertScreen, SessionReady  # noqa: E402
from baxter_tutor.tui.robot_view import RobotView, image_to_strips  # noqa: E402

SIZE = (160, 48)
DOC = Path(__file__).resolve().parent.parent / "docs" / "performance.md"


async def launch_to_question(root: Path, name: str) -> float:
    """Seconds from App() to the first question shown."""
    ready = asyncio.Event()

    def hook(message: object) -> None:
        if isinstance(message, SessionReady):
            ready.set()

    t0 = time.perf_counter()
    app = BaxterTutorApp(sessions_dir=root, gamepad=False, start=("expert", name))
    async with app.run_test(size=SIZE, message_hook=hook) as pilot:
        await asyncio.wait_for(ready.wait(), 120)
        screen = app.screen
        assert isinstance(screen, ExpertScreen)
        while not (screen.query_one("#chat").entries[-1:] == ["Baxter: Is the motion correct?"]):
            await pilot.pause(0)
        elapsed = time.perf_counter() - t0
        screen.cancel_motions()
    return elapsed


async def playback_fps(root: Path, fps: float) -> dict[str, float]:
    """Frames drawn per second while the gold standard plays in real time."""
    app = BaxterTutorApp(sessions_dir=root, gamepad=False, fps=fps)
    async with app.run_test(size=SIZE) as pilot:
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
        t = time.perf_counter()
        for _ in range(20):
            img = host.render(w, h)
        render_ms = (time.perf_counter() - t) / 20 * 1000
        t = time.perf_counter()
        for _ in range(20):
            image_to_strips(img)
        strips_ms = (time.perf_counter() - t) / 20 * 1000
    return {
        "wall": wall,
        "sim": stats.frames * 0.01,
        "shown": shown,
        "posted": stats.renders,
        "fps_shown": shown / stats.wall,
        "fps_posted": stats.renders / stats.wall,
        "render_ms": render_ms,
        "strips_ms": strips_ms,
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
    async with app.run_test(size=SIZE, message_hook=hook) as pilot:
        await asyncio.wait_for(ready.wait(), 120)
        screen = app.screen
        assert isinstance(screen, ExpertScreen)
        await pilot.pause(0)
        app.post_message(events.Key("n", "n"))  # "no": the robot asks for a demonstration
        while screen.recorder is None:
            await pilot.pause(0)
        rec = screen.recorder
        while rec.elapsed <= 0.0:  # the recording loop is running
            await asyncio.sleep(0.01)
        posted = []
        for k in range(presses):
            key = "8" if k % 2 == 0 else "7"  # s1 up / down, so no joint limit is reached
            posted.append(time.perf_counter())
            app.post_message(events.Key(key, key))
            await asyncio.sleep(rng.uniform(0.025, 0.06))  # random phase of the 10 ms period
        await asyncio.sleep(0.05)
        app.post_message(events.Key("enter", None))
        await app.workers.wait_for_complete()
        await pilot.pause()
    n = min(len(posted), len(rec.press_times), len(rec.command_times))
    post = np.array(posted[:n])
    handled = np.array(rec.press_times[:n])
    command = np.array(rec.command_times[:n])
    return {
        "dispatch": (handled - post) * 1000,
        "tick": (command - handled) * 1000,
        "total": (command - post) * 1000,
    }


def _row(name: str, x: np.ndarray) -> str:
    p = np.percentile(x, [50, 95, 99])
    over = float(np.mean(x > 10.0) * 100)
    return (
        f"| {name} | {len(x)} | {p[0]:.2f} | {p[1]:.2f} | {p[2]:.2f} | {x.max():.2f} |"
        f" {over:.1f} % |"
    )


async def main_async(args: argparse.Namespace) -> str:
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "sessions"
        launches = [await launch_to_question(root, f"bench-{i}") for i in range(args.launches)]
        fps = await playback_fps(root, args.fps)
        lat = await input_latency(root, args.presses)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    lines = [
        "## TUI",
        "",
        f"Measured by `benchmarks/bench_tui.py` (Python {platform.python_version()}, "
        f"{platform.machine()}, {os.cpu_count()} cores, 1-min load average {load:.1f}; "
        f"{time.strftime('%Y-%m-%d')}). The real app runs headless under Textual's Pilot at "
        f"{SIZE[0]} x {SIZE[1]} cells.",
        "",
        "| measure | figure | note |",
        "|---|---|---|",
        f"| launch to the first question (first run) | {launches[0]:.2f} s | "
        'App() to "Is the motion correct?" on screen; learning on the 4 bundled demos '
        "in a thread worker, first imports (scikit-learn) included |",
        f"| launch to the first question (median of the next {len(launches) - 1}) | "
        f"{statistics.median(launches[1:]):.2f} s | same, warm process |",
        f"| robot view, frames drawn per second during playback | {fps['fps_shown']:.1f} fps | "
        f"target {args.fps:g} fps; {fps['shown']} frames drawn over a {fps['sim']:.1f} s "
        f"real-time playback of the gold standard at {fps['pixels']} pixels |",
        f"| frames rendered by the playback worker per second | {fps['fps_posted']:.1f} fps | "
        "posted as coalescing FrameReady messages |",
        f"| one render ({fps['pixels']}, tiny renderer, worker thread) | "
        f"{fps['render_ms']:.2f} ms | |",
        f"| one half-block conversion (worker thread) | {fps['strips_ms']:.2f} ms | "
        "picture to Rich segments, equal cells merged |",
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
        "so a press is jogged at once instead of waiting out the rest of the 10 ms period "
        "(the loop then re-paces itself to the wall clock). The UI dispatch is what Textual "
        "adds: reading the key event and calling the screen's handler on the event loop; its "
        "tail is the loop being busy with a repaint. Pictures are rendered and converted to "
        "half-block strips in the worker thread; the UI thread only swaps the strips in.",
        "",
    ]
    return "\n".join(lines)


def write_section(text: str) -> None:
    doc = DOC.read_text() if DOC.exists() else "# Performance\n\n"
    pattern = re.compile(r"^## TUI\n.*?(?=^## |\Z)", re.S | re.M)
    if pattern.search(doc):
        doc = pattern.sub(text + "\n", doc)
    else:
        doc = doc.rstrip("\n") + "\n\n" + text
    DOC.write_text(doc.rstrip("\n") + "\n")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--presses", type=int, default=200)
    parser.add_argument("--launches", type=int, default=4)
    parser.add_argument("--fps", type=float, default=20.0)
    parser.add_argument("--write", action="store_true")
    args = parser.parse_args()
    text = asyncio.run(main_async(args))
    print(text)
    if args.write:
        write_section(text)
        print(f"wrote the TUI section of {DOC}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
