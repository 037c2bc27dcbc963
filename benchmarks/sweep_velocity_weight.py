"""Sweep of how L is averaged: DTW-RMSE vs the gold (against tslearn's DBA) and L's segments.

Run: ``.venv/bin/python benchmarks/sweep_velocity_weight.py [--no-tslearn]``.

For each variant: the speed sets of ``bench_learning.py`` (4 and 10 demonstrations of ~30 s,
skill 0.4, seed 31) give the time, the DTW-RMSE and the time-normalised RMSE of L against
the gold, next to tslearn's ``dtw_barycenter_averaging`` (defaults) in the same run; the
cohort (9 experts x 4) gives the mean number of segments of L and the F1 of L's boundaries
against the gold's mapped onto L (``evaluation.map_boundaries``), as bench_learning does.

Every variant is of the DBA average, before the projection onto the primitives that
``learn_motion`` adds by default (``project=False``; ``bench_projection.py`` measures that).

Variants:

* ``vw=c``: ``learn_motion(velocity_weight=c)`` (aligned on ``[q, c v]``, one vote per
  demonstration);
* ``vw=c, sample votes``: the same with ``weighting="samples"`` (Petitjean's update);
* ``vw=3+pos k``: velocity-aware DBA (c = 3), then ``k`` plain (positions-only) DBA
  iterations of L's positions from it at 100 Hz; segments from the velocity-aware velocity;
* ``two runs``: positions from a position-only DBA (from the same medoid), segments from the
  velocity-aware one;
* ``..., velocity re-aligned``: L's segmentation velocity re-averaged along a velocity-aware
  alignment of the demonstrations to the new positions (instead of the first run's).

``--only kind:arg,...`` runs a subset (e.g. ``refine:1,vw:3``); tslearn's figures are cached
in /tmp/sweep_tslearn.json (``--fresh`` recomputes them).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from baxter_tutor.learning.metrics import dtw_rmse  # noqa: E402
from benchmarks.bench_learning import TOL, gold_boundary_indices, speed_demos  # noqa: E402


def learn_variant(demos, kind: str, arg: float):
    realign = kind.endswith("+v")
    kind = kind.removesuffix("+v")
    """(L trajectory, segments) of a variant."""
    from baxter_tutor.learning.dba import DBA
    from baxter_tutor.learning.pipeline import check_demonstrations, learn_motion
    from baxter_tutor.learning.primitives import ActionPrimitives
    from baxter_tutor.learning.segmentation import segment_trajectory
    from baxter_tutor.robot.joints import CONTROL_HZ
    from baxter_tutor.robot.trajectory import Trajectory

    if kind == "vw":
        lm = learn_motion(demos, velocity_weight=arg, project=False)
        return lm.trajectory, lm.segments
    if kind == "vws":  # Petitjean's update (every matched sample one vote), as tslearn
        lm = learn_motion(demos, velocity_weight=arg, weighting="samples", project=False)
        return lm.trajectory, lm.segments
    lm = learn_motion(demos, velocity_weight=3.0, project=False)
    names = [f"demo {i + 1}" for i in range(len(demos))]
    prepared = check_demonstrations(demos, names, "left", None)
    X = [p.positions for p in prepared]
    if kind == "refine":
        model = DBA(n_iter=int(arg), downsample_hz=None, refine_iter=0).fit(
            X, sample_hz=CONTROL_HZ, init_barycenter=lm.trajectory.positions
        )
    elif kind == "refine25":
        model = DBA(n_iter=int(arg), downsample_hz=25.0, refine_iter=1).fit(
            X, sample_hz=CONTROL_HZ, init_barycenter=lm.trajectory.positions
        )
    elif kind == "two":  # plain DBA from the same medoid (same time base length)
        model = DBA().fit(X, sample_hz=CONTROL_HZ, init_barycenter=X[lm.medoid])
    else:
        raise ValueError(kind)
    bary = model.barycenter_
    L = Trajectory(np.arange(bary.shape[0]) / CONTROL_HZ, bary, lm.trajectory.joint_names)
    vel = lm.velocity
    if realign:  # L's velocity re-averaged along a velocity-aware alignment to the new L
        from baxter_tutor.learning.dba import _accumulate
        from baxter_tutor.learning.dtw import dtw_path
        from baxter_tutor.learning.segmentation import estimate_velocity

        c = 3.0
        target = np.hstack([bary, c * vel])
        sums = np.zeros_like(target)
        sq = np.zeros_like(target)
        cnt = np.zeros(target.shape[0])
        for p in prepared:
            x = np.hstack([p.positions, c * estimate_velocity(p.positions)])
            path, _ = dtw_path(target, x, 0.1)
            _accumulate(path, x, sums, sq, cnt)
        vel = sums[:, bary.shape[1] :] / cnt[:, None] / c
    segs = segment_trajectory(L, primitives=ActionPrimitives(), velocities=vel)
    return L, segs


VARIANTS = [
    ("vws", 0.0),
    ("vws", 3.0),
    ("vw", 0.0),
    ("vw", 0.5),
    ("vw", 1.0),
    ("vw", 2.0),
    ("vw", 3.0),
    ("vw", 5.0),
    ("refine", 1),
    ("refine", 2),
    ("refine", 3),
    ("refine", 30),
    ("refine25", 30),
    ("two", 0),
    ("refine+v", 1),
    ("two+v", 0),
]
if "--only" in sys.argv:
    _k = sys.argv[sys.argv.index("--only") + 1].split(",")
    VARIANTS = [v for v in VARIANTS if f"{v[0]}:{v[1]:g}" in _k]


def label(kind: str, arg: float) -> str:
    if kind.endswith("+v"):
        return label(kind.removesuffix("+v"), arg) + ", velocity re-aligned"
    if kind == "vw":
        return f"vw={arg:g}"
    if kind == "vws":
        return f"vw={arg:g}, sample votes"
    if kind == "refine":
        return f"vw=3 + pos x{int(arg)} (100 Hz)"
    if kind == "refine25":
        return f"vw=3 + pos <= {int(arg)} (25 Hz) + 1 (100 Hz)"
    return "two runs (pos-only positions)"


def cohort_quality(kind: str, arg: float) -> dict:
    from baxter_tutor.data import gold_trajectory
    from baxter_tutor.learning.evaluation import change_point_f1, interior, map_boundaries
    from baxter_tutor.learning.segmentation import change_points
    from baxter_tutor.study.experts import cohort

    gold = gold_trajectory().arm("left")
    gs, ge = gold_boundary_indices()
    segs, f1s, rm, step = [], [], [], []
    for rec in cohort():
        L, sg = learn_variant([d.trajectory for d in rec.demos], kind, arg)
        mapped = map_boundaries(gold.positions, L.positions, gs, ge)
        f1s.append(change_point_f1(change_points(sg), interior(mapped, L.start, L.end), TOL).f1)
        segs.append(len(sg))
        rm.append(float(dtw_rmse(L, gold)))
        step.append(float(np.abs(np.diff(L.positions, axis=0)).max() * 100))
    return {
        "seg_mean": float(np.mean(segs)),
        "seg_min": int(min(segs)),
        "seg_max": int(max(segs)),
        "f1": float(np.mean(f1s)),
        "cohort_dtw_rmse": float(np.mean(rm)),
        "max_step_speed": float(max(step)),
    }


def speed(kind: str, arg: float, n: int, data) -> dict:
    demos, gold = data
    learn_variant([d.slice(0, 3.0) for d in demos[:2]], kind, arg)  # warm
    t = time.perf_counter()
    L, sg = learn_variant(demos, kind, arg)
    el = time.perf_counter() - t
    return {
        "time": el,
        "dtw_rmse": float(dtw_rmse(L, gold)),
        "time_rmse": float(L.rmse(gold)),
        "segments": len(sg),
    }


def tslearn_ref(n: int, data) -> dict:
    from tslearn.barycenters import dtw_barycenter_averaging

    from baxter_tutor.robot.trajectory import Trajectory

    demos, gold = data
    dtw_barycenter_averaging([d.positions[:50] for d in demos[:2]], max_iter=1)  # JIT
    t = time.perf_counter()
    bary = dtw_barycenter_averaging([d.positions for d in demos])
    el = time.perf_counter() - t
    L = Trajectory(np.arange(len(bary)) / 100, bary, demos[0].joint_names)
    return {"time": el, "dtw_rmse": float(dtw_rmse(L, gold)), "time_rmse": float(L.rmse(gold))}


def main() -> None:
    cache = Path("/tmp/sweep_tslearn.json")
    data = {n: speed_demos(n) for n in (4, 10)}
    if cache.exists() and "--fresh" not in sys.argv:
        ref = {int(k): v for k, v in json.loads(cache.read_text()).items()}
    else:
        ref = {n: tslearn_ref(n, data[n]) for n in (4, 10)}
        cache.write_text(json.dumps(ref))
    print(
        f"tslearn: 4 demos {ref[4]['time']:.1f} s DTW-RMSE {ref[4]['dtw_rmse']:.4f} "
        f"tn {ref[4]['time_rmse']:.4f}; 10 demos {ref[10]['time']:.1f} s "
        f"DTW-RMSE {ref[10]['dtw_rmse']:.4f} tn {ref[10]['time_rmse']:.4f}"
    )
    print(
        "| variant | 4: time s (speed-up) | 4: DTW-RMSE ours/tslearn | 4: time-norm. | "
        "10: time s (speed-up) | 10: DTW-RMSE ours/tslearn | 10: time-norm. | "
        "cohort segments mean (min-max) | cohort F1 of L | cohort L DTW-RMSE | "
        "largest one-sample step of L (rad/s) | meets |"
    )
    print("|" + "---|" * 12)
    out = []
    for kind, arg in VARIANTS:
        s = {n: speed(kind, arg, n, data[n]) for n in (4, 10)}
        q = cohort_quality(kind, arg)
        ok = (
            all(s[n]["dtw_rmse"] <= ref[n]["dtw_rmse"] for n in (4, 10))
            and all(ref[n]["time"] / s[n]["time"] >= 8 for n in (4, 10))
            and q["f1"] >= 0.9
            and abs(q["seg_mean"] - 19) < 0.5
        )
        cells = []
        for n in (4, 10):
            cells += [
                f"{s[n]['time']:.3f} ({ref[n]['time'] / s[n]['time']:.0f}x)",
                f"{s[n]['dtw_rmse']:.4f} / {ref[n]['dtw_rmse']:.4f}",
                f"{s[n]['time_rmse']:.4f}",
            ]
        print(
            f"| {label(kind, arg)} | "
            + " | ".join(cells)
            + f" | {q['seg_mean']:.1f} ({q['seg_min']}-{q['seg_max']}) | {q['f1']:.3f} | "
            f"{q['cohort_dtw_rmse']:.4f} | {q['max_step_speed']:.1f} | {'yes' if ok else 'no'} |",
            flush=True,
        )
        out.append({"variant": label(kind, arg), "speed": s, "cohort": q, "meets": ok})
    Path("/tmp/sweep_results.json").write_text(json.dumps({"ref": ref, "rows": out}))


if __name__ == "__main__":
    main()
