"""The learning experiment (baxter_tutor/study/learning_experiment.py) on a small cohort, in
process.

Real parts: the bundled cohort's first 3 experts, the real DBA pipeline, the real dialogue
and the oracle. The t-test is recomputed here with scipy from the per-expert figures.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner
from scipy import stats

from baxter_tutor.cli import main
from baxter_tutor.data import gold_trajectory
from baxter_tutor.study.experts import cohort
from baxter_tutor.study.learning_experiment import (
    METRICS,
    paired_test,
    run_learning_experiment,
    write_results,
)


@pytest.fixture(scope="module")
def small():
    return run_learning_experiment(cohort()[:3])


def test_runs_three_experts_and_scores_both_definitions(small):
    assert len(small.experts) == 3
    gold = gold_trajectory()
    for e in small.experts:
        assert e.n_demos == 4 and e.n_segments > 0
        for m in METRICS:
            assert 0 < e.dba[m] < 1 and 0 < e.projected[m] < 1 and 0 <= e.semantic[m] < 1
        assert e.dba != e.projected  # DBA alone is not the projected motion
        # every asked segment got exactly one verdict, and no gold input is lost: each is
        # carried by a kept or re-demonstrated segment (several may share one, merged)
        assert sum(e.verdicts.values()) == e.n_segments - e.skipped
        carried = {k for d in e.decisions if d["verdict"] != "unimportant" for k in d["inputs"]}
        assert carried == set(range(9))
        assert 5 <= e.gold_labels_found <= 9
        assert e.semantic_duration > 0.5 * gold.duration


@pytest.mark.parametrize(
    ("prefix", "first", "second"),
    [("", "dba", "semantic"), ("projected_vs_semantic/", "projected", "semantic"),
     ("dba_vs_projected/", "dba", "projected")],
)  # fmt: skip
def test_t_tests_recomputed_with_scipy(small, prefix, first, second):
    for m in METRICS:
        a = [getattr(e, first)[m] for e in small.experts]
        b = [getattr(e, second)[m] for e in small.experts]
        want = stats.ttest_rel(a, b)
        got = small.tests[prefix + m]
        assert got["t"] == pytest.approx(float(want.statistic), rel=1e-12)
        assert got["p"] == pytest.approx(float(want.pvalue), rel=1e-12)
        assert got["n"] == 3
        assert got["mean_difference"] == pytest.approx(np.mean(np.subtract(a, b)))
        assert got["semantic_better"] == sum(y < x for x, y in zip(a, b, strict=True))


def test_dba_alone_is_the_unprojected_average():
    from baxter_tutor.learning.pipeline import learn_motion
    from baxter_tutor.study.learning_experiment import learn_both

    demos = cohort()[0].trajectories
    dba, projected = learn_both(demos)
    raw = learn_motion(demos, project=False)
    assert dba.allclose(raw.trajectory)
    assert projected.trajectory.allclose(learn_motion(demos).trajectory)


def test_a_tiny_sweep_over_skill_and_error_rate(tmp_path):
    from baxter_tutor.study.learning_experiment import plot_sweep, run_sweep

    sweep = run_sweep(skills=(0.6,), scales=(0.5, 2.0), n_experts=2, n_demos=2, seed=1)
    cells = sweep["cells"]
    assert [(c["skill"], c["error_scale"]) for c in cells] == [(0.6, 0.5), (0.6, 2.0)]
    for c in cells:
        assert c["n"] == 2
        for method in ("dba", "projected", "semantic"):
            assert 0 < c["mean"][method]["dtw"] < 1
        d, sm = c["mean"]["dba"]["dtw"], c["mean"]["semantic"]["dtw"]
        assert c["semantic_vs_dba"]["dtw"] == pytest.approx(sm / d - 1)
        assert c["tests"]["dtw"]["n"] == 2
    pooled = sweep["pooled"]["dtw"]
    assert pooled["n"] == 4
    want = stats.ttest_rel(
        [e["dba"] for c in cells for e in c["experts"]],
        [e["semantic"] for c in cells for e in c["experts"]],
    )
    assert pooled["p"] == pytest.approx(float(want.pvalue), rel=1e-12)
    # more errors in the demonstrations: DBA alone is further from the gold
    assert cells[1]["mean"]["dba"]["dtw"] > cells[0]["mean"]["dba"]["dtw"]
    png = plot_sweep(sweep, tmp_path / "sweep.png")
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_paired_test_direction_and_degenerate_cases():
    r = paired_test([0.3, 0.4, 0.5, 0.45], [0.1, 0.15, 0.1, 0.2])
    assert r["t"] > 0 and r["p"] < 0.05 and r["semantic_better"] == 4
    assert math.isnan(paired_test([0.3], [0.1])["p"])
    assert math.isnan(paired_test([0.3, 0.4], [0.2, 0.3])["t"])  # constant difference
    with pytest.raises(ValueError):
        paired_test([0.1, 0.2], [0.1])


def test_json_and_png(small, tmp_path):
    js, png = write_results(small, tmp_path / "out")
    data = json.loads(js.read_text())
    assert data["experiment"] == "learning" and data["n_experts"] == 3
    assert set(data["tests"]) >= set(METRICS)
    e0 = data["experts"][0]
    assert set(e0["rmse"]["dba"]) == set(METRICS) == set(e0["rmse"]["semantic"])
    assert set(e0["rmse"]["dba_projected"]) == set(METRICS)
    assert e0["decisions"] and {d["verdict"] for d in e0["decisions"]} <= {
        "label",
        "continue",
        "redo",
        "unimportant",
    }
    head = png.read_bytes()[:8]
    assert head == b"\x89PNG\r\n\x1a\n" and png.stat().st_size < 150_000


def test_cli_runs_two_experts(tmp_path):
    out = tmp_path / "res"
    r = CliRunner().invoke(main, ["experiment", "learning", "--experts", "2", "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert "Paired t-tests" in r.output.replace("\n", " ") and "DBA alone" in r.output
    data = json.loads((out / "results.json").read_text())
    assert data["n_experts"] == 2
    assert (out / "learning-experiment.png").exists()
