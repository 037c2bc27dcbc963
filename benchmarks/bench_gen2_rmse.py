"""DTW-aligned RMSE of the learned motion against the gold on the second generator, beside
tslearn's DBA in the same run; and the time of the learned motion's segmentation and
projection.

Run: ``.venv/bin/python benchmarks/bench_gen2_rmse.py [--write] [--seeds 0,1,2]``

For every expert of ``joystick_gen.cohort(motion, seed)`` (3 motions x 9 experts, 4
demonstrations each): L = ``learn_motion`` (our DBA, segments, projection where it fits) and
tslearn's ``dtw_barycenter_averaging`` of the same demonstrations' positions with its
defaults; both scored by ``metrics.dtw_rmse`` (exact DTW) against ``joystick_gen.gold``.

Speed: on the four bundled demonstrations (about 25 s each), the median over 20 warm calls
of what ``learn_motion`` does after the averaging (segmentation of L from its velocities,
merging the pieces, the projection), beside the averaging itself in the same run.

``--write`` puts both into docs/learning.md (``bench:gen2-rmse``, ``bench:learned-speed``).
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np
from learning_sets import MOTIONS, REPO, replace_block, table

from baxter_tutor.robot.trajectory import Trajectory


def tslearn_average(demos: list[np.ndarray]) -> np.ndarray:
    from tslearn.barycenters import dtw_barycenter_averaging
    from tslearn.utils import to_time_series_dataset

    return np.asarray(dtw_barycenter_averaging(to_time_series_dataset(demos)), dtype=float)


def rmse_rows(seeds: tuple[int, ...]) -> tuple[list[list[str]], dict[str, float]]:
    from baxter_tutor.learning.metrics import dtw_rmse
    from baxter_tutor.learning.pipeline import learn_motion
    from baxter_tutor.study import joystick_gen as jg

    names = tuple(f"left_{j}" for j in jg.JOINTS)
    rows = []
    all_ours, all_ts = [], []
    for seed in seeds:
        for motion in MOTIONS:
            g = jg.gold(motion)
            gold = Trajectory(g.times, g.positions, names)
            ours, ts = [], []
            for demos in jg.cohort(motion, seed=seed):
                trajs = [Trajectory(d.times, d.positions, names) for d in demos]
                L = learn_motion(trajs).trajectory
                ours.append(float(dtw_rmse(L, gold)))
                avg = tslearn_average([d.positions for d in demos])
                T = Trajectory(np.arange(avg.shape[0]) / 100, avg, names)
                ts.append(float(dtw_rmse(T, gold)))
            o, t = np.asarray(ours), np.asarray(ts)
            all_ours += ours
            all_ts += ts
            rows.append(
                [
                    str(seed),
                    motion,
                    f"{o.mean():.4f}",
                    f"{t.mean():.4f}",
                    f"{(o / t).mean():.3f}",
                    f"{int(np.sum(o <= t))}/9",
                ]
            )
            print(rows[-1], flush=True)
    o, t = np.asarray(all_ours), np.asarray(all_ts)
    summary = {
        "ours": float(o.mean()),
        "tslearn": float(t.mean()),
        "ratio": float((o / t).mean()),
        "lower": int(np.sum(o <= t)),
        "n": int(o.size),
    }
    return rows, summary


def speed(runs: int = 20) -> dict[str, float]:
    from baxter_tutor.data import default_demos
    from baxter_tutor.learning.dba import DBA
    from baxter_tutor.learning.pipeline import PIECE_NOISE, VELOCITY_WEIGHT, check_demonstrations
    from baxter_tutor.learning.primitives import ActionPrimitives
    from baxter_tutor.learning.projection import fit_primitives
    from baxter_tutor.learning.segmentation import (
        estimate_velocity,
        merge_pieces,
        segment_trajectory,
    )
    from baxter_tutor.robot.joints import velocity_for

    demos = check_demonstrations(list(default_demos()), ["a", "b", "c", "d"], "left", None)
    n_j = demos[0].n_joints
    series = [
        np.hstack([d.positions, VELOCITY_WEIGHT * estimate_velocity(d.positions)]) for d in demos
    ]

    def average() -> DBA:
        return DBA().fit(series, sample_hz=100.0, distance_dims=n_j)

    model = average()
    bary, spread = model.barycenter_[:, :n_j], model.spread_[:, :n_j]
    vel = model.barycenter_[:, n_j:] / VELOCITY_WEIGHT
    L = Trajectory(np.arange(bary.shape[0]) / 100, bary, demos[0].joint_names)
    peak = np.max([np.abs(estimate_velocity(d.positions)).max(axis=0) for d in demos], axis=0)
    limit = np.minimum(peak, velocity_for(list(L.joint_names)))

    def after() -> None:
        segs = segment_trajectory(L, primitives=ActionPrimitives(), velocities=vel)
        segs = merge_pieces(segs, L, noise=PIECE_NOISE * spread)
        fit_primitives(bary, segs, spread=spread, max_speed=limit)

    def timed(fn) -> float:
        fn()
        ts = []
        for _ in range(runs):
            t0 = time.perf_counter()
            fn()
            ts.append(time.perf_counter() - t0)
        return float(np.median(ts))

    seg_only = timed(lambda: segment_trajectory(L, primitives=ActionPrimitives(), velocities=vel))
    total = timed(after)
    dba = timed(average)
    return {
        "seconds": float(np.mean([d.duration for d in demos])),
        "after": total,
        "segmentation": seg_only,
        "dba": dba,
        "ratio": total / dba,
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--write", action="store_true")
    ap.add_argument("--seeds", default="0,1,2")
    ap.add_argument("--speed-only", action="store_true")
    args = ap.parse_args()
    seeds = tuple(int(s) for s in args.seeds.split(","))
    load = os.getloadavg()[0]
    env = (
        f"Python {platform.python_version()}, {os.cpu_count()} cores, 1-min load average "
        f"{load:.1f} at the start"
    )
    sp = speed()
    speed_text = (
        f"Measured with `.venv/bin/python benchmarks/bench_gen2_rmse.py --write` ({env}).\n\n"
        f"On the four bundled demonstrations ({sp['seconds']:.1f} s each), median of 20 warm "
        f"calls: segmentation of L, merging its pieces and the projection take "
        f"{sp['after'] * 1000:.1f} ms (the segmentation alone {sp['segmentation'] * 1000:.1f} ms), "
        f"{sp['ratio']:.2f}x the time of the averaging itself ({sp['dba'] * 1000:.0f} ms) in the "
        "same run.\n"
    )
    print(speed_text)
    if args.speed_only:
        return
    rows, s = rmse_rows(seeds)
    text = (
        f"Measured with `.venv/bin/python benchmarks/bench_gen2_rmse.py --write` ({env}).\n\n"
        "DTW-aligned RMSE (rad) against the gold of the second generator, mean over the 9 "
        "experts of each motion and seed; tslearn = `dtw_barycenter_averaging` with its "
        "defaults on the same demonstrations, in the same run.\n\n"
        + table(
            ["seed", "motion", "ours", "tslearn", "ours / tslearn (mean)", "ours <= tslearn"], rows
        )
        + f"| **all** | | **{s['ours']:.4f}** | **{s['tslearn']:.4f}** | **{s['ratio']:.3f}** | "
        f"**{s['lower']}/{s['n']}** |\n"
    )
    print(text)
    if args.write:
        doc = REPO / "docs" / "learning.md"
        replace_block(doc, "learned-speed", speed_text)
        replace_block(doc, "gen2-rmse", text)


if __name__ == "__main__":
    main()
