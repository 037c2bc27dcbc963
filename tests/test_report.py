"""``baxter-tutor report``: the study table, tests and figures over a folder of sessions."""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pytest
from click.testing import CliRunner
from scipy import stats

from baxter_tutor.cli import main
from baxter_tutor.session.novice import load_expert_task
from baxter_tutor.study.novices import SimulatedNovice
from baxter_tutor.study.report import FIGURES, build_report
from baxter_tutor.study.stats import COLUMNS, read_tidy_csv
from baxter_tutor.study.teaching import (
    STUDY_START,
    _Clock,
    make_expert_session,
    simulate_participant,
)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    root = tmp_path_factory.mktemp("study")
    make_expert_session(root)
    people = [("semantic", "S1", 2), ("semantic", "S2", 3), ("semantic", "S3", 4)]
    people += [("control", "C1", 2), ("control", "C2", 4), ("control", "C3", 5)]
    start = load_expert_task("expert-default", root).reference.positions[0]
    for i, (cond, pid, prof) in enumerate(people):
        nov = SimulatedNovice(pid, prof, 3, start_pose=start)
        simulate_participant(
            root, nov, cond, _Clock(STUDY_START), practice_rounds=1, gap_days=2.0 + i / 4
        )
    # a folder that is not a session, and a novice session whose journal was damaged
    (root / "broken").mkdir()
    (root / "broken" / "meta.json").write_text("{not json")
    shutil.copytree(root / "novice-S1", root / "novice-bad")
    (root / "novice-bad" / "scores.json").unlink()
    journal = root / "novice-bad" / "journal.jsonl"
    lines = journal.read_text().splitlines(keepends=True)
    journal.write_text('{"seq": 1, "type": "answer"}\n' + "".join(lines[1:]))
    return root


def test_report_table_groups_and_welch_recomputed(folder, tmp_path):
    out = tmp_path / "out"
    res = build_report(folder, out)
    skipped = dict(res.problems)
    assert set(skipped) == {"broken", "novice-bad"}
    assert "journal" in skipped["novice-bad"]
    assert res.study.n == {"semantic": 3, "control": 3}
    rows = read_tidy_csv(out / "study.csv")
    assert len(rows) == 12
    header = (out / "study.csv").read_text().splitlines()[0].split(",")
    assert header[: len(COLUMNS)] == list(COLUMNS)
    subtask_cols = [c for c in header if c.startswith("rmse_dtw__")]
    assert len(subtask_cols) == 9 and "rmse_dtw__salute outward" in subtask_cols
    ret = [r for r in rows if r["session"] == "retention"]
    assert all(2.0 <= r["retention_gap_days"] <= 3.5 for r in ret)
    assert all(math.isnan(r["retention_gap_days"]) for r in rows if r["session"] == "day1")
    # Welch's t-test, recomputed independently from the CSV with scipy
    doc = json.loads((out / "report.json").read_text())
    for session in ("day1", "retention"):
        a = [
            r["rmse_dtw"] for r in rows if r["session"] == session and r["condition"] == "semantic"
        ]
        b = [r["rmse_dtw"] for r in rows if r["session"] == session and r["condition"] == "control"]
        want = stats.ttest_ind(a, b, equal_var=False)
        got = doc["welch"][session]["rmse_dtw"]
        assert got["p"] == pytest.approx(want.pvalue, rel=1e-12)
        assert got["t"] == pytest.approx(want.statistic, rel=1e-12)
        summ = doc["summary"][session]["rmse_dtw"]["semantic"]
        assert summ["n"] == 3 and summ["mean"] == pytest.approx(np.mean(a))
        assert summ["sd"] == pytest.approx(np.std(a, ddof=1))
        assert doc["ancova"][session]["rmse_dtw"]["n"] == 6
        assert math.isfinite(doc["ancova"][session]["rmse_dtw"]["p_condition"])
    assert doc["expert"]["rmse_dtw"]["n"] == 1
    assert doc["replays"]["summary"]["semantic"]["n"] == 3
    for name in FIGURES.values():
        png = out / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000
    # the day-1 watching time per group is in the report (control watched whole replays)
    watched = doc["watched_seconds"]["summary"]
    assert watched["control"]["mean"] > watched["semantic"]["mean"] > 0


def test_report_command_json_and_tables(folder):
    runner = CliRunner()
    res = runner.invoke(main, ["report", str(folder), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["n"] == {"semantic": 3, "control": 3}
    assert {p["session"] for p in doc["problems"]} == {"broken", "novice-bad"}
    assert "skipped session 'broken'" in res.stderr
    res = runner.invoke(main, ["report", str(folder)])
    assert res.exit_code == 0
    assert "Retention (no demonstration)" in res.stdout and "Welch" in res.stdout
    assert "Experts: learned (DBA + projection) against semantic" in res.stdout
