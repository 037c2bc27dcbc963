"""Learning benchmarks on the simulated experts: change-point F1, RMSE, speed, memory, first call.

Run: ``.venv/bin/python benchmarks/bench_learning.py [--write] [--speed-only]`` (``--write``
updates the ``bench:learning`` section of docs/performance.md and, unless ``--speed-only``,
the quality tables in docs/learning.md).

(a) quality on the cohort (``baxter_tutor.study.experts.cohort()``: 9 experts x 4 demonstrations of
    the gold standard, with their true inputs): change-point F1 on single demonstrations
    against ``experts.true_boundaries`` (tolerance 0.2 s), ours and ruptures' Pelt; the
    learned motion L of each expert: its segments, the F1 of its boundaries against the gold
    script's input boundaries mapped onto L by DTW (``evaluation.map_boundaries``), and both
    RMSE definitions against the gold next to the mean of that expert's raw demonstrations;
    eta sensitivity (the cohort F1 with eta scaled by 0.01 ... 100);
(b) demonstrations -> L + segments (``learn_motion``: averaging, segmentation, projection) for 4 x
    30 s and 10 x 30 s simulated demonstrations of the gold standard and 10 x 60 s of a random task
    of the second generator, against tslearn's ``dtw_barycenter_averaging`` with default settings,
    each in its own subprocess, RMSE against the gold in the same run, ours the median of 9 warm
    calls (after ``dba.warm_up()``; once also without it); the targets of issue 16 (4 x 30 s in at
    most 50 ms and at least 300x tslearn, 10 x 60 s in at most 200 ms); peak memory = the peak
    resident size during the call above the resident size before it (Linux ``VmHWM``, reset through
    ``/proc/self/clear_refs`` just before the call), so C allocations (dtaidistance's DTW table)
    count as well as numpy's; the cells/s of one exact banded DTW as the reference;
(c) first call in a fresh process (``learn`` of the 4 bundled CSVs: interpreter, imports,
    reading, learning, segmentation; nothing is JIT-compiled), target under 1 s; and what
    ``dba.warm_up()`` (loading the compiled kernels) costs in a fresh process.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from baxter_tutor.learning.metrics import dtw_rmse

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))
PY = sys.executable
TOL = 0.2


# ------------------------------------------------------------------------------ quality
def velocity(traj):
    from baxter_tutor.learning.segmentation import estimate_velocity, uniform

    u = uniform(traj)
    return u, estimate_velocity(u.positions)


PENALTIES = tuple(float(p) for p in np.geomspace(1e-3, 1e2, 26))


def pelt_boundaries(traj, pen: float) -> np.ndarray:
    import ruptures as rpt

    u, V = velocity(traj)
    bkps = rpt.Pelt(model="l2", min_size=20, jump=2).fit(V).predict(pen=pen)
    return np.asarray([u.times[b] for b in bkps[:-1]])


def pelt_penalty() -> float:
    """Pelt's penalty by the same rule as eta: calibrated on the shipped labelled file only.

    The best change-point F1 (tolerance 0.2 s) on ``learning/data/labelled.csv``, whose true
    boundaries are the rows where a label changes, over 26 log-spaced penalties 1e-3..1e2;
    the geometric middle of the best ones. Nothing of the cohort is used.
    """
    from baxter_tutor.learning.calibration import LABELLED_FILE, read_labelled
    from baxter_tutor.learning.evaluation import change_point_f1

    lt = read_labelled(LABELLED_FILE)
    lab = lt.labels
    change = np.flatnonzero(np.any(lab[1:] != lab[:-1], axis=1)) + 1
    truth = lt.trajectory.times[change]
    scores = [change_point_f1(pelt_boundaries(lt.trajectory, p), truth, TOL).f1 for p in PENALTIES]
    best = np.flatnonzero(np.isclose(scores, max(scores)))
    return float(np.sqrt(PENALTIES[best[0]] * PENALTIES[best[-1]]))


def gold_boundary_indices():
    from baxter_tutor.data import gold_spans

    spans = gold_spans()
    starts = [int(round(s.start * 100)) for s in spans]
    ends = [int(round(s.end * 100)) for s in spans]
    return starts, ends


def quality() -> dict:
    from baxter_tutor.data import gold_trajectory
    from baxter_tutor.learning.evaluation import change_point_f1, interior, map_boundaries
    from baxter_tutor.learning.pipeline import learn_motion
    from baxter_tutor.learning.primitives import DEFAULT_ETA, ActionPrimitives
    from baxter_tutor.learning.segmentation import change_points, segment_trajectory
    from baxter_tutor.study.experts import cohort, true_boundaries

    experts = cohort()
    gold = gold_trajectory().arm("left")
    g_starts, g_ends = gold_boundary_indices()
    rows = []
    pen = pelt_penalty()
    scales = (0.01, 0.1, 1.0, 10.0, 100.0)
    sens = {s: [] for s in scales}
    for rec in experts:
        ours, pelt = [], []
        for d in rec.demos:
            tr = d.trajectory.arm("left")
            truth = interior(true_boundaries(d), tr.start, tr.end)
            ours.append(change_point_f1(change_points(segment_trajectory(tr)), truth, TOL).f1)
            pelt.append(change_point_f1(pelt_boundaries(tr, pen), truth, TOL).f1)
            for s in scales:
                prim = ActionPrimitives(eta=DEFAULT_ETA * s)
                cps = change_points(segment_trajectory(tr, primitives=prim))
                sens[s].append(change_point_f1(cps, truth, TOL).f1)
        demos = [d.trajectory for d in rec.demos]
        lm = learn_motion(demos)
        L = lm.trajectory
        mapped = map_boundaries(gold.positions, L.positions, g_starts, g_ends)
        f1_L = change_point_f1(change_points(lm.segments), interior(mapped, L.start, L.end), TOL)
        still = [
            abs(dd)
            for s in lm.segments
            for c, dd in zip(s.classes, s.displacement, strict=True)
            if c == 2
        ]
        rows.append(
            {
                "expert": rec.expert_id,
                "skill": rec.skill,
                "f1_ours_mean": float(np.mean(ours)),
                "f1_ours_min": float(np.min(ours)),
                "f1_pelt_mean": float(np.mean(pelt)),
                "f1_pelt_min": float(np.min(pelt)),
                "n_true_inputs": [len(d.inputs) for d in rec.demos],
                "L_segments": len(lm.segments),
                "L_moving_segments": sum(1 for s in lm.segments if s.moving),
                "L_f1": f1_L.f1,
                "L_unique_classes": len({s.classes for s in lm.segments}),
                "L_max_still_displacement": float(max(still) if still else 0.0),
                "L_dtw_rmse": float(dtw_rmse(L, gold)),
                "demos_dtw_rmse": float(np.mean([dtw_rmse(t.arm("left"), gold) for t in demos])),
                "L_time_rmse": float(L.rmse(gold)),
                "demos_time_rmse": float(np.mean([t.arm("left").rmse(gold) for t in demos])),
            }
        )
    sensitivity = {s: float(np.mean(v)) for s, v in sens.items()}
    return {"rows": rows, "sensitivity": sensitivity, "eta": DEFAULT_ETA, "pelt_penalty": pen}


# ------------------------------------------------------------------------------ speed
#: Skill and seed of the simulated expert of the speed benchmark (demonstrations of ~30 s).
SPEED_SKILL, SPEED_SEED = 0.4, 31
#: The speed cases: name -> (number of demonstrations, where they come from).
DATASETS = {"4x30": (4, "gold"), "10x30": (10, "gold"), "10x60": (10, "joystick")}
#: Targets (s) of issue 16 for learn + segment + project, warm.
TARGETS = {"4x30": 0.050, "10x60": 0.200}
TSLEARN_RATIO = 300


def _threads() -> tuple[int, int]:
    from baxter_tutor.learning import dba

    return dba._WORKERS, dba._PARALLEL_CELLS


WORKERS, PARALLEL_CELLS = _threads()
#: Warm calls of ours per case (the median is reported).
REPEATS = 9


def speed_demos(n: int, source: str = "gold"):
    """``n`` demonstrations and their gold. ``"gold"``: the gold standard by one slow simulated
    expert (about 30 s at 100 Hz each, the left arm's 7 joints); ``"joystick"``: a 60 s random
    task of the second generator (``benchmarks/bench_scaling.py``) and its intended motion."""
    from baxter_tutor.data import gold_trajectory, load_gold_script
    from baxter_tutor.learning.segmentation import uniform
    from baxter_tutor.study.experts import simulate_expert

    if source == "joystick":
        from baxter_tutor.robot.joints import joint_names
        from baxter_tutor.robot.trajectory import Trajectory
        from baxter_tutor.study import joystick_gen as jg
        from benchmarks.bench_scaling import TASK_SEED, demos

        g = jg.gold(jg.random_motion(TASK_SEED, n_inputs=50))
        gold = Trajectory(g.times - g.times[0], g.positions, tuple(joint_names("left")))
        return demos(n, 60.0), gold
    demos_ = simulate_expert(load_gold_script(), n_demos=n, skill=SPEED_SKILL, seed=SPEED_SEED)
    return [uniform(d.trajectory.relative()) for d in demos_], gold_trajectory().arm("left")


WORKER = r"""
import json, statistics, sys, time, warnings
warnings.filterwarnings("ignore")
import numpy as np
sys.path.insert(0, {repo!r})
from benchmarks.bench_learning import DATASETS, speed_demos
from baxter_tutor.robot.trajectory import Trajectory
from baxter_tutor.learning.metrics import dtw_rmse


def status_kb(key):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key):
                return int(line.split()[1])


which, case, repeats = sys.argv[1], sys.argv[2], int(sys.argv[3])
n, source = DATASETS[case]
demos, gold = speed_demos(n, source)
init = None
if which.startswith("tslearn"):
    from tslearn.barycenters import dtw_barycenter_averaging
    dtw_barycenter_averaging([d.positions[:50] for d in demos[:2]], max_iter=1)  # JIT
    if which == "tslearn_medoid":  # tslearn from the start our DBA uses (same length)
        from baxter_tutor.learning.pipeline import learn_motion
        init = demos[learn_motion(demos).medoid].positions
    run = lambda: dtw_barycenter_averaging([d.positions for d in demos], init_barycenter=init)
else:
    from baxter_tutor.learning.pipeline import learn_motion
    from baxter_tutor.learning.dba import DBA, warm_up
    if which != "ours_cold":  # the compiled kernels, as a process that learns again has them
        warm_up()
    kw = dict(velocity_weight=0.0 if which == "ours_positions" else 3.0,
              project=which in ("ours", "ours_cold"))
    run = lambda: learn_motion(demos, **kw)
    run()  # imports, first-use costs
with open("/proc/self/clear_refs", "w") as f:
    f.write("5")  # reset the peak resident size to the current one
rss0 = status_kb("VmRSS")
t = time.perf_counter()
out = run()
times = [time.perf_counter() - t]
peak = (status_kb("VmHWM") - rss0) * 1024
for _ in range(repeats - 1):
    t = time.perf_counter()
    run()
    times.append(time.perf_counter() - t)
if which.startswith("tslearn"):
    L = Trajectory(np.arange(len(out)) / 100, out, demos[0].joint_names)
    segs = None
else:
    L = out.trajectory
    segs = len(out.segments)
cells = dba_time = None
if which == "ours":  # the averaging alone: its time and DTW throughput
    from baxter_tutor.learning.segmentation import estimate_velocity
    X = [np.hstack([d.positions, 3.0 * estimate_velocity(d.positions)]) for d in demos]
    dba_times = []
    for _ in range(repeats):
        t2 = time.perf_counter()
        model = DBA().fit(X, distance_dims=X[0].shape[1] // 2)
        dba_times.append(time.perf_counter() - t2)
    dba_time = statistics.median(dba_times)
    cells = model.cells_ / dba_time
print(json.dumps({{"time": statistics.median(times), "times": times, "peak_mb": peak / 2**20,
    "dtw_rmse": dtw_rmse(L, gold), "time_rmse": L.rmse(gold), "cells_per_s": cells,
    "dba_time": dba_time,
    "segments": segs, "durations": [round(d.duration, 1) for d in demos]}}))
"""


def _worker(which: str, case: str, repeats: int = 1) -> dict:
    out = subprocess.run(
        [PY, "-c", WORKER.format(repo=str(REPO)), which, case, str(repeats)],
        capture_output=True,
        text=True,
        check=True,
        cwd=REPO,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def dtw_reference(repeats: int = 5) -> dict[int, float]:
    """Cells per second of one exact banded DTW (dtaidistance's C, 3000 x 3000, 10 % band) on
    1, 6 and 14 columns: the reference for the averaging's own throughput."""
    from baxter_tutor.learning.dtw import band_cells, dtw_path

    rng = np.random.default_rng(0)
    out = {}
    for d in (1, 6, 14):
        a = np.cumsum(rng.normal(size=(3000, d)), axis=0)
        b = np.cumsum(rng.normal(size=(3000, d)), axis=0)
        best = min(_timed(lambda a=a, b=b: dtw_path(a, b, 0.1)) for _ in range(repeats))
        out[d] = band_cells(3000, 3000, 0.1) / best
    return out


WARM_UP = (
    "import time\n"
    "t = time.perf_counter()\n"
    "from baxter_tutor.learning.dba import warm_up\n"
    "warm_up()\n"
    "print(time.perf_counter() - t)\n"
)


def warm_up_cost(runs: int = 3) -> list[float]:
    """Seconds ``dba.warm_up()`` takes in fresh interpreters (the kernels compiled and
    cached by an earlier run, as after the first run on a machine)."""
    from benchmarks._report import fresh_env

    out = []
    for _ in range(runs + 1):
        res = subprocess.run(
            [PY, "-c", WARM_UP],
            capture_output=True,
            text=True,
            check=True,
            cwd=REPO,
            env=fresh_env(),
        )
        out.append(float(res.stdout.strip().splitlines()[-1]))
    return out[1:]  # the first may compile, after an edit


def _timed(fn) -> float:
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


FIRST_CALL = (
    "import sys\n"
    "from baxter_tutor.robot.sdk_csv import read_sdk_csv\n"
    "from baxter_tutor.learning.pipeline import learn_motion\n"
    "learn_motion([read_sdk_csv(p) for p in sys.argv[1:]])\n"
)


def first_call(runs: int = 5) -> list[float]:
    """Wall times of fresh interpreters that read the 4 bundled demos and learn them (byte
    code cached, as an installed package has it: run once first)."""
    from baxter_tutor.data import default_demo_paths
    from benchmarks._report import fresh_env

    paths = [str(p) for p in default_demo_paths()]
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        subprocess.run([PY, "-c", FIRST_CALL, *paths], check=True, cwd=REPO, env=fresh_env())
        times.append(time.perf_counter() - t)
    return times


# ------------------------------------------------------------------------------ report
def _table(headers: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def quality_text(q: dict) -> str:
    rows = q["rows"]
    f1rows = [
        [
            r["expert"],
            f"{r['skill']:.2f}",
            "/".join(str(k) for k in r["n_true_inputs"]),
            f"{r['f1_ours_mean']:.3f} ({r['f1_ours_min']:.3f})",
            f"{r['f1_pelt_mean']:.3f} ({r['f1_pelt_min']:.3f})",
            f"{r['L_segments']} ({r['L_moving_segments']} moving)",
            f"{r['L_f1']:.3f}",
            f"{r['L_max_still_displacement']:.3f}",
        ]
        for r in rows
    ]
    mean = lambda k: float(np.mean([r[k] for r in rows]))  # noqa: E731
    f1rows.append(
        [
            "**cohort**",
            "",
            "",
            f"**{mean('f1_ours_mean'):.3f}** ({min(r['f1_ours_min'] for r in rows):.3f})",
            f"**{mean('f1_pelt_mean'):.3f}** ({min(r['f1_pelt_min'] for r in rows):.3f})",
            f"{mean('L_segments'):.1f} ({mean('L_moving_segments'):.1f})",
            f"**{mean('L_f1'):.3f}**",
            f"{max(r['L_max_still_displacement'] for r in rows):.3f}",
        ]
    )
    t1 = _table(
        [
            "expert",
            "skill",
            "true inputs per demo",
            "F1 ours, single demos: mean (min)",
            "F1 Pelt: mean (min)",
            "segments of L",
            "F1 of L vs gold (mapped)",
            "largest still-joint displacement in L's segments (rad)",
        ],
        f1rows,
    )
    rrows = [
        [
            r["expert"],
            f"{r['L_dtw_rmse']:.4f}",
            f"{r['demos_dtw_rmse']:.4f}",
            f"{r['L_time_rmse']:.4f}",
            f"{r['demos_time_rmse']:.4f}",
        ]
        for r in rows
    ]
    rrows.append(
        [
            "**mean**",
            f"{mean('L_dtw_rmse'):.4f}",
            f"{mean('demos_dtw_rmse'):.4f}",
            f"{mean('L_time_rmse'):.4f}",
            f"{mean('demos_time_rmse'):.4f}",
        ]
    )
    t2 = _table(
        [
            "expert",
            "L DTW-RMSE",
            "demos DTW-RMSE (mean)",
            "L time-norm. RMSE",
            "demos time-norm. RMSE (mean)",
        ],
        rrows,
    )
    sens = " · ".join(f"x{s:g}: {v:.3f}" for s, v in q["sensitivity"].items())
    return (
        f"eta = {q['eta']:.4g} (1/(rad/s)). Tolerance {TOL} s; F1 of single demonstrations "
        "against `experts.true_boundaries`; the cohort figure is the mean over the 36 "
        'demonstrations (the target), the bracket the worst one. Pelt: `model="l2"` on the '
        "same 7-D velocity, `min_size=20` (our 0.2 s minimum segment), `jump=2`, penalty "
        f"{q['pelt_penalty']:.3g} calibrated like eta on the shipped labelled file only (best "
        "F1 against its label changes over 26 log-spaced values 1e-3..1e2).\n\n"
        f"{t1}\n\nRMSE (rad) against the gold standard over the left arm's 7 joints:\n\n{t2}\n\n"
        f"eta sensitivity, cohort mean F1 on single demonstrations with eta scaled: {sens}.\n"
    )


def speed_text(sp: dict, fc: dict, ref: dict[int, float]) -> str:
    srows = []
    verdicts = []
    for case in DATASETS:
        t = sp[case].get("tslearn")
        for key, name in (
            ("ours", "ours (default)"),
            ("ours_cold", "ours (default), before `dba.warm_up()`"),
            ("ours_average", "ours, DBA average (no projection)"),
            ("ours_positions", "ours, positions-only DBA average"),
        ):
            o = sp[case].get(key)
            if o is None:
                continue
            tt = f"{t['time']:.2f} s" if t else "not run"
            srows.append(
                [
                    f"{len(o['durations'])} x {np.mean(o['durations']):.0f} s",
                    name,
                    f"{o['time'] * 1e3:.1f} ms",
                    tt,
                    f"{t['time'] / o['time']:.0f}x" if t else "",
                    f"{o['dtw_rmse']:.4f} / {t['dtw_rmse']:.4f}" if t else f"{o['dtw_rmse']:.4f}",
                    f"{o['time_rmse']:.4f} / {t['time_rmse']:.4f}"
                    if t
                    else f"{o['time_rmse']:.4f}",
                    f"{o['peak_mb']:.0f} MB / {t['peak_mb']:.0f} MB"
                    if t
                    else f"{o['peak_mb']:.0f} MB",
                    f"{o['segments']}",
                    f"{o['cells_per_s']:.2e}" if key == "ours" else "",
                ]
            )
        o = sp[case]["ours"]
        if case in TARGETS:
            ok = o["time"] <= TARGETS[case]
            v = (
                f"{case.replace('x', ' x ')} s: {o['time'] * 1e3:.1f} ms against at most "
                f"{TARGETS[case] * 1e3:.0f} ms ({'meets' if ok else 'misses'})"
            )
            if t:
                r = t["time"] / o["time"]
                v += (
                    f", {r:.0f}x tslearn's DBA in the same run (target at least "
                    f"{TSLEARN_RATIO}x: {'meets' if r >= TSLEARN_RATIO else 'misses'})"
                )
            verdicts.append(v)
    table = _table(
        [
            "demos",
            "ours",
            "ours: `learn_motion`, median warm",
            "tslearn DBA (defaults)",
            "speed-up",
            "DTW-RMSE vs gold, ours / tslearn (rad)",
            "time-norm. RMSE, ours / tslearn (rad)",
            "peak memory, ours / tslearn",
            "segments of L",
            "our DTW cells/s (14 columns)",
        ],
        srows,
    )
    split = "; ".join(
        f"{c.replace('x', ' x ')} s: averaging (DBA alone) "
        f"{sp[c]['ours']['dba_time'] * 1e3:.1f} ms, segmentation "
        f"{max(sp[c]['ours_average']['time'] - sp[c]['ours']['dba_time'], 0) * 1e3:.1f} ms, "
        f"projection {max(sp[c]['ours']['time'] - sp[c]['ours_average']['time'], 0) * 1e3:.1f} ms"
        + (
            f"; tslearn's DBA / our averaging alone "
            f"{sp[c]['tslearn']['time'] / sp[c]['ours']['dba_time']:.0f}x"
            if "tslearn" in sp[c]
            else ""
        )
        for c in DATASETS
    )
    fmt = lambda v: ", ".join(f"{x:.2f}" for x in v)  # noqa: E731
    med = "; ".join(
        f"{len(sp[c]['ours']['durations'])} demonstrations: DTW-RMSE "
        f"{sp[c]['tslearn_medoid']['dtw_rmse']:.4f} (ours {sp[c]['ours']['dtw_rmse']:.4f}), "
        f"time-normalised {sp[c]['tslearn_medoid']['time_rmse']:.4f} (ours "
        f"{sp[c]['ours']['time_rmse']:.4f}), {sp[c]['tslearn_medoid']['time']:.1f} s"
        for c in DATASETS
        if "tslearn_medoid" in sp[c]
    )
    first = float(np.median(fc["first"]))
    return (
        f"{table}\n\nTargets: " + "; ".join(verdicts) + ".\n\n"
        "Where the time goes (medians; segmentation = the DBA average's run minus the "
        f"averaging alone, projection = the default minus the DBA average's run): {split}.\n\n"
        f"tslearn started from the medoid demonstration, the start the issue "
        f"prescribes and ours uses (L then has the medoid's length, as ours): {med}. "
        "tslearn is not run on 10 x 60 s: its dense warping matrices would take "
        f"{2 * 10 * 6000**2 * 8 / 1e9:.1f} GB.\n\n"
        f"Data: 4 x 30 s and 10 x 30 s are a simulated expert (skill {SPEED_SKILL}, seed "
        f"{SPEED_SEED}) demonstrating the gold standard, RMSE against the gold; 10 x 60 s is a "
        "random 60 s task of the second generator (`study/joystick_gen.py`), RMSE against its "
        f"intended motion. All methods in the same run; ours is the median of {REPEATS} warm calls "
        "(the machine is shared: a median over more calls is steadier), "
        "tslearn one call. *ours (default)* aligns on positions and velocities "
        "(`velocity_weight=3`) and projects the average onto its primitives "
        '(docs/learning.md, "Projection onto the primitives"); *DBA average* is the same '
        "without the projection (`project=False`), *positions-only DBA average* also without "
        'the velocity term (`velocity_weight=0`; docs/learning.md, "Why velocities in the '
        'DTW"). Peak memory: the peak resident size during the first timed call above the '
        "resident size before it (Linux VmHWM), so the C code's DTW tables count. Cells/s: "
        "DTW cells of the averaging alone per second, overheads included; each cell is a "
        "14-column (7 positions, 7 weighted velocities) squared distance. Once the kernels are "
        f"loaded, alignments of {PARALLEL_CELLS:,} cells or more run on {WORKERS} threads "
        "(`dba._in_order`: the exact first iteration, the alignments at the input rate, the "
        "medoid's pairs of long demonstrations), so these rows and their ratios are ours on "
        f"{WORKERS} cores against tslearn on one. Reference, one "
        "exact DTW of 3000 x 3000 samples in a 10 % band in the same run (dtaidistance's C): "
        + ", ".join(f"{ref[d]:.2e} cells/s on {d} column{'s' * (d > 1)}" for d in sorted(ref))
        + ".\n\n"
        "First call in a fresh process (`learn_motion` of the 4 bundled SDK CSVs: interpreter "
        "start, imports, reading, learning, segmentation and projection; byte code cached as "
        "an installed package has it), wall seconds: "
        f"**{first:.2f} s** median of {len(fc['first'])} ({fmt(fc['first'])}); target under "
        f"1 s: {'meets' if first < 1.0 else 'misses'}. What imports cost in it, and what "
        'scikit-learn\'s BaseEstimator would add: "First call: imports and BaseEstimator" '
        "(`benchmarks/bench_imports.py`). That first call runs on dtaidistance's C and "
        "numpy; the compiled kernels of the averaging (`learning/_dtw_jit.py`, numba, cached "
        "on disk), the same paths and barycenters bit for bit, take "
        f"**{float(np.median(fc['warm_up'])):.2f} s** to load in a fresh process "
        f"(`dba.warm_up()`: importing numba and the scipy.linalg it loads, then the cached "
        f"machine code; median of {len(fc['warm_up'])}: {fmt(fc['warm_up'])}), which a "
        "process that learns more than once pays once, in a worker thread; *ours (default)* "
        "and the other rows are measured after it, *before `dba.warm_up()`* without it.\n"
    )


def main(write: bool, skip_quality: bool) -> None:
    from benchmarks._report import command, machine, write_section

    env = f"{machine()} at the start"
    if not skip_quality:
        q = quality()
        qt = quality_text(q)
        print(qt)
    sp: dict[str, dict] = {}
    for case in DATASETS:
        whichs = ["ours", "ours_cold", "ours_average", "ours_positions"]
        if case != "10x60":
            whichs += ["tslearn", "tslearn_medoid"]
        sp[case] = {}
        for w in whichs:
            sp[case][w] = _worker(w, case, REPEATS if w.startswith("ours") else 1)
            print(case, w, json.dumps(sp[case][w]), flush=True)
    ref = dtw_reference()
    first_call(runs=1)  # the byte-code cache after an edit, as an installed package has it
    fc = {"first": first_call(), "warm_up": warm_up_cost()}
    st = speed_text(sp, fc, ref)
    print(st)
    print(json.dumps({"speed": sp, "first_call": fc, "dtw_reference": ref}, default=str))
    cmd = command()
    if write:
        write_section(
            "learning",
            "Learning",
            f"Measured with `{cmd}` ({env}; {machine()} at the end).\n\n{st}",
        )
        if not skip_quality:
            learn_doc = REPO / "docs" / "learning.md"
            body = learn_doc.read_text()
            start, end = "<!-- bench:quality -->", "<!-- /bench:quality -->"
            if start in body:
                pre, rest = body.split(start, 1)
                _, post = rest.split(end, 1)
                block = f"{start}\nMeasured with `{cmd}` ({env}).\n\n{qt}{end}"
                learn_doc.write_text(pre + block + post)


if __name__ == "__main__":
    main(write="--write" in sys.argv, skip_quality="--speed-only" in sys.argv)
