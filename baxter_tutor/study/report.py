"""``baxter-tutor report SESSIONS_DIR``: the study's tables, tests and figures from saved sessions.

Reads every session in a folder: each finished novice session (day 1 or retention) gives one
tidy row (``docs/study.md``: participant, condition, proficiency, session, replays, both RMSEs,
retention gap, the DTW RMSE per subtask); each finished expert session gives two expert rows
(its learned motion ``learned.csv``, DBA + projection without the dialogue, and its semantic
motion ``semantic.csv``, both scored
against the gold standard). The statistics are :func:`baxter_tutor.study.stats.study_report`
(group mean/sd/n, Welch's t-test, the ANCOVA with proficiency, the paired expert test); the
figures are :mod:`baxter_tutor.study.plots` (Figures 2 to 4 of the paper).

A session that cannot be read is reported (``problems``) and skipped; it never stops the
report. A novice session whose scores.json lags behind its journal (a kill between the two
writes) is rebuilt by replaying its journal first, unless another process has it open.

Core code: no click, textual, pygame or pybullet (matplotlib and rich lazily).
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from baxter_tutor.common.errors import BaxterTutorError, SessionError
from baxter_tutor.learning.metrics import dtw_rmse
from baxter_tutor.study.stats import SUBTASK_PREFIX, StudyReport, study_report, write_tidy_csv

__all__ = [
    "FIGURES",
    "ReportResult",
    "build_report",
    "collect",
    "expert_rows_of",
    "novice_rows_of",
]

#: File names of the three figures written into ``--out``.
FIGURES: dict[str, str] = {
    "learning": "figure2-learning.png",
    "day1": "figure3-day1.png",
    "retention": "figure4-retention.png",
}
#: A file the simulated study leaves in its sessions folder: its people are simulated, with
#: these assumptions (``{"simulated": true, "note": ..., "assumptions": [...]}``).
SIMULATION_MARKER = "simulation.json"
TIDY_CSV = "study.csv"
EXPERT_CSV = "experts.csv"
REPORT_JSON = "report.json"


@dataclass
class ReportResult:
    """What :func:`build_report` found and wrote.

    ``rows``: tidy novice rows; ``expert_rows``: ``{participant, method, rmse_time,
    rmse_dtw}``; ``problems``: ``(session, message)`` of skipped sessions; ``unfinished``:
    names of novice/expert sessions still running (left out); ``study``: the statistics;
    ``files``: what was written.
    """

    root: Path
    rows: list[dict[str, Any]]
    expert_rows: list[dict[str, Any]]
    problems: list[tuple[str, str]]
    unfinished: list[str]
    study: StudyReport
    files: dict[str, str] = field(default_factory=dict)
    simulation: dict[str, Any] | None = None

    def to_json(self) -> dict[str, Any]:
        doc = self.study.to_json()
        if self.simulation is not None:
            doc["simulation"] = self.simulation
        doc.update(
            sessions_dir=str(self.root),
            n_rows=len(self.rows),
            n_expert_sessions=len({r["participant"] for r in self.expert_rows}),
            problems=[{"session": s, "problem": p} for s, p in self.problems],
            unfinished=list(self.unfinished),
            files=dict(self.files),
        )
        return doc


def _float(x: Any) -> float:
    return math.nan if x is None else float(x)


def novice_rows_of(scores: dict[str, Any]) -> dict[str, Any]:
    """The tidy row of a finished novice session's scores.json document."""
    perf = scores.get("performance")
    if not isinstance(perf, dict):
        raise ValueError("scores.json has no performance")
    sc = perf["score"]
    phase = scores["phase"]
    row: dict[str, Any] = {
        "participant": str(scores["participant"]),
        "condition": str(scores["condition"]),
        "proficiency": None if scores.get("proficiency") is None else int(scores["proficiency"]),
        "session": "day1" if phase == "day1" else "retention",
        "replays": int(scores.get("replays") or 0),
        "rmse_time": float(sc["rmse_time"]),
        "rmse_dtw": float(sc["rmse_dtw"]),
        "retention_gap_days": (
            _float(scores.get("retention_gap_days")) if phase == "retention" else math.nan
        ),
        "practice": float(len(scores.get("practice") or [])) if phase == "day1" else math.nan,
        "watched_s": _float(scores.get("watched_seconds")),
    }
    for st in sc["subtasks"]:
        row[f"{SUBTASK_PREFIX}{st['key']}"] = float(st["rmse"])
    return row


def expert_rows_of(folder: Any) -> list[dict[str, Any]]:
    """Learned (learned.csv: DBA + projection) and semantic (semantic.csv) against the
    session's own gold standard, both RMSEs; no rows for a session without a gold standard
    (nothing to score against). A session saved before golds were stored is scored on the
    bundled one."""
    from baxter_tutor.robot.sdk_csv import read_sdk_csv
    from baxter_tutor.session.expert import read_gold

    meta = folder.read_meta()
    side = str(meta.get("arm", "left"))
    if "gold" in meta:
        stored = read_gold(folder, side)
        if stored is None:
            return []
        gold = stored.trajectory
    else:
        from baxter_tutor.data import gold_trajectory

        gold = gold_trajectory()
    out = []
    for method, path in (("dba", folder.learned_path), ("semantic", folder.semantic_path)):
        traj = read_sdk_csv(path).arm(side)
        names = [n for n in traj.joint_names if n in gold.joint_names]
        if not names:
            raise SessionError(f"{path.name} shares no joint with the gold standard")
        a, g = traj.select(names), gold.select(names)
        out.append(
            {
                "participant": folder.name,
                "method": method,
                "rmse_time": float(a.rmse(g)),
                "rmse_dtw": float(dtw_rmse(a, g)),
            }
        )
    return out


def _fresh_scores(root: Path, name: str) -> dict[str, Any]:
    """scores.json of a novice session, rebuilt from the journal first if it lags behind."""
    from baxter_tutor.common.files import load_json
    from baxter_tutor.session.folder import SessionFolder
    from baxter_tutor.session.lock import lock_holder
    from baxter_tutor.session.novice import SCORES, NoviceSession

    folder = SessionFolder(root, name).open()
    meta = folder.read_meta()
    path = folder.path / SCORES
    doc = load_json(path) if path.exists() else None
    from baxter_tutor.session.journal import Journal

    n_records = len(Journal.read(folder.journal_path).records)
    stale = (
        not isinstance(doc, dict)
        or doc.get("journal_records") != n_records
        or (meta.get("state") == "finished" and not doc.get("finished"))
    )
    if stale and lock_holder(folder.path) is None:
        NoviceSession.open(name, root=root).close()
        doc = load_json(path)
    if not isinstance(doc, dict):
        raise SessionError("scores.json is not a JSON object")
    return doc


def collect(
    root: str | Path,
) -> tuple[list[dict[str, Any]], list[dict[str, Any]], list[tuple[str, str]], list[str]]:
    """``(rows, expert_rows, problems, unfinished)`` for every session under ``root``."""
    from baxter_tutor.session.folder import SessionFolder, list_sessions

    base = Path(root)
    if not base.is_dir():
        raise SessionError(
            f"{base} is not a folder of sessions", hint="give the folder the sessions are in"
        )
    rows: list[dict[str, Any]] = []
    experts: list[dict[str, Any]] = []
    problems: list[tuple[str, str]] = []
    unfinished: list[str] = []
    for info in list_sessions(base):
        if info.problem is not None:
            problems.append((info.name, info.problem))
            continue
        try:
            if info.kind == "novice":
                doc = _fresh_scores(base, info.name)
                if not doc.get("finished"):
                    unfinished.append(info.name)
                    continue
                rows.append(novice_rows_of(doc))
            elif info.kind == "expert":
                if info.state != "finished":
                    unfinished.append(info.name)
                    continue
                experts.extend(expert_rows_of(SessionFolder(base, info.name)))
        except BaxterTutorError as exc:
            problems.append((info.name, str(exc).splitlines()[0]))
        except (OSError, ValueError, KeyError, TypeError) as exc:
            problems.append((info.name, f"{type(exc).__name__}: {exc}"))
    rows.sort(key=lambda r: (r["participant"], r["session"]))
    return rows, experts, problems, unfinished


def _write_expert_csv(rows: list[dict[str, Any]], path: Path) -> None:
    import io

    from baxter_tutor.common.files import atomic_write_text

    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["participant", "method", "rmse_time", "rmse_dtw"])
    for r in rows:
        w.writerow([r["participant"], r["method"], repr(r["rmse_time"]), repr(r["rmse_dtw"])])
    atomic_write_text(path, buf.getvalue())


def build_report(
    root: str | Path,
    out_dir: str | Path | None = None,
    *,
    caption: str | None = None,
    extra: dict[str, Any] | None = None,
) -> ReportResult:
    """Collect the sessions under ``root``, compute the statistics, and (with ``out_dir``)
    write ``study.csv`` (the tidy table), ``experts.csv``, ``report.json`` and the figures
    (Figure 2 only when expert sessions are present; Figures 3 and 4 when there are day-1 /
    retention rows). ``caption``: a line under every figure (the simulated study's);
    ``extra``: more keys for report.json (the simulated study's assumptions)."""
    rows, experts, problems, unfinished = collect(root)
    study = study_report(rows, experts or None)
    result = ReportResult(Path(root), rows, experts, problems, unfinished, study)
    result.simulation = _simulation(Path(root))
    if caption is None and result.simulation is not None:
        caption = str(result.simulation.get("caption", ""))
    if out_dir is None:
        return result
    from baxter_tutor.study.plots import plot_day, plot_learning
    from baxter_tutor.study.stats import expert_pairs

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    result.files["tidy_csv"] = str(write_tidy_csv(rows, out / TIDY_CSV))
    if experts:
        _write_expert_csv(experts, out / EXPERT_CSV)
        result.files["experts_csv"] = str(out / EXPERT_CSV)
        _, dba, sem = expert_pairs(experts, "rmse_dtw")
        result.files["figure2"] = str(
            plot_learning(dba, sem, out / FIGURES["learning"], caption=caption)
        )
    for session, key in (("day1", "figure3"), ("retention", "figure4")):
        if any(r["session"] == session for r in rows):
            result.files[key] = str(
                plot_day(rows, session, out / FIGURES[session], caption=caption)
            )
    from baxter_tutor.common.files import atomic_write_text

    result.files["report_json"] = str(out / REPORT_JSON)
    doc = {**result.to_json(), **(extra or {})}
    atomic_write_text(out / REPORT_JSON, json.dumps(doc, indent=2) + "\n")
    return result


def _simulation(root: Path) -> dict[str, Any] | None:
    """The simulated study's marker in ``root``, or None (a folder of real sessions)."""
    from baxter_tutor.common.files import load_json

    path = root / SIMULATION_MARKER
    if not path.is_file():
        return None
    try:
        doc = load_json(path)
    except BaxterTutorError:
        return {"simulated": True, "note": f"{path.name} is unreadable"}
    return doc if isinstance(doc, dict) else None


def rich_problems(result: ReportResult) -> Any:
    """A Rich table of the sessions left out (or None when there are none)."""
    if not result.problems and not result.unfinished:
        return None
    from rich.table import Table

    t = Table(title="Sessions left out of the report")
    t.add_column("session")
    t.add_column("why", overflow="fold")
    for name, problem in result.problems:
        t.add_row(name, f"[red]{problem}[/]")
    for name in result.unfinished:
        t.add_row(name, "not finished yet")
    return t
