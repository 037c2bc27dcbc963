"""The multi-resolution DBA against the exact one: RMSE to the gold, cells and time, per variant.

Run: ``.venv/bin/python benchmarks/bench_dba_resolution.py [--seeds 31-38] [--write]``
(``--write`` replaces the ``bench:dba-resolution`` section of docs/learning.md).

Each variant is ``learn_motion`` (averaging, segmentation, projection) with the DBA's
settings changed, on the simulated experts of ``bench_rmse_seeds.py`` (skill 0.4, seeds
31-38), 4 and 10 demonstrations each; RMSE in rad against the gold, both definitions, mean
over the seeds; the DBA's cells and CPU time from one more fit of the same series.

- *exact*: every alignment exact in the 10 % Sakoe-Chiba band, medoid at 25 Hz (the DBA
  before the narrow bands);
- *default*: medoid on 10 Hz copies, the first 25 Hz iteration exact, every later alignment
  in a band of 0.2 s (25 Hz) or 0.08 s (100 Hz) around the previous one, the demonstration
  read along the warp as stretch means;
- *point reading*: the default, reading single points along the warp (no stretch means);
- *5 Hz medoid*: the default with the medoid chosen on 5 Hz copies;
- *5 % band*: the default with a 5 % band for the exact alignments.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from baxter_tutor.learning import dba as dba_mod  # noqa: E402
from baxter_tutor.learning import pipeline  # noqa: E402
from baxter_tutor.learning.metrics import dtw_rmse  # noqa: E402
from baxter_tutor.learning.segmentation import estimate_velocity  # noqa: E402
from benchmarks._report import REPO, command, machine, write_section  # noqa: E402
from benchmarks.bench_rmse_seeds import demos_for  # noqa: E402

VARIANTS: dict[str, dict] = {
    "exact": {"guide_radius": None, "refine_radius": None, "medoid_hz": None},
    "default": {},
    "point reading": {"_point": True},
    "5 Hz medoid": {"medoid_hz": 5.0},
    "5 % band": {"radius": 0.05},
}


def _dba_class(settings: dict) -> type:
    """``DBA`` with ``settings`` in place of its defaults (``_point``: read points)."""
    kw = {k: v for k, v in settings.items() if not k.startswith("_")}

    class Variant(dba_mod.DBA):
        def __init__(self, **params: object) -> None:
            super().__init__(**params)
            for k, v in kw.items():
                setattr(self, k, v)

    return Variant


def run(seeds: list[int]) -> dict[tuple[str, int], dict[str, float]]:
    out: dict[tuple[str, int], dict[str, list[float]]] = {}
    read_along = dba_mod._read_along
    try:
        for n in (4, 10):
            for seed in seeds:
                demos, gold = demos_for(seed, n)
                X = [np.hstack([d.positions, 3.0 * estimate_velocity(d.positions)]) for d in demos]
                for name, settings in VARIANTS.items():
                    dba_mod._read_along = dba_mod._read_at if settings.get("_point") else read_along
                    cls = _dba_class(settings)
                    pipeline.DBA = cls  # the variant under test
                    lm = pipeline.learn_motion(demos)
                    t0 = time.process_time()
                    model = cls(n_iter=10).fit(X, distance_dims=7)
                    cpu = time.process_time() - t0
                    acc = out.setdefault((name, n), {"dtw": [], "tn": [], "cells": [], "cpu": []})
                    acc["dtw"].append(dtw_rmse(lm.trajectory, gold))
                    acc["tn"].append(lm.trajectory.rmse(gold))
                    acc["cells"].append(model.cells_)
                    acc["cpu"].append(cpu)
                print(n, seed, flush=True)
    finally:
        dba_mod._read_along = read_along
        pipeline.DBA = dba_mod.DBA
    return {k: {m: float(np.mean(v)) for m, v in acc.items()} for k, acc in out.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="31-38")
    ap.add_argument("--write", action="store_true", help="update docs/learning.md")
    args = ap.parse_args()
    a, b = (int(x) for x in args.seeds.split("-"))
    at_start = machine()
    res = run(list(range(a, b + 1)))
    lines = [
        "| variant | demos | DTW-RMSE (rad) | time-norm. RMSE (rad) | DBA cells | DBA CPU s |",
        "|---|---|---|---|---|---|",
    ]
    for n in (4, 10):
        ref = res[("exact", n)]
        for name in VARIANTS:
            r = res[(name, n)]
            lines.append(
                f"| {name} | {n} | {r['dtw']:.4f} ({r['dtw'] / ref['dtw'] - 1:+.1%}) | "
                f"{r['tn']:.4f} ({r['tn'] / ref['tn'] - 1:+.1%}) | {r['cells']:.3g} | "
                f"{r['cpu']:.3f} |"
            )
    text = (
        f"Measured with `{command()}` ({at_start} at the start; {machine()} at the end); "
        f"means over the seeds {args.seeds}, the bracket against *exact*.\n\n" + "\n".join(lines)
    )
    print(text)
    if args.write:
        write_section(
            "dba-resolution",
            "Multi-resolution DBA, measured",
            text,
            doc=REPO / "docs" / "learning.md",
        )


if __name__ == "__main__":
    main()
