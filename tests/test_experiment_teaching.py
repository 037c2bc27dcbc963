"""``baxter-tutor experiment teaching``: the simulated study through real novice sessions,
the one-model rule (the condition label alone changes nothing), the power analysis."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner
from scipy import stats

from baxter_tutor.cli import main
from baxter_tutor.session import Journal, list_sessions
from baxter_tutor.session.novice import load_expert_task
from baxter_tutor.study import power
from baxter_tutor.study.report import FIGURES
from baxter_tutor.study.teaching import Person, make_expert_session, simulate_pool
from baxter_tutor.tutoring import machine


@pytest.fixture(scope="module")
def task(tmp_path_factory):
    root = tmp_path_factory.mktemp("teach")
    make_expert_session(root)
    return load_expert_task("expert-default", root)


def _strip(rows):
    """The rows without the condition label (NaN as None, so equal rows compare equal)."""
    return [
        {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items()
         if k != "condition"}
        for r in rows
    ]  # fmt: skip


def test_the_condition_label_alone_changes_nothing(task, monkeypatch):
    """The same presented material under the other condition's label gives the same
    novice behaviour and scores; other material gives other behaviour."""
    sem = [Person(0, "semantic", "X01", 3, 3.0)]
    ctl = [Person(0, "control", "X01", 3, 3.0)]
    as_semantic = simulate_pool(task, sem, seed=4, practice_rounds=1)
    as_control = simulate_pool(task, ctl, seed=4, practice_rounds=1)
    assert as_semantic[0]["watched_s"] != as_control[0]["watched_s"]  # other material
    # now the control label presents exactly the semantic material
    monkeypatch.setitem(machine.PRESENTATIONS, "control", machine.PRESENTATIONS["semantic"])
    relabelled = simulate_pool(task, ctl, seed=4, practice_rounds=1)
    assert [r["condition"] for r in relabelled] == ["control", "control"]
    assert _strip(relabelled) == _strip(as_semantic)


def test_power_analysis_resamples_welch_and_finds_n():
    rng = np.random.default_rng(0)
    sem = rng.normal(0.4, 0.1, 60).clip(0.01)
    ctl = rng.normal(0.4, 0.1, 60).clip(0.01)
    p = power.simulated_studies(sem, ctl, effect=0.0, reps=400)
    assert p.shape == (400,) and np.all((p >= 0) & (p <= 1))
    # the vectorised Welch p equals scipy's on one study
    a, b = sem[:20], ctl[:18]
    one = power._welch_p(a[None, :], b[None, :])[0]
    assert one == pytest.approx(stats.ttest_ind(a, b, equal_var=False).pvalue, rel=1e-10)
    null = float(np.mean(p < 0.05))
    assert null < 0.15  # no effect: about alpha
    big = float(np.mean(power.simulated_studies(sem, ctl, effect=0.3, reps=400) < 0.05))
    assert big > 0.9
    n = power.n_for_power(sem, ctl, effect=0.15, reps=300)
    assert n is not None and 5 <= n <= 60
    e = power.effect_for_median_p(sem, ctl, 0.18, reps=300)
    med = np.median(power.simulated_studies(sem, ctl, effect=e, reps=300))
    assert med == pytest.approx(0.18, abs=0.03) and e > 0


def test_teaching_experiment_3_plus_3_with_power(tmp_path):
    out = tmp_path / "out"
    args = ["experiment", "teaching", "--semantic", "3", "--control", "3", "--out", str(out)]
    args += ["--workers", "1", "--seed", "5", "--power-reps", "100", "--effect", "0.2"]
    res = CliRunner().invoke(main, [*args, "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["n"] == {"semantic": 3, "control": 3}
    assert doc["settings"]["n_semantic"] == 3 and doc["problems"] == []
    assert doc["settings"]["proficiency"] == "one population"
    for session in ("day1", "retention"):
        assert doc["welch"][session]["rmse_dtw"]["n_semantic"] == 3
        block = doc["power"]["sessions"][session]
        assert block["effect"] == 0.2 and 0.0 <= block["power"] <= 1.0
        assert math.isclose(
            block["populations_p"], doc["welch"][session]["rmse_dtw"]["p"], rel_tol=1e-9
        )
    assert doc["retention_gap_days"]["semantic"]["mean"] >= 2.0
    names = {a["name"] for a in doc["assumptions"]}
    assert {"capacity", "decay", "threshold", "cue_strength"} <= names
    for name in FIGURES.values():
        assert (out / name).read_bytes()[:4] == b"\x89PNG"
    saved = json.loads((out / "report.json").read_text())
    assert saved["simulated"] is True
    assert saved["simulation"]["assumptions"] == doc["assumptions"]
    # a later `baxter-tutor report` on the sessions still says they are simulated
    rep = CliRunner().invoke(main, ["report", str(out / "sessions")])
    assert rep.exit_code == 0 and "every novice here is simulated" in rep.stdout
    assert json.loads((out / "power.json").read_text())["power"]["n"] == [3, 3]
    # the participants really went through sessions: journals with their replays
    infos = {i.name: i for i in list_sessions(out / "sessions")}
    assert infos["expert-default"].kind == "expert" and infos["expert-default"].state == "finished"
    novices = [i for i in infos.values() if i.kind == "novice"]
    assert len(novices) == 12 and all(i.state == "finished" for i in novices)
    recs = Journal.read(out / "sessions" / "novice-C01" / "journal.jsonl").records
    texts = [r["text"] for r in recs if r["type"] == "answer"]
    assert all(t == "replay" for t in texts if t.startswith("replay"))  # whole-task replays
    assert sum(1 for r in recs if r["type"] == "demonstration") == 4  # 3 practice + perform
    sem = Journal.read(out / "sessions" / "novice-S01" / "journal.jsonl").records
    assert all(
        r["text"].split()[1].isdigit()
        for r in sem
        if r["type"] == "answer" and r["text"].startswith("replay")
    )
    # the table output says what it is
    plain = CliRunner().invoke(
        main, ["experiment", "teaching", "--semantic", "1", "--control", "1", "--workers", "1",
               "--power-reps", "50"],
    )  # fmt: skip
    assert plain.exit_code == 0, plain.output
    assert "cannot confirm the paper" in plain.stdout and "cue_strength" in plain.stdout
    # the same folder cannot be filled twice
    again = CliRunner().invoke(
        main, ["experiment", "teaching", "--semantic", "1", "--control", "1", "--out", str(out)]
    )
    assert again.exit_code == 2 and "already holds simulated participants" in again.output
