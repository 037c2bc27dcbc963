"""RMSE against the gold: our learned motion and tslearn's DBA over several simulated experts.

Run: ``.venv/bin/python benchmarks/bench_rmse_seeds.py [--seeds 31-38] [--write]``
(``--rows FILE`` rebuilds the table from the JSON lines an earlier run printed).

``bench_learning.py`` compares ours with tslearn's ``dtw_barycenter_averaging`` (default
settings) on one simulated expert (skill 0.4, seed 31). One expert is one sample: here the
same comparison runs for several seeds of that expert, 4 and 10 demonstrations each, with
both RMSE definitions (docs/metrics.md), tslearn from its default start and from the medoid
demonstration (the start the issue prescribes, which ours uses). ``--write`` puts the table
in the "RMSE over several experts" part of docs/performance.md.
"""

from __future__ import annotations

import json
import re
import sys
import warnings
from pathlib import Path

import numpy as np

from baxter_tutor.learning.metrics import dtw_rmse

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

SKILL = 0.4


def demos_for(seed: int, n: int):
    from baxter_tutor.data import gold_trajectory, load_gold_script
    from baxter_tutor.learning.segmentation import uniform
    from baxter_tutor.study.experts import simulate_expert

    demos = simulate_expert(load_gold_script(), n_demos=n, skill=SKILL, seed=seed)
    return [uniform(d.trajectory.relative()) for d in demos], gold_trajectory().arm("left")


def one(seed: int, n: int) -> dict:
    from tslearn.barycenters import dtw_barycenter_averaging

    from baxter_tutor.learning.pipeline import learn_motion
    from baxter_tutor.robot.trajectory import Trajectory

    demos, gold = demos_for(seed, n)
    lm = learn_motion(demos)
    X = [d.positions for d in demos]
    out = {"seed": seed, "n": n, "segments": len(lm.segments)}
    cands = {
        "ours": lm.trajectory.positions,
        "tslearn": dtw_barycenter_averaging(X),
        "tslearn_medoid": dtw_barycenter_averaging(X, init_barycenter=X[lm.medoid]),
    }
    for name, q in cands.items():
        L = Trajectory(np.arange(len(q)) / 100, q, demos[0].joint_names)
        out[name] = {"dtw": float(dtw_rmse(L, gold)), "tn": float(L.rmse(gold)), "len": len(q)}
    return out


def table(rows: list[dict]) -> str:
    from scipy.stats import ttest_rel

    head = (
        "| demos | seed | DTW-RMSE ours | tslearn | tslearn from the medoid | "
        "time-norm. ours | tslearn | tslearn from the medoid | segments of L (gold 19) |\n"
        + "|---|"
        * 9
    )
    lines = [head.replace("||", "|")]
    for r in rows:
        o, t, m = r["ours"], r["tslearn"], r["tslearn_medoid"]
        lines.append(
            f"| {r['n']} | {r['seed']} | {o['dtw']:.4f} | {t['dtw']:.4f} | {m['dtw']:.4f} | "
            f"{o['tn']:.4f} | {t['tn']:.4f} | {m['tn']:.4f} | {r['segments']} |"
        )
    summary = []
    for n in sorted({r["n"] for r in rows}):
        rs = [r for r in rows if r["n"] == n]
        k = len(rs)
        wins_t = sum(r["ours"]["dtw"] <= r["tslearn"]["dtw"] for r in rs)
        wins_m = sum(r["ours"]["dtw"] <= r["tslearn_medoid"]["dtw"] for r in rs)
        wins_tn = sum(r["ours"]["tn"] <= r["tslearn"]["tn"] for r in rs)
        ratio = np.mean([r["ours"]["dtw"] / r["tslearn"]["dtw"] for r in rs])
        p_dtw = ttest_rel([r["ours"]["dtw"] for r in rs], [r["tslearn"]["dtw"] for r in rs]).pvalue
        summary.append(
            f"* {n} demonstrations, {k} experts: DTW-RMSE ours <= tslearn's on {wins_t}/{k} "
            f"(mean ratio {ratio:.3f}; paired t-test of the two, two-sided p = {p_dtw:.2f}), "
            f"<= tslearn's from the medoid on {wins_m}/{k}; "
            f"time-normalised RMSE ours <= tslearn's on {wins_tn}/{k}; mean DTW-RMSE "
            f"{np.mean([r['ours']['dtw'] for r in rs]):.4f} vs "
            f"{np.mean([r['tslearn']['dtw'] for r in rs]):.4f} (tslearn), mean "
            f"time-normalised {np.mean([r['ours']['tn'] for r in rs]):.4f} vs "
            f"{np.mean([r['tslearn']['tn'] for r in rs]):.4f}"
        )
    return "\n".join(lines) + "\n\n" + "\n".join(summary) + "\n"


def main() -> None:
    warnings.filterwarnings("ignore")
    spec = "31-38"
    if "--seeds" in sys.argv:
        spec = sys.argv[sys.argv.index("--seeds") + 1]
    a, b = (int(x) for x in spec.split("-"))
    rows = []
    if "--rows" in sys.argv:  # rebuild the table from the JSON lines of an earlier run
        src = Path(sys.argv[sys.argv.index("--rows") + 1]).read_text().splitlines()
        rows = [json.loads(line) for line in src if line.startswith("{")]
    else:
        for n in (4, 10):
            for seed in range(a, b + 1):
                r = one(seed, n)
                print(json.dumps(r), flush=True)
                rows.append(r)
    text = table(rows)
    print(text)
    if "--write" in sys.argv:
        perf = REPO / "docs" / "performance.md"
        body = perf.read_text()
        start, end = "<!-- bench:rmse-seeds -->", "<!-- /bench:rmse-seeds -->"
        cmd = f".venv/bin/python benchmarks/bench_rmse_seeds.py --seeds {spec} --write"
        block = (
            f"{start}\nMeasured with `{cmd}` (simulated expert of skill {SKILL}, seeds "
            f"{spec}; RMSE in rad against the gold).\n\n{text}{end}"
        )
        if start in body:
            body = re.sub(
                re.escape(start) + ".*?" + re.escape(end), lambda _: block, body, flags=re.S
            )
        else:
            head = "## Learning: RMSE over several experts"
            body = body.rstrip("\n") + f"\n\n{head}\n\n{block}\n"
        perf.write_text(body)


if __name__ == "__main__":
    main()
