"""How learning scales: time against demonstration length and count, ours beside tslearn.

Run: ``.venv/bin/python benchmarks/bench_scaling.py [--repeats 3] [--write]`` (``--write``
replaces the ``bench:scaling`` section of docs/performance.md and draws
``docs/img/scaling.png``).

Demonstrations come from the second generator (``baxter_tutor.study.joystick_gen``, written
from another spec): a random joystick task of about one input per 1.2 s, performed by one
expert (skill 0.6), the left arm's 7 joints at 100 Hz. Two sweeps:

- length: 4 demonstrations of 10, 20, 30, 60, 90 and 120 s;
- count: 2, 4, 6, 10, 15 and 20 demonstrations of 30 s.

*Ours* is ``learn_motion`` (averaging, segmentation and projection; warm, after ``dba.warm_up()``,
median of ``--repeats``). *tslearn* is ``dtw_barycenter_averaging`` with its defaults on the
positions (its JIT compiled beforehand), one run per point, each in its own process so its memory is
returned; a point is skipped when tslearn's dense warping matrices (2 N T^2 doubles) would pass
``--tslearn-gb`` or when it ran longer than ``--tslearn-timeout`` seconds.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._report import (  # noqa: E402
    REPO,
    arguments,
    machine,
    measured,
    write_section,
)

PY = sys.executable
IMG = REPO / "docs" / "img" / "scaling.png"
LENGTHS = (10, 20, 30, 60, 90, 120)
COUNTS = (2, 4, 6, 10, 15, 20)
SKILL, SEED, TASK_SEED = 0.6, 11, 5


def demos(n: int, seconds: float):
    """``n`` demonstrations of a random task of about ``seconds`` s, cut to at most that."""
    from baxter_tutor.learning.segmentation import uniform
    from baxter_tutor.robot.joints import joint_names
    from baxter_tutor.robot.trajectory import Trajectory
    from baxter_tutor.study import joystick_gen as jg

    motion = jg.random_motion(TASK_SEED, n_inputs=max(3, round(seconds / 1.2)))
    out = []
    for d in jg.simulate(motion, skill=SKILL, seed=SEED, n_demos=n):
        t = Trajectory(d.times - d.times[0], d.positions, tuple(joint_names("left")))
        if t.duration > seconds:
            t = t.slice(0.0, seconds)
        out.append(uniform(t))
    return out


TSLEARN = r"""
import json, sys, time, warnings
warnings.filterwarnings("ignore")
sys.path.insert(0, {repo!r})
from benchmarks.bench_scaling import demos
from tslearn.barycenters import dtw_barycenter_averaging
n, seconds = int(sys.argv[1]), float(sys.argv[2])
X = [d.positions for d in demos(n, seconds)]
dtw_barycenter_averaging([x[:50] for x in X[:2]], max_iter=1)  # JIT
t = time.perf_counter()
dtw_barycenter_averaging(X)
print(json.dumps({{"time": time.perf_counter() - t}}))
"""


def tslearn_time(n: int, seconds: float, timeout: float, max_gb: float) -> float | str:
    need_gb = 2 * n * (seconds * 100) ** 2 * 8 / 1e9
    if need_gb > max_gb:
        return f"not run ({need_gb:.1f} GB)"
    try:
        out = subprocess.run(
            [PY, "-c", TSLEARN.format(repo=str(REPO)), str(n), str(seconds)],
            capture_output=True,
            text=True,
            check=True,
            cwd=REPO,
            timeout=timeout,
        ).stdout
    except subprocess.TimeoutExpired:
        return f"> {timeout:.0f} s"
    return float(json.loads(out.strip().splitlines()[-1])["time"])


def ours_time(n: int, seconds: float, repeats: int) -> tuple[float, float]:
    from baxter_tutor.learning.dba import warm_up
    from baxter_tutor.learning.pipeline import learn_motion

    warm_up()  # the compiled kernels, as in a process that learns more than once
    X = demos(n, seconds)
    learn_motion(X)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        learn_motion(X)
        times.append(time.perf_counter() - t)
    return statistics.median(times), statistics.mean(d.duration for d in X)


def slopes(rows: list[dict]) -> str:
    """The measured growth: the log-log slope of time against length and against count."""
    import numpy as np

    out = []
    for sweep, what in (("length", "length T"), ("count", "count N")):
        parts = []
        for who in ("ours", "tslearn"):
            pts = [(r["x"], r[who]) for r in rows if r["sweep"] == sweep]
            pts = [(x, y) for x, y in pts if isinstance(y, float)]
            if len(pts) >= 2:
                k = np.polyfit(np.log([p[0] for p in pts]), np.log([p[1] for p in pts]), 1)[0]
                parts.append(f"{who} ~ {what}^{k:.2f} (over {len(pts)} points)")
        out.append("; ".join(parts))
    return "Growth, the slope of log time against log size: " + "; ".join(out) + "."


def plot(rows: list[dict]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(8, 3.2), dpi=80)
    for ax, sweep, xlabel in (
        (axes[0], "length", "demonstration length (s), 4 demonstrations"),
        (axes[1], "count", "number of demonstrations, 30 s each"),
    ):
        rs = [r for r in rows if r["sweep"] == sweep]
        x = [r["x"] for r in rs]
        ax.plot(x, [r["ours"] for r in rs], "o-", label="ours (learn + segment + project)")
        tx = [r["x"] for r in rs if isinstance(r["tslearn"], float)]
        ty = [r["tslearn"] for r in rs if isinstance(r["tslearn"], float)]
        ax.plot(tx, ty, "s--", label="tslearn DBA (defaults)")
        ax.set_yscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("seconds (log)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    IMG.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(IMG)


def main() -> None:
    ap = arguments(__doc__, 3)
    ap.add_argument("--tslearn-timeout", type=float, default=180.0)
    ap.add_argument("--tslearn-gb", type=float, default=3.0)
    args = ap.parse_args()
    at_start = machine()
    points = [("length", 4, s, s) for s in LENGTHS] + [("count", n, 30, n) for n in COUNTS]
    rows = []
    for sweep, n, seconds, x in points:
        ours, mean_len = ours_time(n, seconds, args.repeats)
        ts = tslearn_time(n, seconds, args.tslearn_timeout, args.tslearn_gb)
        rows.append({"sweep": sweep, "x": x, "n": n, "len": mean_len, "ours": ours, "tslearn": ts})
        print(json.dumps(rows[-1]), flush=True)

    def fmt(v: float | str) -> str:
        return f"{v:.3f}" if isinstance(v, float) else v

    lines = [
        "| sweep | demos | mean length s | ours s | tslearn s | tslearn / ours |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        ratio = f"{r['tslearn'] / r['ours']:.0f}x" if isinstance(r["tslearn"], float) else ""
        lines.append(
            f"| {r['sweep']} | {r['n']} | {r['len']:.1f} | {fmt(r['ours'])} | "
            f"{fmt(r['tslearn'])} | {ratio} |"
        )
    text = (
        f"{measured(at_start)} "
        f"Ours: median of {args.repeats} warm runs (after `dba.warm_up()`); tslearn: one run "
        "per point.\n\n"
        "![time against demonstration length and count, ours and tslearn](img/scaling.png)\n\n"
        + "\n".join(lines)
        + "\n\n"
        + slopes(rows)
        + "\n"
    )
    print(text)
    if args.write:
        plot(rows)
        write_section("scaling", "Scaling with length and count", text)


if __name__ == "__main__":
    main()
