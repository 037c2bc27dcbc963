"""Change-point F1 of single demonstrations on three sets, ours beside ruptures.

Run: ``.venv/bin/python benchmarks/bench_segmentation.py [--write] [--seeds 0,1,2]``

Sets (``learning_sets.py``): the bundled cohort, the second generator (3 motions x 9 experts
x 4 demonstrations per seed) and the nine hand-labelled real recordings. F1 at 0.2 s,
one-to-one matching. Methods, each with one parameter chosen on one calibration file only:

* ours with the default eta (calibrated on the real recording ``primitives.ETA_RECORDING``)
  and with the eta of the shipped simulated labelled file;
* ruptures ``KernelCPD(kernel="linear")`` and ``Pelt(model="rbf")`` on the same 7-D velocity
  (Savitzky-Golay, 0.11 s), ``min_size`` 20 samples, their penalty calibrated like eta on one
  file: the real calibration recording, the simulated labelled file, or one demonstration
  of the second generator from a seed that is not scored (99).

``--write`` puts the tables into docs/learning.md (``bench:segmentation``).
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np
from learning_sets import (
    REPO,
    TOL,
    calibrate_penalty,
    cohort_cases,
    gen2_calibration_case,
    gen2_cases,
    labelled_file_case,
    real_calibration_case,
    real_cases,
    replace_block,
    ruptures_boundaries,
    table,
)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--write", action="store_true")
    ap.add_argument("--seeds", default="0,1,2")
    args = ap.parse_args()
    seeds = tuple(int(s) for s in args.seeds.split(","))
    load = os.getloadavg()[0]
    import real_recordings as real
    from learning_sets import need_real

    need_real()

    from baxter_tutor.learning.calibration import calibrate_trajectory, span_labels
    from baxter_tutor.learning.evaluation import change_point_f1
    from baxter_tutor.learning.primitives import DEFAULT_ETA, ETA_RECORDING, ActionPrimitives
    from baxter_tutor.learning.segmentation import change_points, segment_trajectory

    sim = labelled_file_case()
    cal = real_calibration_case()
    sim_eta = calibrate_trajectory(sim.traj, _sim_labels()).eta
    tr = cal.traj
    real_eta = calibrate_trajectory(
        tr, span_labels(tr.times, tr.joint_names, real.labels(ETA_RECORDING)["joints"])
    ).eta
    assert np.isclose(real_eta, DEFAULT_ETA, rtol=1e-9), (real_eta, DEFAULT_ETA)
    gen = gen2_calibration_case()
    pens = {
        (m, src): calibrate_penalty(m, case.traj, case.truth)
        for m in ("kernel", "pelt")
        for src, case in (("real", cal), ("sim", sim), ("gen2", gen))
    }
    methods = {
        "ours (eta real)": lambda t: change_points(segment_trajectory(t)),
        "ours (eta sim)": lambda t: change_points(
            segment_trajectory(t, primitives=ActionPrimitives(eta=sim_eta))
        ),
    }
    for (m, src), pen in pens.items():
        label = f"{'KernelCPD linear' if m == 'kernel' else 'Pelt rbf'} (pen {src})"
        methods[label] = lambda t, m=m, pen=pen: ruptures_boundaries(t, m, pen)
    cases = {
        "cohort": list(cohort_cases()),
        "gen2": list(gen2_cases(seeds)),
        "real": list(real_cases()),
    }
    scores: dict[str, dict[str, list[float]]] = {m: {} for m in methods}
    keys: dict[str, list[str]] = {s: [c.key for c in cs] for s, cs in cases.items()}
    seconds = {}
    for m, fn in methods.items():
        t0 = time.perf_counter()
        for s, cs in cases.items():
            scores[m][s] = [change_point_f1(fn(c.traj), c.truth, TOL).f1 for c in cs]
        seconds[m] = time.perf_counter() - t0
        print(m, {s: round(float(np.mean(v)), 4) for s, v in scores[m].items()}, flush=True)
    text = report(scores, keys, seeds, sim_eta, real_eta, pens, seconds, load)
    print(text)
    if args.write:
        replace_block(REPO / "docs" / "learning.md", "segmentation", text)


def _sim_labels() -> np.ndarray:
    from baxter_tutor.learning.calibration import LABELLED_FILE, read_labelled

    return read_labelled(LABELLED_FILE).labels


def report(scores, keys, seeds, sim_eta, real_eta, pens, seconds, load) -> str:
    from baxter_tutor.learning.primitives import ETA_RECORDING

    env = (
        f"Python {platform.python_version()}, {os.cpu_count()} cores, 1-min load average "
        f"{load:.1f} at the start"
    )
    cmd = "`.venv/bin/python benchmarks/bench_segmentation.py --write`"
    head = [
        "method",
        "cohort (36)",
        f"second generator ({len(keys['gen2'])}, seeds {','.join(map(str, seeds))})",
        "real labelled (9)",
        "real without the calibration file (8)",
    ]
    rows = []
    cal_index = keys["real"].index(ETA_RECORDING)
    for m, by in scores.items():
        r = np.asarray(by["real"])
        rows.append(
            [
                m,
                f"{np.mean(by['cohort']):.3f} ({np.min(by['cohort']):.2f})",
                f"{np.mean(by['gen2']):.3f} ({np.min(by['gen2']):.2f})",
                f"{np.mean(r):.3f} ({np.min(r):.2f})",
                f"{np.mean(np.delete(r, cal_index)):.3f}",
            ]
        )
    out = [f"Measured with {cmd} ({env}).\n\n"]
    out.append(
        "Change-point F1 at 0.2 s on single demonstrations: mean (worst). eta: "
        f"{real_eta:.4g} from the hand labels of the real `{ETA_RECORDING}` (the default), "
        f"{sim_eta:.3g} from the shipped simulated `labelled.csv`. ruptures penalties, "
        "chosen the same way on one file (real: that recording; sim: `labelled.csv`; gen2: "
        "one demonstration of the second generator, seed 99, not scored): "
        + ", ".join(
            f"{'KernelCPD' if m == 'kernel' else 'Pelt'} {pen:.3g} ({src})"
            for (m, src), pen in pens.items()
        )
        + ".\n\n"
    )
    out.append(table(head, rows))
    # second generator per motion and seed
    ours = np.asarray(scores["ours (eta real)"]["gen2"])
    parts = [k.split("/") for k in keys["gen2"]]
    best_rpt = max(
        (m for m in scores if not m.startswith("ours")), key=lambda m: np.mean(scores[m]["gen2"])
    )
    theirs = np.asarray(scores[best_rpt]["gen2"])
    rows2 = []
    for seed in seeds:
        for motion in sorted({p[1] for p in parts}):
            sel = [i for i, p in enumerate(parts) if p[0] == str(seed) and p[1] == motion]
            rows2.append(
                [
                    str(seed),
                    motion,
                    f"{ours[sel].mean():.3f} ({ours[sel].min():.2f})",
                    f"{theirs[sel].mean():.3f}",
                ]
            )
    out.append(
        f"\nSecond generator by seed and motion (ours with the default eta; {best_rpt}):\n\n"
    )
    out.append(table(["seed", "motion", "ours: mean (worst)", best_rpt], rows2))
    real_rows = [
        [k, *(f"{scores[m]['real'][i]:.2f}" for m in scores)] for i, k in enumerate(keys["real"])
    ]
    out.append(
        "\nReal recordings, each (the first is the calibration file of the default eta):\n\n"
    )
    order = [cal_index, *[i for i in range(len(keys["real"])) if i != cal_index]]
    out.append(table(["recording", *scores], [real_rows[i] for i in order]))
    out.append(
        "\nTime for all sets: "
        + ", ".join(f"{m} {s:.0f} s" for m, s in seconds.items())
        + " (one process, this load).\n"
    )
    return "".join(out)


if __name__ == "__main__":
    main()
