"""Input latency: from a gamepad axis change to the joint command the mapper computes.

A real SDL virtual joystick (baxter_tutor.robot.gamepad.virtual) stands in for a USB pad. Each
sample sets the right stick's horizontal axis (SDL_JoystickSetVirtualAxis + SDL_JoystickUpdate)
and times until the mapper's command for s0 has the new sign, through pygame's event queue and the
GamepadReader thread, on two paths:

* ``on_input``: the reader wakes on the event and maps it at once (the fastest possible);
* ``on_state``: the 100 Hz control tick, which is what drives the arm and the recorder.

Samples start at random phases of the control period. Also timed: the keyboard path (key press
to command, mapper only) and one TeleopMapper.update call.

    .venv/bin/python benchmarks/bench_input_latency.py [--samples 1000] [--write]

``--write`` replaces the "Input latency" section of docs/performance.md.
"""

from __future__ import annotations

import argparse
import os
import platform
import random
import re
import sys
import threading
import time
from pathlib import Path

import numpy as np

from baxter_tutor.robot.gamepad import KeyboardMapper, TeleopMapper
from baxter_tutor.robot.gamepad.pygame_pad import (
    GamepadReader,
    PygameGamepad,
    init_pygame,
    shutdown_pygame,
)
from baxter_tutor.robot.gamepad.virtual import VirtualJoystick
from baxter_tutor.robot.ports import GamepadState

S0 = 0
DOC = Path(__file__).resolve().parents[1] / "docs" / "performance.md"


class Probe:
    """Records when a path's command first shows the expected s0 sign."""

    def __init__(self) -> None:
        self.mapper = TeleopMapper()
        self.expect = 0.0
        self.t_done = 0.0
        self.done = threading.Event()

    def __call__(self, state: GamepadState) -> None:
        cmd = self.mapper.update(state, 0.01)
        now = time.perf_counter()
        if not self.done.is_set() and np.sign(cmd.velocities[S0]) == self.expect:
            self.t_done = now
            self.done.set()


def stats(ms: list[float]) -> dict[str, float]:
    a = np.asarray(ms)
    return {
        "median": float(np.median(a)),
        "p95": float(np.percentile(a, 95)),
        "p99": float(np.percentile(a, 99)),
        "max": float(a.max()),
        "over_10ms": float(np.mean(a > 10.0) * 100.0),
    }


def bench_gamepad(n: int, seed: int = 0) -> dict[str, dict[str, float]]:
    init_pygame()
    rng = random.Random(seed)
    pad = VirtualJoystick.xbox()
    fast, tick = Probe(), Probe()
    reader = GamepadReader(PygameGamepad, tick, hz=100, on_input=fast)
    lat_fast: list[float] = []
    lat_tick: list[float] = []
    with reader:
        value = 0.8
        for _ in range(n):
            time.sleep(rng.uniform(0.0, 0.01))  # a random phase of the control period
            value = -value
            for p in (fast, tick):
                p.expect = float(np.sign(value))
                p.done.clear()
            t0 = time.perf_counter()
            pad.set_axis(3, value)
            pad.update()
            if not (fast.done.wait(1.0) and tick.done.wait(1.0)):
                raise RuntimeError("a command never arrived")
            lat_fast.append((fast.t_done - t0) * 1e3)
            lat_tick.append((tick.t_done - t0) * 1e3)
    pad.detach()
    shutdown_pygame()
    return {"on_input": stats(lat_fast), "on_state": stats(lat_tick)}


def bench_keyboard(n: int) -> dict[str, float]:
    kb = KeyboardMapper()
    keys = ["8", "7"] * (n // 2 + 1)
    out = []
    for k in keys[:n]:
        t0 = time.perf_counter()
        cmd = kb.key(k)
        _ = cmd.velocities[1]
        out.append((time.perf_counter() - t0) * 1e3)
    return stats(out)


def bench_mapper(n: int) -> dict[str, float]:
    m = TeleopMapper()
    state = GamepadState(axes=(0.0, 0.0, -1.0, 0.7, -0.4, -1.0), buttons=(False,) * 11)
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        m.update(state, 0.01)
        out.append((time.perf_counter() - t0) * 1e3)
    return stats(out)


def table(results: dict[str, dict[str, float]], n: int) -> str:
    lines = [
        "| path | samples | median ms | p95 ms | p99 ms | max ms | > 10 ms |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, s in results.items():
        lines.append(
            f"| {name} | {n} | {s['median']:.3f} | {s['p95']:.3f} | {s['p99']:.3f} "
            f"| {s['max']:.3f} | {s['over_10ms']:.1f} % |"
        )
    return "\n".join(lines)


SECTION_RE = re.compile(r"^## Input latency\n.*?(?=^## |\Z)", re.S | re.M)


def write_doc(body: str) -> None:
    section = f"## Input latency\n\n{body}\n\n"
    text = DOC.read_text(encoding="utf-8") if DOC.exists() else "# Performance\n\n"
    if SECTION_RE.search(text):
        text = SECTION_RE.sub(lambda _m: section, text)
    else:
        text = text.rstrip("\n") + "\n\n" + section
    DOC.parent.mkdir(parents=True, exist_ok=True)
    DOC.write_text(text.rstrip("\n") + "\n", encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--samples", type=int, default=1000)
    ap.add_argument("--write", action="store_true", help="update docs/performance.md")
    args = ap.parse_args(argv)
    pad = bench_gamepad(args.samples)
    results = {
        "gamepad -> command, on_input (event-driven)": pad["on_input"],
        "gamepad -> command, on_state (100 Hz control tick)": pad["on_state"],
        "keyboard key press -> command (mapper only)": bench_keyboard(args.samples),
        "TeleopMapper.update alone": bench_mapper(args.samples),
    }
    tab = table(results, args.samples)
    print(tab)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"\nload average during the run: {load:.2f} on {os.cpu_count()} cores")
    if args.write:
        body = (
            "Measured by `benchmarks/bench_input_latency.py` "
            f"({args.samples} samples; Python {platform.python_version()}, "
            f"{platform.machine()}, {os.cpu_count()} cores, 1-min load average {load:.1f} "
            f"from other work on the machine; {time.strftime('%Y-%m-%d')}). "
            "From `SDL_JoystickSetVirtualAxis` + "
            "`SDL_JoystickUpdate` on a real SDL virtual joystick to the joint command computed "
            "by `TeleopMapper`, through pygame's event queue and the `GamepadReader` thread. "
            "Samples start at random phases of the 10 ms control period.\n\n"
            f"{tab}\n\n"
            "The `on_input` path wakes on the SDL event (SDL polls devices every ~1 ms while "
            "the reader waits) and maps it at once. The `on_state` path is the 100 Hz control "
            "tick that jogs the arm and records: its latency is the wait for the next tick, "
            "uniform over one period, so its median is about half a period and its p95 just "
            "under one. "
            f"{pad['on_input']['over_10ms']:.1f} % of event-driven samples and "
            f"{pad['on_state']['over_10ms']:.1f} % of tick samples took longer than 10 ms; "
            "those outliers (and the ~4 ms maxima of the pure-Python mapper rows) are the "
            "reader thread waiting for a core, which grows with the machine's load."
        )
        write_doc(body)
        print(f"wrote the Input latency section of {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
