"""``baxter-tutor experiment teaching``: the simulated study through real novice sessions."""

from __future__ import annotations

import json

from click.testing import CliRunner

from baxter_tutor.cli import main
from baxter_tutor.session import Journal, list_sessions
from baxter_tutor.study.report import FIGURES


def test_teaching_experiment_3_plus_3(tmp_path):
    out = tmp_path / "out"
    res = CliRunner().invoke(
        main,
        [
            "experiment",
            "teaching",
            "--semantic",
            "3",
            "--control",
            "3",
            "--out",
            str(out),
            "--workers",
            "1",
            "--seed",
            "5",
            "--json",
        ],
    )
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["n"] == {"semantic": 3, "control": 3}
    assert doc["settings"]["n_semantic"] == 3 and doc["problems"] == []
    for session in ("day1", "retention"):
        assert doc["welch"][session]["rmse_dtw"]["n_semantic"] == 3
    assert doc["retention_gap_days"]["semantic"]["mean"] >= 2.0
    for name in FIGURES.values():
        assert (out / name).read_bytes()[:4] == b"\x89PNG"
    assert (out / "study.csv").exists() and (out / "report.json").exists()
    # the participants really went through sessions: journals with their replays
    infos = {i.name: i for i in list_sessions(out / "sessions")}
    assert infos["expert-default"].kind == "expert" and infos["expert-default"].state == "finished"
    novices = [i for i in infos.values() if i.kind == "novice"]
    assert len(novices) == 12 and all(i.state == "finished" for i in novices)
    recs = Journal.read(out / "sessions" / "novice-C01" / "journal.jsonl").records
    replays = sum(1 for r in recs if r["type"] == "answer" and r["text"].startswith("replay"))
    assert replays > 0
    assert sum(1 for r in recs if r["type"] == "demonstration") == 4  # 3 practice + perform
    # the same folder cannot be filled twice
    again = CliRunner().invoke(
        main, ["experiment", "teaching", "--semantic", "1", "--control", "1", "--out", str(out)]
    )
    assert again.exit_code == 2 and "already holds simulated participants" in again.output
