"""``baxter-tutor experiment teaching``: the simulated study through real novice sessions,
the one-model rule (the condition label alone changes nothing, in memory and through the
sessions and report that give the published figures; people are drawn without regard to
their group), the printed protocol and assumptions, the power analysis."""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pytest
from click.testing import CliRunner
from scipy import stats

from baxter_tutor.cli import main
from baxter_tutor.session import Journal, list_sessions
from baxter_tutor.session.novice import load_expert_task
from baxter_tutor.study import power, teaching
from baxter_tutor.study.novices import DEFAULT_MODEL, POOLED_PROFICIENCY, SimulatedNovice
from baxter_tutor.study.report import FIGURES
from baxter_tutor.study.teaching import (
    Person,
    draw_people,
    make_expert_session,
    run_teaching_experiment,
    simulate_pool,
)
from baxter_tutor.tutoring import machine

FEEDBACK = ("practice-feedback",)


@pytest.fixture(scope="module")
def expert_root(tmp_path_factory):
    root = tmp_path_factory.mktemp("teach")
    make_expert_session(root)
    return root


@pytest.fixture(scope="module")
def task(expert_root):
    return load_expert_task("expert-default", expert_root)


def _strip(rows):
    """The rows without the condition label (NaN as None, so equal rows compare equal)."""
    return [
        {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items()
         if k != "condition"}
        for r in rows
    ]  # fmt: skip


#: Both ways round: (the material shown, the label it is shown under).
DIRECTIONS = [("semantic", "control"), ("control", "semantic")]
CONDITIONS = ("semantic", "control")


def _person(condition):
    """The swap tests' participant: the protocol's longest gap (5 days), where recall is
    least certain, so that a change to memory, replays or instructions shows in the scores."""
    return Person(0, condition, "X01", 3, 5.0)


@pytest.mark.parametrize(("shown", "label"), DIRECTIONS)
def test_the_condition_label_alone_changes_nothing_in_memory(task, monkeypatch, shown, label):
    """The power pool's path (simulate_pool): the same presented material under the other
    condition's label gives the same novice behaviour and scores; other material gives
    other behaviour."""
    reference = simulate_pool(task, [_person(shown)], seed=4, practice_rounds=1)
    other = simulate_pool(task, [_person(label)], seed=4, practice_rounds=1)
    assert reference[0]["watched_s"] != other[0]["watched_s"]  # other material
    monkeypatch.setitem(machine.PRESENTATIONS, label, machine.PRESENTATIONS[shown])
    relabelled = simulate_pool(task, [_person(label)], seed=4, practice_rounds=1)
    assert [r["condition"] for r in relabelled] == [label, label]
    assert _strip(relabelled) == _strip(reference)


def _spy(monkeypatch):
    """Record what every simulated novice is built with (``teaching._novice``, which
    ``_run_one`` calls) and count the practice-feedback paths: the machine's feedback
    sentence and the novice's judgement of an offered replay."""
    seen = {"novice": [], "feedback": 0, "wants": 0}
    build = teaching._novice

    def novice(person, seed, start_pose, model):
        seen["novice"].append((person.participant, person.proficiency, seed, model))
        return build(person, seed, start_pose, model)

    def counted(cls, name, key):
        real = getattr(cls, name)

        def wrapper(self, *a, **kw):
            seen[key] += 1
            return real(self, *a, **kw)

        monkeypatch.setattr(cls, name, wrapper)

    monkeypatch.setattr(teaching, "_novice", novice)
    counted(machine.NoviceTutoring, "_feedback", "feedback")
    counted(SimulatedNovice, "wants", "wants")
    return seen


def _reported(expert_root, root, person, strategies):
    """A one-person study run the way the published figures are made:
    run_teaching_experiment (through _run_one, real sessions on disk, build_report)."""
    shutil.copytree(expert_root / "expert-default", root / "expert-default")
    run = run_teaching_experiment(
        root, people=[person], seed=4, practice_rounds=1, strategies=strategies, workers=1
    )
    assert run.settings["n_semantic"] + run.settings["n_control"] == 1
    return run


@pytest.mark.parametrize("strategies", [(), FEEDBACK], ids=["no-feedback", "feedback"])
def test_the_reported_outcome_follows_what_was_presented_not_the_label(
    expert_root, tmp_path, monkeypatch, strategies
):
    """Through _run_one, both ways round, with and without the feedback strategy: a person
    shown one condition's material under the other condition's label gets the same sessions,
    scores and report rows as under its own label, while the two materials give different
    rows; every novice is built with the same parameters whatever its condition. Whatever the
    study keys on the condition besides the material (the novice's parameters, its draw, the
    lines it is given) would show here."""
    seen = _spy(monkeypatch)
    own = {c: _reported(expert_root, tmp_path / c, _person(c), strategies) for c in CONDITIONS}
    for c in CONDITIONS:
        assert [r["condition"] for r in own[c].report.rows] == [c, c]
    assert _strip(own["semantic"].report.rows) != _strip(own["control"].report.rows)
    for shown, label in DIRECTIONS:
        with monkeypatch.context() as m:
            m.setitem(machine.PRESENTATIONS, label, machine.PRESENTATIONS[shown])
            swapped = _reported(
                expert_root, tmp_path / f"{shown}-as-{label}", _person(label), strategies
            )
        assert [r["condition"] for r in swapped.report.rows] == [label, label]
        assert _strip(swapped.report.rows) == _strip(own[shown].report.rows)
    assert len(seen["novice"]) == 4 and all(n == seen["novice"][0] for n in seen["novice"])
    assert seen["novice"][0][3] == DEFAULT_MODEL
    # the strategy: off, no feedback path runs at all; on, it runs for every practice attempt
    # (4 runs x 1 round; a session replaying its journal runs it again) and the printed
    # protocol says what the model assumes of it
    steps = {a["name"]: a for a in own["control"].protocol}
    attempts = [
        a
        for c in CONDITIONS
        for a in json.loads((tmp_path / c / "novice-X01" / "scores.json").read_text())["practice"]
    ]
    assert len(attempts) == 2
    if not strategies:
        assert seen["feedback"] == seen["wants"] == 0
        assert all(a["feedback"] is None and a["replay_offered"] is None for a in attempts)
        assert steps["strategies"]["value"] == "none"
        assert steps["feedback_use"]["value"] == "none (strategy off)"
        assert "nothing reaches the novice" in steps["feedback_use"]["source"]
    else:
        assert seen["feedback"] >= 4
        assert all(a["feedback"] for a in attempts)
        assert steps["strategies"]["value"] == "practice-feedback"
        assert steps["feedback_use"]["value"] == "only as the offered replay"
        assert steps["feedback_use"]["source"].startswith("assumption: the model never reads")


def test_the_feedback_strategy_off_is_inert_in_the_power_pool(task, monkeypatch):
    """The in-memory path (simulate_pool, the power analysis): with the strategy off the
    feedback sentence is never made and no offered replay is judged, for either group."""
    seen = _spy(monkeypatch)
    people = [_person("semantic"), Person(1, "control", "X02", 3, 5.0)]
    simulate_pool(task, people, seed=4, practice_rounds=2)
    assert seen["feedback"] == seen["wants"] == 0 and len(seen["novice"]) == 2


def test_the_draw_of_people_does_not_depend_on_the_condition():
    """The k-th person's proficiency and retention gap are the same whichever group they
    are in, and both groups come from the paper's pooled population (2.80)."""

    def traits(people):
        return [(p.proficiency, p.gap_days) for p in people]

    mixed = draw_people(30, 30, seed=3)
    assert [p.condition for p in mixed] == ["semantic"] * 30 + ["control"] * 30
    assert traits(mixed) == traits(draw_people(60, 0, seed=3)) == traits(draw_people(0, 60, 3))
    many = draw_people(1500, 1500, seed=1)
    for group in ("semantic", "control"):
        mean = np.mean([p.proficiency for p in many if p.condition == group])
        assert mean == pytest.approx(POOLED_PROFICIENCY, abs=0.06)
    assert all(2.0 <= p.gap_days <= 5.0 for p in many)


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


def test_teaching_experiment_3_plus_3_with_power(tmp_path, monkeypatch):
    pooled = []
    pool = teaching.simulate_pool

    def spy_pool(task, people, **kw):
        pooled.append((len(people), kw))
        return pool(task, people, **kw)

    monkeypatch.setattr(teaching, "simulate_pool", spy_pool)
    out = tmp_path / "out"
    args = ["experiment", "teaching", "--semantic", "3", "--control", "3", "--out", str(out)]
    args += ["--workers", "1", "--seed", "5", "--power-reps", "100", "--effect", "0.2"]
    args += ["--practice-rounds", "2"]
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
    # the protocol and its standing assumptions beside the model's, everywhere
    steps = {a["name"]: a for a in doc["protocol"]}
    assert set(steps) >= {"practice_rounds", "retention_gap", "session_clock", "proficiency"}
    assert steps["practice_rounds"]["value"] == 2 == doc["settings"]["practice_rounds"]
    assert steps["task"]["value"] == "Hello, please (scored against gold.ctl)"
    assert steps["retention_gap"]["value"] == "uniform 2 to 5 days"
    assert steps["session_clock"]["value"] == "30 s per replay, 3 min per attempt"
    assert "2.80, both groups" in steps["proficiency"]["value"]
    assert steps["strategies"]["value"] == "none"
    assert steps["feedback_use"]["value"] == "none (strategy off)"
    assert "retention labels add no cue" in steps["notes_at_hand"]["source"]
    for name in FIGURES.values():
        assert (out / name).read_bytes()[:4] == b"\x89PNG"
    saved = json.loads((out / "report.json").read_text())
    assert saved["simulated"] is True
    assert saved["simulation"]["assumptions"] == doc["assumptions"]
    assert saved["simulation"]["protocol"] == doc["protocol"]
    marker = json.loads((out / "sessions" / "simulation.json").read_text())
    assert marker["protocol"] == doc["protocol"]
    # a later `baxter-tutor report` on the sessions still says they are simulated, and how
    rep = CliRunner().invoke(main, ["report", str(out / "sessions")])
    assert rep.exit_code == 0 and "every novice here is simulated" in rep.stdout
    assert "notes_at_hand" in rep.stdout and "session_clock" in rep.stdout
    power_doc = json.loads((out / "power.json").read_text())
    assert power_doc["power"]["n"] == [3, 3] and power_doc["protocol"] == doc["protocol"]
    # the participants really went through sessions: journals with their replays
    infos = {i.name: i for i in list_sessions(out / "sessions")}
    assert infos["expert-default"].kind == "expert" and infos["expert-default"].state == "finished"
    novices = [i for i in infos.values() if i.kind == "novice"]
    assert len(novices) == 12 and all(i.state == "finished" for i in novices)
    recs = Journal.read(out / "sessions" / "novice-C01" / "journal.jsonl").records
    texts = [r["text"] for r in recs if r["type"] == "answer"]
    assert all(t == "replay" for t in texts if t.startswith("replay"))  # whole-task replays
    assert sum(1 for r in recs if r["type"] == "demonstration") == 3  # 2 practice + perform
    sem = Journal.read(out / "sessions" / "novice-S01" / "journal.jsonl").records
    assert all(
        r["text"].split()[1].isdigit()
        for r in sem
        if r["type"] == "answer" and r["text"].startswith("replay")
    )
    # the table output says what it is
    plain = CliRunner(env={"COLUMNS": "200"}).invoke(
        main, ["experiment", "teaching", "--semantic", "1", "--control", "1", "--workers", "1",
               "--power-reps", "50", "--practice-rounds", "1", "--power-pool", "1"],
    )  # fmt: skip
    assert plain.exit_code == 0, plain.output
    # the power pool's extra people go through the same protocol as the study's
    assert [(n, kw["practice_rounds"], kw["strategies"]) for n, kw in pooled] == [(2, 1, [])]
    assert "cannot confirm the paper" in plain.stdout and "cue_strength" in plain.stdout
    assert "Simulated study protocol" in plain.stdout and "notes_at_hand" in plain.stdout
    # the proficiency assumption, one population at the paper's pooled mean, in the table
    line = next(ln for ln in plain.stdout.splitlines() if "proficiency" in ln and "Binom" in ln)
    assert "1 + Binomial(4, 0.451), mean 2.80, both groups" in line
    # no per-group draw of proficiency: the option is gone
    mirrored = CliRunner().invoke(
        main, ["experiment", "teaching", "--semantic", "1", "--control", "1",
               "--mirror-paper-proficiency"],
    )  # fmt: skip
    assert mirrored.exit_code == 2 and "No such option" in mirrored.output
    # the same folder cannot be filled twice
    again = CliRunner().invoke(
        main, ["experiment", "teaching", "--semantic", "1", "--control", "1", "--out", str(out)]
    )
    assert again.exit_code == 2 and "already holds simulated participants" in again.output


def test_power_analysis_with_the_papers_p_reports_the_effect_and_its_n():
    """``--paper-effects`` (``power_analysis(paper_p=PAPER_P)``): per session the effect that
    gives the median simulated study the paper's p, the power there, and the n for 0.8 power
    at that effect, each recomputed here from the same groups."""
    rng = np.random.default_rng(1)
    rows = [
        {"session": s, "condition": c, "rmse_dtw": float(v)}
        for s in ("day1", "retention")
        for c in ("semantic", "control")
        for v in rng.normal(0.3, 0.08, 30).clip(0.01)
    ]
    pa = power.power_analysis(rows, paper_p=power.PAPER_P, reps=300, seed=3)
    for session, paper in power.PAPER_P.items():
        block = pa.sessions[session]["paper_effect"]
        assert block["paper_p"] == paper
        assert block["median_p"] == pytest.approx(paper, abs=0.04)
        sem, ctl = power._groups(rows, session, "rmse_dtw")
        e = block["effect"]
        assert e == power.effect_for_median_p(sem, ctl, paper, reps=300, seed=3)
        assert block["n_for_power"] == power.n_for_power(sem, ctl, effect=e, reps=300, seed=3)
        ps = power.simulated_studies(sem, ctl, effect=e, reps=300, seed=3)
        assert block["power"] == pytest.approx(float(np.mean(ps < 0.05)))
    # the smaller p of retention needs the larger effect
    assert abs(pa.sessions["retention"]["paper_effect"]["effect"]) > abs(
        pa.sessions["day1"]["paper_effect"]["effect"]
    )
