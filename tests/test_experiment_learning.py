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
            assert 0 < e.dba[m] < 1 and 0 <= e.semantic[m] < 1
        # every asked segment got exactly one verdict, and no gold input is lost: each is
        # carried by a kept or re-demonstrated segment (several may share one, merged)
        assert sum(e.verdicts.values()) == e.n_segments - e.skipped
        carried = {k for d in e.decisions if d["verdict"] != "unimportant" for k in d["inputs"]}
        assert carried == set(range(9))
        assert 5 <= e.gold_labels_found <= 9
        assert e.semantic_duration > 0.5 * gold.duration


def test_t_test_recomputed_with_scipy(small):
    for m in METRICS:
        a = [e.dba[m] for e in small.experts]
        b = [e.semantic[m] for e in small.experts]
        want = stats.ttest_rel(a, b)
        got = small.tests[m]
        assert got["t"] == pytest.approx(float(want.statistic), rel=1e-12)
        assert got["p"] == pytest.approx(float(want.pvalue), rel=1e-12)
        assert got["n"] == 3
        assert got["mean_difference"] == pytest.approx(np.mean(np.subtract(a, b)))
        assert got["semantic_better"] == sum(y < x for x, y in zip(a, b, strict=True))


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
    assert e0["decisions"] and {d["verdict"] for d in e0["decisions"]} <= {
        "label",
        "redo",
        "unimportant",
    }
    head = png.read_bytes()[:8]
    assert head == b"\x89PNG\r\n\x1a\n" and png.stat().st_size < 150_000


def test_cli_runs_two_experts(tmp_path):
    out = tmp_path / "res"
    r = CliRunner().invoke(main, ["experiment", "learning", "--experts", "2", "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert "Paired t-test" in r.output and "DTW" in r.output
    data = json.loads((out / "results.json").read_text())
    assert data["n_experts"] == 2
    assert (out / "learning-experiment.png").exists()
