"""The study statistics of the paper's section 5, from a tidy table of scored sessions.

The table has one row per participant and session (``day1`` or ``retention``); the columns
are listed in ``docs/study.md`` (:data:`COLUMNS` plus one ``rmse_dtw__<subtask key>`` column
per subtask). Rows are plain dicts, arrays are numpy; the tests come from scipy
(Welch's t-test, the paired t-test) and statsmodels (the linear model that controls for
self-reported proficiency: ``metric ~ condition + proficiency``, i.e. an ANCOVA with one
two-level factor, whose condition coefficient's t-test equals the ANCOVA F-test, F = t^2).

Direction: every difference is semantic minus control, so a negative ``coef_condition`` or
``t`` means the semantic group's error was smaller.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from baxter_tutor.common.errors import InputFileError

Row = dict[str, Any]

CONDITIONS: tuple[str, str] = ("semantic", "control")
SESSIONS: tuple[str, str] = ("day1", "retention")
#: The fixed columns, in file order; per-subtask columns follow.
COLUMNS: tuple[str, ...] = (
    "participant",
    "condition",
    "proficiency",
    "session",
    "replays",
    "rmse_time",
    "rmse_dtw",
    "retention_gap_days",
)
SUBTASK_PREFIX = "rmse_dtw__"
_STR = ("participant", "condition", "session")
_INT = ("proficiency", "replays")
METRICS: tuple[str, str] = ("rmse_dtw", "rmse_time")


# ------------------------------------------------------------------------------ tidy CSV
def _columns(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    cols = list(COLUMNS)
    for r in rows:
        for k in r:
            if k not in cols:
                cols.append(k)
    return cols


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(v)
    return str(v)


def write_tidy_csv(rows: Sequence[Mapping[str, Any]], path: str | Path) -> Path:
    """Write ``rows`` as CSV: :data:`COLUMNS` first, then other keys in first-seen order.

    Missing values (None, NaN) are empty cells. Floats are written with ``repr`` so
    :func:`read_tidy_csv` reads back exactly the same numbers.
    """
    import io

    from baxter_tutor.common.files import atomic_write_text

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    cols = _columns(rows)
    buf = io.StringIO(newline="")
    w = csv.writer(buf)
    w.writerow(cols)
    for r in rows:
        w.writerow([_cell(r.get(c)) for c in cols])
    atomic_write_text(p, buf.getvalue())
    return p


def read_tidy_csv(path: str | Path) -> list[Row]:
    """Read a tidy CSV written by :func:`write_tidy_csv` back into typed rows.

    ``participant``, ``condition``, ``session`` stay strings; ``proficiency`` and
    ``replays`` become int (None when empty); everything else float (NaN when empty).
    Raises :class:`~baxter_tutor.common.errors.InputFileError` naming the line of a bad value.
    """
    p = Path(path)
    try:
        fh = p.open(newline="", encoding="utf-8")
    except FileNotFoundError:
        raise InputFileError(p, "no such file", hint="run 'baxter-tutor report' first") from None
    with fh:
        reader = csv.DictReader(fh)
        missing = [
            c for c in ("participant", "condition", "session") if c not in (reader.fieldnames or [])
        ]
        if missing:
            raise InputFileError(
                p,
                f"not a tidy study table: missing column(s) {', '.join(missing)}",
                line=1,
                hint="the header must start with " + ",".join(COLUMNS),
            )
        rows: list[Row] = []
        for line, raw in enumerate(reader, start=2):
            row: Row = {}
            for k, v in raw.items():
                if k is None:
                    raise InputFileError(p, "more cells than header columns", line=line)
                v = "" if v is None else v
                if k in _STR:
                    row[k] = v
                elif k in _INT:
                    try:
                        row[k] = int(v) if v != "" else None
                    except ValueError:
                        raise InputFileError(
                            p, f"column {k!r}: {v!r} is not a whole number", line=line
                        ) from None
                else:
                    try:
                        row[k] = float(v) if v != "" else math.nan
                    except ValueError:
                        raise InputFileError(
                            p, f"column {k!r}: {v!r} is not a number", line=line
                        ) from None
            if row["condition"] not in CONDITIONS:
                raise InputFileError(
                    p,
                    f"condition {row['condition']!r} is neither 'semantic' nor 'control'",
                    line=line,
                )
            rows.append(row)
    return rows


# ------------------------------------------------------------------------------ statistics
def _values(rows: Iterable[Mapping[str, Any]], session: str | None, metric: str, condition: str):
    out = []
    for r in rows:
        if r.get("condition") != condition or (session is not None and r.get("session") != session):
            continue
        v = r.get(metric)
        if v is None:
            continue
        v = float(v)
        if not math.isnan(v):
            out.append(v)
    return np.array(out, dtype=float)


def _f(x: Any) -> float:
    return float(x) if x is not None else math.nan


def group_summary(
    rows: Sequence[Mapping[str, Any]], session: str | None, metric: str
) -> dict[str, dict[str, float]]:
    """``{condition: {mean, sd, n}}`` of ``metric`` in ``session`` (None: all rows).

    ``sd`` is the sample standard deviation (ddof 1), NaN for fewer than 2 values; rows whose
    metric is missing are left out.
    """
    out: dict[str, dict[str, float]] = {}
    for c in CONDITIONS:
        v = _values(rows, session, metric, c)
        out[c] = {
            "mean": float(v.mean()) if v.size else math.nan,
            "sd": float(v.std(ddof=1)) if v.size > 1 else math.nan,
            "n": int(v.size),
        }
    return out


def welch(rows: Sequence[Mapping[str, Any]], session: str | None, metric: str) -> dict[str, float]:
    """Welch's t-test of ``metric``, semantic against control: ``{t, df, p, n_semantic, ...}``.

    ``scipy.stats.ttest_ind(semantic, control, equal_var=False)``; NaN with fewer than two
    values in a group.
    """
    from scipy import stats

    a = _values(rows, session, metric, "semantic")
    b = _values(rows, session, metric, "control")
    res: dict[str, float] = {"n_semantic": int(a.size), "n_control": int(b.size)}
    if a.size < 2 or b.size < 2:
        res.update(t=math.nan, df=math.nan, p=math.nan)
        return res
    r = stats.ttest_ind(a, b, equal_var=False)
    res.update(t=float(r.statistic), df=float(r.df), p=float(r.pvalue))
    return res


def ancova(rows: Sequence[Mapping[str, Any]], session: str | None, metric: str) -> dict[str, float]:
    """``metric ~ condition + proficiency`` by OLS (statsmodels): the condition effect adjusted.

    Returns ``coef_condition`` (semantic minus control at equal proficiency), its ``se``,
    ``t`` and ``p_condition``; ``coef_proficiency`` and ``p_proficiency``; ``intercept``,
    ``n``, ``r2``, ``df_resid``. NaN when there are too few rows (fewer than 4 with both
    groups present) or proficiency does not vary.
    """
    import statsmodels.api as sm

    y, cond, prof = [], [], []
    for r in rows:
        if session is not None and r.get("session") != session:
            continue
        v, pr = r.get(metric), r.get("proficiency")
        if v is None or pr is None or math.isnan(float(v)) or math.isnan(float(pr)):
            continue
        if r.get("condition") not in CONDITIONS:
            continue
        y.append(float(v))
        cond.append(1.0 if r["condition"] == "semantic" else 0.0)
        prof.append(float(pr))
    keys = (
        "coef_condition",
        "se_condition",
        "t_condition",
        "p_condition",
        "coef_proficiency",
        "p_proficiency",
        "intercept",
        "r2",
        "df_resid",
    )
    out: dict[str, float] = {k: math.nan for k in keys}
    out["n"] = len(y)
    c = np.array(cond)
    pr_a = np.array(prof)
    if len(y) < 4 or c.min(initial=1) == c.max(initial=0) or np.ptp(pr_a) == 0:
        return out
    X = np.column_stack([np.ones(len(y)), c, pr_a])
    fit = sm.OLS(np.array(y), X).fit()
    out.update(
        intercept=float(fit.params[0]),
        coef_condition=float(fit.params[1]),
        se_condition=float(fit.bse[1]),
        t_condition=float(fit.tvalues[1]),
        p_condition=float(fit.pvalues[1]),
        coef_proficiency=float(fit.params[2]),
        p_proficiency=float(fit.pvalues[2]),
        r2=float(fit.rsquared),
        df_resid=float(fit.df_resid),
    )
    return out


def paired(dba_rmse: Sequence[float], semantic_rmse: Sequence[float]) -> dict[str, float]:
    """Paired t-test (``scipy.stats.ttest_rel``) of the expert side: ``{t, p, n}``.

    ``dba_rmse[i]`` and ``semantic_rmse[i]`` are the same expert's learned (DBA +
    projection) and semantic motions; ``t > 0`` means the semantic motion had the smaller error.
    """
    from scipy import stats

    a = np.asarray(dba_rmse, dtype=float)
    b = np.asarray(semantic_rmse, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"{a.size} DBA values but {b.size} semantic values: they must pair up")
    ok = ~(np.isnan(a) | np.isnan(b))
    a, b = a[ok], b[ok]
    if a.size < 2:
        return {"t": math.nan, "p": math.nan, "n": int(a.size)}
    r = stats.ttest_rel(a, b)
    return {"t": float(r.statistic), "p": float(r.pvalue), "n": int(a.size)}


def expert_pairs(
    expert_rows: Sequence[Mapping[str, Any]], metric: str
) -> tuple[list[str], list[float], list[float]]:
    """Pair expert rows ``{participant, method: "dba"|"semantic", <metric>}`` by participant.

    Returns ``(participants, dba, semantic)`` for those who have both methods, sorted by id.
    """
    by: dict[str, dict[str, float]] = {}
    for r in expert_rows:
        by.setdefault(str(r["participant"]), {})[str(r["method"])] = _f(r.get(metric))
    ids = sorted(k for k, v in by.items() if "dba" in v and "semantic" in v)
    return ids, [by[i]["dba"] for i in ids], [by[i]["semantic"] for i in ids]


# ------------------------------------------------------------------------------ report
def _jsonable(x: Any) -> Any:
    if isinstance(x, Mapping):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and (math.isnan(x) or math.isinf(x)):
        return None
    return x


@dataclass
class StudyReport:
    """Everything ``baxter-tutor report`` prints: summaries and tests per session and metric.

    ``summary[session][metric]`` = :func:`group_summary`, ``welch[session][metric]``,
    ``ancova[session][metric]``; ``subtasks[session][key]`` = ``{summary, welch}`` for the
    per-subtask DTW RMSE; ``replays`` and ``proficiency`` are per-participant (day 1) and
    ``expert[metric]`` the paired test with the pairs (None without expert rows).
    """

    n: dict[str, int]
    sessions: list[str]
    summary: dict[str, dict[str, dict[str, dict[str, float]]]]
    welch: dict[str, dict[str, dict[str, float]]]
    ancova: dict[str, dict[str, dict[str, float]]]
    subtasks: dict[str, dict[str, dict[str, Any]]]
    replays: dict[str, Any]
    proficiency: dict[str, Any]
    retention_gap_days: dict[str, dict[str, float]]
    expert: dict[str, dict[str, Any]] | None = None
    notes: list[str] = field(default_factory=list)
    watched: dict[str, Any] | None = None

    def to_json(self) -> dict[str, Any]:
        return _jsonable(
            {
                "n": self.n,
                "sessions": self.sessions,
                "summary": self.summary,
                "welch": self.welch,
                "ancova": self.ancova,
                "subtasks": self.subtasks,
                "replays": self.replays,
                "proficiency": self.proficiency,
                "retention_gap_days": self.retention_gap_days,
                "expert": self.expert,
                "watched_seconds": self.watched,
                "notes": self.notes,
            }
        )


def study_report(
    rows: Sequence[Mapping[str, Any]],
    expert_rows: Sequence[Mapping[str, Any]] | None = None,
) -> StudyReport:
    """All the analyses of section 5 (and 4.2 with ``expert_rows``) over a tidy table."""
    sessions = [s for s in SESSIONS if any(r.get("session") == s for r in rows)]
    sessions += sorted({str(r.get("session")) for r in rows} - set(sessions))
    participants: dict[str, Mapping[str, Any]] = {}
    for r in rows:
        pid = str(r.get("participant"))
        if pid not in participants or r.get("session") == "day1":
            participants[pid] = r
    n = {c: sum(1 for r in participants.values() if r.get("condition") == c) for c in CONDITIONS}
    per_person = list(participants.values())
    summary: dict[str, Any] = {}
    w: dict[str, Any] = {}
    anc: dict[str, Any] = {}
    subs: dict[str, Any] = {}
    notes: list[str] = []
    for s in sessions:
        summary[s] = {m: group_summary(rows, s, m) for m in METRICS}
        w[s] = {m: welch(rows, s, m) for m in METRICS}
        anc[s] = {m: ancova(rows, s, m) for m in METRICS}
        keys: list[str] = []
        for r in rows:
            if r.get("session") == s:
                keys += [k for k in r if k.startswith(SUBTASK_PREFIX) and k not in keys]
        subs[s] = {
            k[len(SUBTASK_PREFIX) :]: {
                "summary": group_summary(rows, s, k),
                "welch": welch(rows, s, k),
            }
            for k in keys
        }
    day1 = [r for r in rows if r.get("session") == "day1"]
    replays = {
        "summary": group_summary(day1, None, "replays"),
        "welch": welch(day1, None, "replays"),
    }
    watched = None
    if any(r.get("watched_s") is not None for r in day1):
        watched = {
            "summary": group_summary(day1, None, "watched_s"),
            "welch": welch(day1, None, "watched_s"),
        }
    proficiency = {
        "summary": group_summary(per_person, None, "proficiency"),
        "welch": welch(per_person, None, "proficiency"),
    }
    ret = [r for r in rows if r.get("session") == "retention"]
    gap = group_summary(ret, None, "retention_gap_days")
    expert = None
    if expert_rows:
        expert = {}
        for m in METRICS:
            ids, dba, sem = expert_pairs(expert_rows, m)
            expert[m] = {
                **paired(dba, sem),
                "participants": ids,
                "dba": dba,
                "semantic": sem,
                "mean_dba": float(np.nanmean(dba)) if dba else math.nan,
                "mean_semantic": float(np.nanmean(sem)) if sem else math.nan,
            }
    if any(v < 2 for v in n.values()):
        notes.append("fewer than two participants in a group: the t-tests are undefined (NaN)")
    return StudyReport(
        n=n,
        sessions=sessions,
        summary=summary,
        welch=w,
        ancova=anc,
        subtasks=subs,
        replays=replays,
        proficiency=proficiency,
        retention_gap_days=gap,
        expert=expert,
        notes=notes,
        watched=watched,
    )


# ------------------------------------------------------------------------------ terminal
def _num(x: Any, fmt: str = ".3f") -> str:
    if x is None:
        return "-"
    x = float(x)
    return "-" if math.isnan(x) else format(x, fmt)


def _p(x: Any) -> str:
    if x is None or math.isnan(float(x)):
        return "-"
    return "<0.001" if float(x) < 0.001 else f"{float(x):.3f}"


def rich_tables(report: StudyReport) -> list[Any]:
    """Rich tables of the report: one per session, then replays/proficiency, then experts."""
    from rich.table import Table

    tables: list[Any] = []
    titles = {"day1": "Day 1 (after practice)", "retention": "Retention (no demonstration)"}
    for s in report.sessions:
        t = Table(title=f"{titles.get(s, s)}: RMSE (rad) to the reference motion")
        for col in (
            "metric",
            "semantic mean (sd) n",
            "control mean (sd) n",
            "Welch t",
            "p",
            "adj. diff",
            "ANCOVA p",
        ):
            t.add_column(col, justify="left" if col == "metric" else "right")
        rows_m: list[tuple[str, Any, Any, Any]] = [
            (m, report.summary[s][m], report.welch[s][m], report.ancova[s][m]) for m in METRICS
        ]
        for key, sub in report.subtasks.get(s, {}).items():
            rows_m.append((f"  {key}", sub["summary"], sub["welch"], None))
        for name, summ, wt, an in rows_m:
            cells = [name]
            for c in CONDITIONS:
                g = summ[c]
                cells.append(f"{_num(g['mean'])} ({_num(g['sd'])}) {g['n']}")
            cells += [_num(wt["t"], ".2f"), _p(wt["p"])]
            cells += [_num(an["coef_condition"]), _p(an["p_condition"])] if an else ["", ""]
            t.add_row(*cells)
        tables.append(t)
    t = Table(title="Participants")
    for col in ("measure", "semantic mean (sd) n", "control mean (sd) n", "Welch p"):
        t.add_column(col, justify="left" if col == "measure" else "right")
    blocks = [
        ("proficiency (1-5)", report.proficiency, ".2f"),
        ("replays asked (day 1)", report.replays, ".1f"),
    ]
    if report.watched is not None:
        blocks.append(("demonstration watched, s (day 1)", report.watched, ".0f"))
    for name, block, fmt in blocks:
        cells = [name]
        for c in CONDITIONS:
            g = block["summary"][c]
            cells.append(f"{_num(g['mean'], fmt)} ({_num(g['sd'], fmt)}) {g['n']}")
        cells.append(_p(block["welch"]["p"]))
        t.add_row(*cells)
    gap = report.retention_gap_days
    if any(gap[c]["n"] for c in CONDITIONS):
        t.add_row(
            "retention gap (days)",
            *[
                f"{_num(gap[c]['mean'], '.1f')} ({_num(gap[c]['sd'], '.1f')}) {gap[c]['n']}"
                for c in CONDITIONS
            ],
            "",
        )
    tables.append(t)
    if report.expert:
        t = Table(title="Experts: learned (DBA + projection) against semantic (paired t-test)")
        for col in ("metric", "DBA mean", "semantic mean", "n", "t", "p"):
            t.add_column(col, justify="left" if col == "metric" else "right")
        for m, e in report.expert.items():
            t.add_row(
                m,
                _num(e["mean_dba"]),
                _num(e["mean_semantic"]),
                str(e["n"]),
                _num(e["t"], ".2f"),
                _p(e["p"]),
            )
        tables.append(t)
    return tables
