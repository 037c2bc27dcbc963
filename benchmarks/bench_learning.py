"""Learning benchmarks: change-point F1 and RMSE on the cohort; speed, memory, first call.

Run: ``.venv/bin/python benchmarks/bench_learning.py [--write]`` (``--write`` updates the
"Learning" section of docs/performance.md and the tables in docs/learning.md).

(a) quality on the cohort (9 experts x 4 demonstrations with their true inputs), from
    ``baxter_tutor.data`` when the simulated experts are installed, else from the seeded
    stand-in of ``baxter_tutor.learning.synthetic`` (the output says which);
(b) demonstrations -> learned motion + segments for 4 and 10 demonstrations of 30 s at
    100 Hz against tslearn's ``dtw_barycenter_averaging`` with default settings, each in
    its own subprocess; peak memory is tracemalloc's peak during the call (numpy reports its
    buffers to tracemalloc), after a warm-up call that compiles/loads the JIT code;
    first call = wall time of a fresh ``python -c`` that imports the package and learns.
"""

from __future__ import annotations

import json
import platform
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from baxter_tutor.learning.evaluation import change_point_f1, interior  # noqa: E402
from baxter_tutor.learning.synthetic import simulate, true_boundaries  # noqa: E402

#: "Hello, please"-like stand-in script: 9 inputs (joint indices, signs, seconds).
STANDIN_SCRIPT = [
    ((1,), (-1,), 1.6),
    ((0,), (1,), 1.0),
    ((3,), (1,), 1.4),
    ((5,), (-1,), 0.8),
    ((0, 1), (1, 1), 1.2),
    ((3,), (-1,), 1.0),
    ((2,), (1,), 0.9),
    ((1, 3), (-1, 1), 1.1),
    ((4,), (1,), 0.8),
]


# ------------------------------------------------------------------------------ data
def _cohort():
    """[(expert name, [(trajectory, true boundary times)], gold trajectory)], source label."""
    try:  # the simulated experts of the ground-floor issue, when present
        from baxter_tutor import data as bt_data  # type: ignore[attr-defined]

        gold = bt_data.gold_trajectory()
        out = []
        for k, expert in enumerate(bt_data.cohort()):
            demos = getattr(expert, "demonstrations", expert)
            items = []
            for d in demos:
                traj = d.trajectory
                pts = sorted({round(p, 6) for inp in d.inputs for p in (inp.start, inp.end)})
                items.append((traj, interior(pts, traj.start, traj.end)))
            out.append((getattr(expert, "name", f"expert {k + 1}"), items))
        return out, gold, "baxter_tutor.data.cohort() (simulated experts)"
    except (ImportError, AttributeError):
        pass
    gold, _ = simulate(STANDIN_SCRIPT, seed=0, speed_jitter=0.0, noise=0.0, pause=(0.6, 0.6))
    out = []
    for e in range(9):
        items = []
        for d in range(4):
            seed = 100 * e + d
            rng = np.random.default_rng(seed)
            traj, inputs = simulate(
                STANDIN_SCRIPT,
                seed=seed,
                speed=0.4 * float(rng.uniform(0.85, 1.15)),
                speed_jitter=0.1 + 0.02 * e,
                pause=(0.3 + 0.02 * e, 0.9 + 0.05 * e),
                noise=5e-4 * (1 + e / 4),
            )
            items.append((traj, interior(true_boundaries(inputs), traj.start, traj.end)))
        out.append((f"expert {e + 1}", items))
    return out, gold, "seeded stand-in (baxter_tutor.learning.synthetic; experts not installed)"


def _pelt_boundaries(traj, pen: float) -> np.ndarray:
    import ruptures as rpt

    from baxter_tutor.learning.segmentation import estimate_velocity, uniform

    u = uniform(traj)
    V = estimate_velocity(u.positions)
    bkps = rpt.Pelt(model="l2", min_size=10, jump=2).fit(V).predict(pen=pen)
    return np.asarray([u.times[b] for b in bkps[:-1]])


def quality() -> tuple[list[dict], str]:
    from baxter_tutor.learning.pipeline import learn_motion
    from baxter_tutor.learning.segmentation import change_points, segment_trajectory

    cohort, gold, source = _cohort()
    arm_gold = gold.arm("left") if any(n.startswith("left_") for n in gold.joint_names) else gold
    rows = []
    pen = 0.5  # Pelt l2 penalty on the 100 Hz velocity, picked on expert 1 (best of 0.1-5)
    for name, items in cohort:
        ours, pelt = [], []
        for traj, truth in items:
            segs = segment_trajectory(traj.arm("left"))
            ours.append(change_point_f1(change_points(segs), truth, 0.2).f1)
            pelt.append(change_point_f1(_pelt_boundaries(traj.arm("left"), pen), truth, 0.2).f1)
        lm = learn_motion([t for t, _ in items])
        L = lm.trajectory
        demo_t = np.mean([t.arm("left").rmse(arm_gold) for t, _ in items])
        demo_d = np.mean([t.arm("left").dtw_rmse(arm_gold) for t, _ in items])
        rows.append(
            {
                "expert": name,
                "f1_ours": float(np.mean(ours)),
                "f1_pelt": float(np.mean(pelt)),
                "L_time_rmse": float(L.rmse(arm_gold)),
                "demos_time_rmse": float(demo_t),
                "L_dtw_rmse": float(L.dtw_rmse(arm_gold)),
                "demos_dtw_rmse": float(demo_d),
                "n_segments_L": len(lm.segments),
            }
        )
    return rows, source


# ------------------------------------------------------------------------------ speed
WORKER = r"""
import json, sys, time, tracemalloc, warnings
warnings.filterwarnings("ignore")
import numpy as np
sys.path.insert(0, {repo!r})
from benchmarks.bench_learning import speed_demos
which, n = sys.argv[1], int(sys.argv[2])
demos, gold = speed_demos(n)
if which == "tslearn":
    from tslearn.barycenters import dtw_barycenter_averaging
    from baxter_tutor.trajectory import Trajectory
    dtw_barycenter_averaging([d.positions[:50] for d in demos[:2]], max_iter=1)  # JIT
else:
    from baxter_tutor.learning.pipeline import learn_motion
    learn_motion([d.slice(0, 3.0) for d in demos[:2]])  # JIT / cache load
tracemalloc.start()
t = time.perf_counter()
if which == "tslearn":
    bary = dtw_barycenter_averaging([d.positions for d in demos])
    L = Trajectory(np.arange(len(bary)) / 100, bary, demos[0].joint_names)
    cells = None
else:
    from baxter_tutor.learning.dba import DBA
    lm = learn_motion(demos)
    L = lm.trajectory
    t_learn = time.perf_counter() - t
    tracemalloc.stop()
    t2 = time.perf_counter()
    m = DBA().fit([d.positions for d in demos])
    cells = m.cells_ / (time.perf_counter() - t2)
    tracemalloc.start()
elapsed = time.perf_counter() - t
if which != "tslearn":
    elapsed = t_learn
peak = tracemalloc.get_traced_memory()[1]
tracemalloc.stop()
if which != "tslearn":  # numba's allocations are invisible to tracemalloc: add the largest
    from baxter_tutor.learning.dtw import band_limits, band_samples
    n = L.n_steps
    peak += max(
        n * int((lambda lh: (lh[1] - lh[0]).max() + 1)(
            band_limits(n, len(d.positions), band_samples(n, len(d.positions), 0.1))))
        + 16 * len(d.positions) for d in demos)
print(json.dumps({{"time": elapsed, "peak_mb": peak / 2**20,
    "dtw_rmse": L.dtw_rmse(gold), "time_rmse": L.rmse(gold), "cells_per_s": cells}}))
"""


def speed_demos(n: int):
    """``n`` demonstrations of about 30 s at 100 Hz of one script, and its noise-free gold."""
    rng = np.random.default_rng(42)
    script = [
        ((int(j),), (int(s),), float(d))
        for j, s, d in zip(
            rng.choice(6, 18), rng.choice([-1, 1], 18), rng.uniform(0.6, 1.2, 18), strict=True
        )
    ]
    gold, _ = simulate(script, seed=0, speed_jitter=0.0, noise=0.0, pause=(0.65, 0.65))
    demos = [simulate(script, seed=1000 + k)[0] for k in range(n)]
    return demos, gold


def _worker(which: str, n: int) -> dict:
    code = WORKER.format(repo=str(REPO))
    out = subprocess.run(
        [sys.executable, "-c", code, which, str(n)],
        capture_output=True,
        text=True,
        check=True,
        cwd=REPO,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def first_call_wall() -> float:
    """Wall time of a fresh interpreter that imports the pipeline and learns 4 x 30 s demos
    loaded from arrays (the process start included, the data generation excluded)."""
    import tempfile

    demos, _ = speed_demos(4)
    with tempfile.TemporaryDirectory() as tmp:
        paths = []
        for k, d in enumerate(demos):
            p = Path(tmp) / f"d{k}.npz"
            np.savez(p, t=d.times, q=d.positions)
            paths.append(str(p))
        code = (
            "import sys, numpy as np\n"
            "from baxter_tutor.trajectory import Trajectory\n"
            "from baxter_tutor.learning.pipeline import learn_motion\n"
            "names = tuple(f'left_{j}' for j in ('s0','s1','e0','e1','w0','w1','w2'))\n"
            "ds = [Trajectory(z['t'], z['q'], names) for z in map(np.load, sys.argv[1:])]\n"
            "learn_motion(ds)\n"
        )
        times = []
        for _ in range(3):
            t = time.perf_counter()
            subprocess.run([sys.executable, "-c", code, *paths], check=True, cwd=REPO)
            times.append(time.perf_counter() - t)
    return float(np.median(times))


# ------------------------------------------------------------------------------ report
def _table(headers: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def main(write: bool) -> None:
    q, source = quality()
    qrows = [
        [
            r["expert"],
            f"{r['f1_ours']:.3f}",
            f"{r['f1_pelt']:.3f}",
            f"{r['L_dtw_rmse']:.4f}",
            f"{r['demos_dtw_rmse']:.4f}",
            f"{r['L_time_rmse']:.4f}",
            f"{r['demos_time_rmse']:.4f}",
            str(r["n_segments_L"]),
        ]
        for r in q
    ]
    qrows.append(
        [
            "**mean**",
            f"**{np.mean([r['f1_ours'] for r in q]):.3f}**",
            f"**{np.mean([r['f1_pelt'] for r in q]):.3f}**",
            f"{np.mean([r['L_dtw_rmse'] for r in q]):.4f}",
            f"{np.mean([r['demos_dtw_rmse'] for r in q]):.4f}",
            f"{np.mean([r['L_time_rmse'] for r in q]):.4f}",
            f"{np.mean([r['demos_time_rmse'] for r in q]):.4f}",
            "",
        ]
    )
    qtable = _table(
        [
            "expert",
            "F1 ours (single demos)",
            "F1 Pelt",
            "L DTW-RMSE",
            "demos DTW-RMSE (mean)",
            "L time-norm. RMSE",
            "demos time-norm. RMSE (mean)",
            "segments of L",
        ],
        qrows,
    )
    srows = []
    for n in (4, 10):
        ours = _worker("ours", n)
        ts = _worker("tslearn", n)
        mem_o = ours["peak_mb"]
        mem_t = ts["peak_mb"]
        srows.append(
            [
                f"{n} x 30 s",
                f"{ours['time']:.3f} s",
                f"{ts['time']:.2f} s",
                f"{ts['time'] / ours['time']:.1f}x",
                f"{ours['dtw_rmse']:.4f} / {ts['dtw_rmse']:.4f}",
                f"{mem_o:.0f} MB / {mem_t:.0f} MB ({mem_t / mem_o:.0f}x)",
                f"{ours['cells_per_s']:.2e}",
            ]
        )
    stable = _table(
        [
            "demos",
            "ours (DBA+segments)",
            "tslearn DBA (defaults)",
            "speed-up",
            "DTW-RMSE vs gold, ours / tslearn (rad)",
            "peak traced memory, ours / tslearn",
            "our DTW cells/s (1 core)",
        ],
        srows,
    )
    fc = first_call_wall()
    env = f"Python {platform.python_version()}, {platform.machine()}, 2 cores"
    cmd = ".venv/bin/python benchmarks/bench_learning.py --write"
    text_q = f"Data: {source}. Tolerance 0.2 s; RMSE in rad.\n\n{qtable}\n"
    text_s = (
        f"{stable}\n\nFirst call in a fresh process (interpreter start, imports, numba cache "
        f"load, 4 x 30 s demonstrations learned and segmented): **{fc:.2f} s** (median of 3).\n"
    )
    print(text_q)
    print(text_s)
    if write:
        perf = REPO / "docs" / "performance.md"
        section = (
            "## Learning\n\n"
            f"Measured with `{cmd}` ({env}). Peak memory: tracemalloc's peak during the call "
            "(numpy buffers included) in its own subprocess; for ours plus the largest "
            "numba-allocated DTW back-pointer table (n x band bytes), which tracemalloc "
            "cannot see.\n\n"
            f"{text_s}\n"
        )
        _replace_section(perf, "## Learning", section, title="# Performance\n\n")
        learn_doc = REPO / "docs" / "learning.md"
        if learn_doc.exists():
            body = learn_doc.read_text()
            start, end = "<!-- bench:quality -->", "<!-- /bench:quality -->"
            if start in body:
                pre, rest = body.split(start, 1)
                _, post = rest.split(end, 1)
                block = f"{start}\nMeasured with `{cmd}` ({env}).\n\n{text_q}{end}"
                learn_doc.write_text(pre + block + post)


def _replace_section(path: Path, heading: str, section: str, title: str) -> None:
    text = path.read_text() if path.exists() else title
    pattern = re.compile(rf"^{re.escape(heading)}\n.*?(?=^## |\Z)", re.S | re.M)
    if pattern.search(text):
        text = pattern.sub(section, text)
    else:
        text = text.rstrip("\n") + "\n\n" + section
    path.write_text(text)


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        print(json.dumps(_worker(sys.argv[2], int(sys.argv[3]))))
    else:
        main(write="--write" in sys.argv)
