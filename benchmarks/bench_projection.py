"""What the projection onto the primitives changes in the learned motion L.

Run: ``.venv/bin/python benchmarks/bench_projection.py [--write]``.

``learn_motion(project=False)`` (the DBA average, its segments from its averaged velocities)
against ``learn_motion()`` (that average projected onto the segments' ramps and holds, corner
times fitted; ``learning/projection.py``), on the same demonstrations:

* the cohort (9 simulated experts x 4 demonstrations): F1 of L's boundaries against the
  gold's inputs mapped onto L (as ``bench_learning.py``), segments of L, both RMSE
  definitions against the gold, the largest movement of a joint its segment calls still;
* 8 simulated experts (skill 0.4, seeds 31-38) with 4 and with 10 demonstrations (the sets of
  ``bench_rmse_seeds.py``): both RMSE definitions against the gold;
* the time the projection adds (median of 5 on the 4-demonstration set of seed 31).

``--write`` puts the tables between the ``bench:projection`` markers of docs/learning.md.
"""

from __future__ import annotations

import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from baxter_tutor.learning.metrics import dtw_rmse  # noqa: E402
from benchmarks.bench_learning import TOL, _table, gold_boundary_indices  # noqa: E402
from benchmarks.bench_rmse_seeds import demos_for  # noqa: E402


def _still_drift(lm) -> float:
    """Largest range (rad) of a joint over a segment that calls it still."""
    q = lm.trajectory.positions
    worst = 0.0
    for s in lm.segments:
        a, b = round(s.start * 100), round(s.end * 100)
        for j, c in enumerate(s.classes):
            if c == 2:
                worst = max(worst, float(np.ptp(q[a : b + 1, j])))
    return worst


def cohort_rows() -> dict:
    from baxter_tutor.data import gold_trajectory
    from baxter_tutor.learning.evaluation import change_point_f1, interior, map_boundaries
    from baxter_tutor.learning.pipeline import learn_motion
    from baxter_tutor.learning.segmentation import change_points
    from baxter_tutor.study.experts import cohort

    gold = gold_trajectory().arm("left")
    gs, ge = gold_boundary_indices()
    out: dict = {False: [], True: []}
    for rec in cohort():
        demos = [d.trajectory for d in rec.demos]
        for project in (False, True):
            lm = learn_motion(demos, project=project)
            L = lm.trajectory
            mapped = map_boundaries(gold.positions, L.positions, gs, ge)
            f1 = change_point_f1(
                change_points(lm.segments), interior(mapped, L.start, L.end), TOL
            ).f1
            out[project].append(
                {
                    "f1": f1,
                    "segments": len(lm.segments),
                    "dtw": float(dtw_rmse(L, gold)),
                    "tn": float(L.rmse(gold)),
                    "drift": _still_drift(lm),
                }
            )
    return out


def seed_rows() -> dict:
    from baxter_tutor.learning.pipeline import learn_motion

    out: dict = {}
    for n in (4, 10):
        for seed in range(31, 39):
            demos, gold = demos_for(seed, n)
            for project in (False, True):
                L = learn_motion(demos, project=project).trajectory
                out[(n, seed, project)] = (float(dtw_rmse(L, gold)), float(L.rmse(gold)))
    return out


def added_time() -> tuple[float, float]:
    from baxter_tutor.learning.pipeline import learn_motion

    demos, _ = demos_for(31, 4)
    learn_motion(demos)
    times: dict = {False: [], True: []}
    for _ in range(5):
        for project in (False, True):
            t = time.perf_counter()
            learn_motion(demos, project=project)
            times[project].append(time.perf_counter() - t)
    return statistics.median(times[False]), statistics.median(times[True])


def report(coh: dict, seeds: dict, tm: tuple[float, float]) -> str:
    def mean(project: bool, key: str) -> float:
        return float(np.mean([r[key] for r in coh[project]]))

    rows = []
    for project, name in (
        (False, "DBA average (`--no-projection`)"),
        (True, "projected (default)"),
    ):
        segs = [r["segments"] for r in coh[project]]
        rows.append(
            [
                name,
                f"{mean(project, 'f1'):.3f}",
                f"{np.mean(segs):.1f} ({min(segs)}-{max(segs)})",
                f"{mean(project, 'dtw'):.4f}",
                f"{mean(project, 'tn'):.4f}",
                f"{max(r['drift'] for r in coh[project]):.3f}",
            ]
        )
    t1 = _table(
        [
            "L",
            "F1 of L vs gold (mapped)",
            "segments of L (gold: 19)",
            "DTW-RMSE vs gold",
            "time-norm. RMSE vs gold",
            "largest range of a still-called joint in its segment (rad)",
        ],
        rows,
    )
    rows2 = []
    for n in (4, 10):
        r_d = [seeds[(n, s, True)][0] / seeds[(n, s, False)][0] for s in range(31, 39)]
        r_t = [seeds[(n, s, True)][1] / seeds[(n, s, False)][1] for s in range(31, 39)]
        rows2.append(
            [
                str(n),
                f"{np.mean([seeds[(n, s, False)][0] for s in range(31, 39)]):.4f} / "
                f"{np.mean([seeds[(n, s, True)][0] for s in range(31, 39)]):.4f}",
                f"{np.mean(r_d):.3f} ({sum(r < 1 for r in r_d)}/8 lower)",
                f"{np.mean([seeds[(n, s, False)][1] for s in range(31, 39)]):.4f} / "
                f"{np.mean([seeds[(n, s, True)][1] for s in range(31, 39)]):.4f}",
                f"{np.mean(r_t):.3f} ({sum(r < 1 for r in r_t)}/8 lower)",
            ]
        )
    t2 = _table(
        [
            "demos",
            "DTW-RMSE, average / projected (mean of 8)",
            "ratio projected / average",
            "time-norm. RMSE, average / projected",
            "ratio",
        ],
        rows2,
    )
    return (
        "Measured with `.venv/bin/python benchmarks/bench_projection.py --write`.\n\n"
        "On the cohort (9 experts x 4 demonstrations; means over the experts, the last column "
        f"the largest):\n\n{t1}\n\n"
        f"Over 8 simulated experts (skill 0.4, seeds 31-38), RMSE in rad against the gold:"
        f"\n\n{t2}\n\n"
        f"Time: `learn_motion` on 4 demonstrations of about 28 s takes {tm[0]:.3f} s without "
        f"and {tm[1]:.3f} s with the projection (median of 5)."
    )


def main(write: bool) -> None:
    warnings.filterwarnings("ignore")
    coh = cohort_rows()
    seeds = seed_rows()
    tm = added_time()
    text = report(coh, seeds, tm)
    print(text)
    if write:
        doc = REPO / "docs" / "learning.md"
        body = doc.read_text()
        start, end = "<!-- bench:projection -->", "<!-- /bench:projection -->"
        pre, rest = body.split(start, 1)
        _, post = rest.split(end, 1)
        doc.write_text(f"{pre}{start}\n{text}\n{end}{post}")


if __name__ == "__main__":
    main("--write" in sys.argv)
