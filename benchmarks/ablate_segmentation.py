"""What each segmentation rule buys: F1 and per-joint edge offsets with a rule switched off.

Run: ``.venv/bin/python benchmarks/ablate_segmentation.py [--seeds 0] [--write]``

Variants of ``segment_trajectory`` (docs/learning.md, "Segmentation"): the default; a fixed
0.11 s velocity window instead of the noise-adaptive one (rule 1); no end rule (an input ends
where its speed reaches the band, rule 3 off: ``end_fraction=0``). For each: the mean F1 at
0.2 s on the second generator (given seeds), the real labelled recordings and the cohort;
and, per joint, where the runs start and end relative to the truth: the second generator's
command spans, the real recordings' hand-labelled spans (median and 95th percentile, s;
positive = late). ``--write`` puts the table into docs/learning.md (``bench:ablation``).
"""

from __future__ import annotations

import argparse
import os
import platform

import numpy as np
from learning_sets import REPO, TOL, cohort_cases, gen2_cases, real, real_cases, replace_block


def per_joint_runs(traj, **kw):
    """The per-joint runs (n, J) the segmentation combines, on the uniform grid."""
    from baxter_tutor.learning.segmentation import MIN_DURATION, all_joint_runs, classify

    u, classes, prim, V = classify(traj, velocity_window=kw.get("velocity_window"))
    runs = all_joint_runs(
        u,
        classes,
        prim,
        V,
        min_len=int(round(MIN_DURATION * 100)),
        end_fraction=kw.get("end_fraction", 0.5),
    )
    return u, runs


def offsets(u, runs, spans_by_joint):
    """Start and end offsets (s) of the runs overlapping each true span of a joint."""
    from baxter_tutor.learning.segmentation import _runs_1d

    so, eo = [], []
    for j, name in enumerate(u.joint_names):
        found = [
            (u.times[s], u.times[min(e, u.n_steps - 1)], int(k))
            for s, e, k in zip(*_runs_1d(runs[:, j]), strict=True)
            if k != 2
        ]
        for start, end, cls in spans_by_joint.get(name, []):
            hit = [r for r in found if r[2] == cls and r[0] < end + 0.2 and r[1] > start - 0.2]
            if hit:
                so.append(min(r[0] for r in hit) - start)
                eo.append(max(r[1] for r in hit) - end)
    return so, eo


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", default="0")
    ap.add_argument("--write", action="store_true", help="Write the table into docs/learning.md.")
    args = ap.parse_args()
    load = os.getloadavg()[0]
    rows = []
    seeds = tuple(int(s) for s in args.seeds.split(","))
    from baxter_tutor.learning.evaluation import change_point_f1
    from baxter_tutor.learning.segmentation import change_points, segment_trajectory
    from baxter_tutor.study import joystick_gen as jg

    variants = {
        "default": {},
        "fixed 0.11 s window": {"velocity_window": 0.11},
        "no end rule": {"end_fraction": 0.0},
    }
    gen2 = list(gen2_cases(seeds))
    demos = {}
    for seed in seeds:
        for motion in ("reach_and_place", "wave", "circle"):
            for e, ds in enumerate(jg.cohort(motion, seed=seed)):
                for d in ds:
                    demos[f"{seed}/{motion}/E{e}/{d.index}"] = d
    for name, kw in variants.items():
        f = {}
        for c in gen2:
            motion = c.key.split("/")[1]
            pred = change_points(segment_trajectory(c.traj, **kw))
            f.setdefault(motion, []).append(change_point_f1(pred, c.truth, TOL).f1)
        r = [
            change_point_f1(change_points(segment_trajectory(c.traj, **kw)), c.truth, TOL).f1
            for c in real_cases()
        ]
        co = [
            change_point_f1(change_points(segment_trajectory(c.traj, **kw)), c.truth, TOL).f1
            for c in cohort_cases()
        ]
        gs, ge = [], []
        for c in gen2:
            u, runs = per_joint_runs(c.traj, **kw)
            spans: dict[str, list] = {}
            for sp in demos[c.key].spans:
                for jn, dr in zip(sp.joints, sp.directions, strict=True):
                    spans.setdefault(f"left_{jn}", []).append(
                        (sp.start, sp.end, 1 if dr > 0 else 3)
                    )
            a, b = offsets(u, runs, spans)
            gs += a
            ge += b
        rs, re_ = [], []
        for c in real_cases():
            u, runs = per_joint_runs(c.traj, **kw)
            lab = real.labels(c.key)["joints"]
            spans = {j: [(x["start"], x["end"], x["class"]) for x in v] for j, v in lab.items()}
            a, b = offsets(u, runs, spans)
            rs += a
            re_ += b

        def q(x):
            return f"median {np.median(x):+.2f}, 95 % {np.quantile(x, 0.95):+.2f}"

        row = (
            f"| {name} | "
            + " / ".join(f"{np.mean(v):.3f}" for v in f.values())
            + f" | {np.mean(r):.3f} | {np.mean(co):.3f} | {q(gs)} | {q(ge)} | {q(rs)} | {q(re_)} |"
        )
        rows.append(row)
        print(row, flush=True)
    text = (
        f"Measured with `.venv/bin/python benchmarks/ablate_segmentation.py --seeds "
        f"{args.seeds} --write` (Python {platform.python_version()}, {os.cpu_count()} cores, "
        f"1-min load average {load:.1f} at the start).\n\n"
        "One rule of `segment_trajectory` switched off at a time. F1 at 0.2 s on single "
        "demonstrations (second generator: reach_and_place / wave / circle, seeds "
        f"{args.seeds}; the nine real labelled recordings; the bundled cohort); per-joint "
        "run edges against the truth (s, positive = late).\n\n"
        "| variant | F1 second generator | F1 real | F1 cohort | gen2 starts | gen2 ends | "
        "real starts | real ends |\n|---|---|---|---|---|---|---|---|\n" + "\n".join(rows)
    )
    if args.write:
        replace_block(REPO / "docs" / "learning.md", "ablation", text)


if __name__ == "__main__":
    main()
