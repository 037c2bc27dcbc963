"""Stability of the segmentation of real recordings under a small perturbation.

Run: ``.venv/bin/python benchmarks/bench_stability.py [--write] [--copies 10]``

For each of the nine real recordings, ``--copies`` jittered copies
(``learning.synthetic.perturb``: white noise of 0.002 rad on every angle, a smooth time warp
whose rate stays within +-5 %), each segmented like the original. Reported per recording:

* **same moving joints**: the copies in which exactly the same joints move (in some
  segment) as in the original (target 100 %);
* **same moving joints per segment**: of the original's segments longer than 0.3 s, the
  share whose copy (the copy's segment at the warped midpoint) moves the same joints;
* **segment count +-1**: the copies with the original's number of segments, give or take
  one (target >= 90 %);
* the **margin** of the joint-level decision: over the original and its copies, the largest
  run excursion of the joints that stay still, and the smallest of those that move, against
  ``segmentation.MIN_EXCURSION``.

``--write`` puts the table into docs/learning.md (``bench:stability``).
"""

from __future__ import annotations

import argparse
import os
import platform

import numpy as np
from learning_sets import REPO, real_cases, replace_block, table


def largest_runs(traj) -> np.ndarray:
    """Per joint, the largest excursion (rad) of its runs, no run dropped for being small
    (what the joint-level decision compares with ``MIN_EXCURSION``)."""
    from baxter_tutor.learning.segmentation import (
        MIN_DURATION,
        STATIONARY,
        _runs_1d,
        classify,
        joint_runs,
        run_excursion,
        smooth_positions,
    )
    from baxter_tutor.robot.joints import CONTROL_HZ

    u, classes, prim, V = classify(traj)
    out = np.zeros(classes.shape[1])
    for j in range(classes.shape[1]):
        v = V[:, j] - prim.stationary_mean_[j]
        runs = joint_runs(
            classes[:, j],
            v,
            u.positions[:, j],
            noise=float(prim.stationary_std_[j]),
            min_len=int(round(MIN_DURATION * CONTROL_HZ)),
            min_excursion=0.0,
        )
        qs = smooth_positions(u.positions[:, j])
        exc = [
            run_excursion(qs, v, s, e, 1.0 if k == 1 else -1.0, 30)
            for s, e, k in zip(*_runs_1d(runs), strict=True)
            if k != STATIONARY
        ]
        out[j] = max(exc) if exc else 0.0
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--write", action="store_true")
    ap.add_argument("--copies", type=int, default=10)
    ap.add_argument(
        "--velocity-window", type=float, default=None, help="A fixed window (s), for comparison."
    )
    args = ap.parse_args()
    load = os.getloadavg()[0]
    from baxter_tutor.learning.segmentation import MIN_EXCURSION, segment_trajectory
    from baxter_tutor.learning.synthetic import perturb

    rows = []
    totals = np.zeros(3)
    still_max, moving_min = 0.0, np.inf
    agree_all: list[bool] = []
    for case in real_cases():
        tr = case.traj
        base = segment_trajectory(tr, velocity_window=args.velocity_window)
        moving = {j for s in base for j in s.moving}
        joints_ok = count_ok = 0
        agree: list[bool] = []
        ex = [largest_runs(tr)]
        for k in range(args.copies):
            copy, fwd = perturb(tr, 100 + k)
            segs = segment_trajectory(copy, velocity_window=args.velocity_window)
            joints_ok += {j for s in segs for j in s.moving} == moving
            count_ok += abs(len(segs) - len(base)) <= 1
            for b in base:
                if b.duration <= 0.3:
                    continue
                mid = float(fwd(np.array([0.5 * (b.start + b.end)]))[0])
                other = next(s for s in segs if s.start <= mid <= s.end + 1e-9)
                agree.append(other.moving == b.moving)
            ex.append(largest_runs(copy))
        ex_a = np.asarray(ex)
        moves = np.array([n in moving for n in tr.joint_names])
        if np.any(~moves):
            still_max = max(still_max, float(ex_a[:, ~moves].max()))
        if np.any(moves):
            moving_min = min(moving_min, float(ex_a[:, moves].min()))
        agree_all += agree
        n = args.copies
        totals += [joints_ok, count_ok, n]
        rows.append(
            [
                case.key.removesuffix(".csv"),
                str(len(base)),
                f"{joints_ok}/{n}",
                f"{np.mean(agree):.0%}",
                f"{count_ok}/{n}",
            ]
        )
        print(rows[-1], flush=True)
    env = (
        f"Python {platform.python_version()}, {os.cpu_count()} cores, 1-min load average "
        f"{load:.1f} at the start"
    )
    text = (
        f"Measured with `.venv/bin/python benchmarks/bench_stability.py --write` ({env}).\n\n"
        f"{args.copies} copies per recording: noise 0.002 rad, smooth time warp within +-5 %.\n\n"
        + table(
            [
                "recording",
                "segments",
                "same moving joints",
                "same moving joints per segment (> 0.3 s)",
                "segment count +-1",
            ],
            rows,
        )
        + (
            f"| **all** | | **{totals[0]:.0f}/{totals[2]:.0f}** | **{np.mean(agree_all):.0%}** | "
            f"**{totals[1]:.0f}/{totals[2]:.0f}** |\n\n"
            f"Margin of the joint-level decision (`MIN_EXCURSION` = {MIN_EXCURSION} rad), over the "
            f"originals and their copies: the joints that stay still have runs of at most "
            f"{still_max:.4f} rad, those that move one of at least {moving_min:.4f} rad.\n"
        )
    )
    print(text)
    if args.write and args.velocity_window is None:
        replace_block(REPO / "docs" / "learning.md", "stability", text)


if __name__ == "__main__":
    main()
