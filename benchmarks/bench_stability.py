"""Stability of the segmentation of real recordings under a small perturbation.

Run: ``.venv/bin/python benchmarks/bench_stability.py [--write] [--copies 10]``

For each of the nine real recordings, ``--copies`` jittered copies at seeds 100+k (the
test's) and 200+k (validation)
(``learning.synthetic.perturb``: white noise of 0.002 rad on every angle, a smooth time warp
whose rate stays within +-5 %), each segmented like the original. Reported per recording:

* **same moving joints**: the copies in which exactly the same joints move (in some
  segment) as in the original (target 100 %);
* **same moving joints per segment**: of the original's segments longer than 0.3 s, the
  share whose copy (the copy's segment at the warped midpoint) moves the same joints
  (``learning.synthetic.stability``, which the test uses too);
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
    from baxter_tutor.learning.synthetic import perturb, stability

    def seg(t):
        return segment_trajectory(t, velocity_window=args.velocity_window)

    n = args.copies
    rows = []
    check: dict[int, list] = {s: [] for s in SEED_SETS}
    still_max, moving_min = 0.0, np.inf
    for case in real_cases():
        tr = case.traj
        per = {s0: stability(tr, range(s0, s0 + n), seg) for s0 in SEED_SETS}
        for s0, res in per.items():
            check[s0] += res
        main_set = per[SEED_SETS[0]]
        base_n = len(seg(tr))
        ex = [largest_runs(tr)] + [largest_runs(perturb(tr, r.seed)[0]) for r in main_set]
        ex_a = np.asarray(ex)
        moving = {j for s in seg(tr) for j in s.moving}
        moves = np.array([name in moving for name in tr.joint_names])
        if np.any(~moves):
            still_max = max(still_max, float(ex_a[:, ~moves].max()))
        if np.any(moves):
            moving_min = min(moving_min, float(ex_a[:, moves].min()))
        rows.append(
            [case.key.removesuffix(".csv"), str(base_n)]
            + [cell for s0 in SEED_SETS for cell in cells(per[s0], n)]
        )
        print(rows[-1], flush=True)
    total = [cell for s0 in SEED_SETS for cell in cells(check[s0], len(check[s0]))]
    env = (
        f"Python {platform.python_version()}, {os.cpu_count()} cores, 1-min load average "
        f"{load:.1f} at the start"
    )
    head = ["recording", "segments"]
    for s0 in SEED_SETS:
        tag = f"seeds {s0}-{s0 + n - 1}"
        head += [
            f"same moving joints ({tag})",
            f"same moving joints per segment > 0.3 s ({tag})",
            f"segment count +-1 ({tag})",
        ]
    text = (
        f"Measured with `.venv/bin/python benchmarks/bench_stability.py --write` ({env}).\n\n"
        f"{n} copies per recording (`synthetic.perturb`: noise 0.002 rad, smooth time warp "
        f"within +-5 %), compared with the original by `synthetic.stability`; seeds "
        f"{SEED_SETS[0]}+k are the copies the test uses, {SEED_SETS[1]}+k a second set for "
        "validation.\n\n"
        + table(head, rows)
        + "| **all** | | "
        + " | ".join(f"**{c}**" for c in total)
        + " |\n\n"
        f"Margin of the joint-level decision (`MIN_EXCURSION` = {MIN_EXCURSION} rad), over the "
        f"originals and their copies (seeds {SEED_SETS[0]}+k): the joints that stay still have "
        f"runs of at most {still_max:.4f} rad, those that move one of at least "
        f"{moving_min:.4f} rad.\n"
    )
    print(text)
    if args.write and args.velocity_window is None:
        replace_block(REPO / "docs" / "learning.md", "stability", text)


#: The first seeds of the two sets of copies: the test's, and one for validation.
SEED_SETS = (100, 200)


def cells(res: list, n: int) -> list[str]:
    """Same moving joints, agreement per segment and count within one, for copies ``res``."""
    agree = [a for r in res for a in r.agree]
    return [
        f"{sum(r.same_joints for r in res)}/{n}",
        f"{np.mean(agree):.0%}" if agree else "-",
        f"{sum(abs(r.count_delta) <= 1 for r in res)}/{n}",
    ]


if __name__ == "__main__":
    main()
