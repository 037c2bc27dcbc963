"""The study statistics, recomputed independently, the tidy CSV, the tables and the plots."""

from __future__ import annotations

import io
import json
import math

import numpy as np
import pytest
from PIL import Image
from scipy import stats as sps

from baxter_tutor.common.errors import InputFileError
from baxter_tutor.study import stats
from baxter_tutor.study.plots import plot_day, plot_learning


def _table(seed: int = 3, n_sem: int = 7, n_ctl: int = 6) -> list[dict]:
    """A small synthetic study: semantic 0.04 rad better at retention, proficiency helps."""
    rng = np.random.default_rng(seed)
    rows = []
    for cond, n in (("semantic", n_sem), ("control", n_ctl)):
        for i in range(n):
            prof = int(rng.integers(1, 6))
            base = 0.20 - 0.02 * prof
            for sess in ("day1", "retention"):
                eff = -0.04 if (cond == "semantic" and sess == "retention") else 0.0
                v = base + eff + (0.05 if sess == "retention" else 0) + rng.normal(0, 0.02)
                rows.append(
                    {
                        "participant": f"{cond[0].upper()}{i:02d}",
                        "condition": cond,
                        "proficiency": prof,
                        "session": sess,
                        "replays": int(rng.integers(0, 20)),
                        "rmse_time": v * 1.3,
                        "rmse_dtw": v,
                        "retention_gap_days": 3.0 if sess == "retention" else math.nan,
                        "rmse_dtw__circle down": v * 0.8,
                    }
                )
    return rows


def _vals(rows, sess, cond, metric="rmse_dtw"):
    return [r[metric] for r in rows if r["session"] == sess and r["condition"] == cond]


def test_group_summary_and_welch_match_scipy():
    rows = _table()
    summ = stats.group_summary(rows, "retention", "rmse_dtw")
    sem = _vals(rows, "retention", "semantic")
    ctl = _vals(rows, "retention", "control")
    assert summ["semantic"]["n"] == 7 and summ["control"]["n"] == 6
    assert summ["semantic"]["mean"] == pytest.approx(np.mean(sem))
    assert summ["control"]["sd"] == pytest.approx(np.std(ctl, ddof=1))
    w = stats.welch(rows, "retention", "rmse_dtw")
    ref = sps.ttest_ind(sem, ctl, equal_var=False)
    assert w["t"] == pytest.approx(ref.statistic) and w["p"] == pytest.approx(ref.pvalue)
    # Welch-Satterthwaite df, by hand
    va, vb = np.var(sem, ddof=1) / 7, np.var(ctl, ddof=1) / 6
    df = (va + vb) ** 2 / (va**2 / 6 + vb**2 / 5)
    assert w["df"] == pytest.approx(df)


def test_ancova_condition_coefficient_by_least_squares():
    rows = _table(n_sem=12, n_ctl=11)
    res = stats.ancova(rows, "retention", "rmse_dtw")
    ret = [r for r in rows if r["session"] == "retention"]
    y = np.array([r["rmse_dtw"] for r in ret])
    X = np.column_stack(
        [
            np.ones(len(ret)),
            [r["condition"] == "semantic" for r in ret],
            [r["proficiency"] for r in ret],
        ]
    ).astype(float)
    beta, *_ = np.linalg.lstsq(X, y, rcond=None)
    resid = y - X @ beta
    dof = len(y) - 3
    cov = resid @ resid / dof * np.linalg.inv(X.T @ X)
    t = beta[1] / np.sqrt(cov[1, 1])
    assert res["coef_condition"] == pytest.approx(beta[1])
    assert res["coef_proficiency"] == pytest.approx(beta[2])
    assert res["p_condition"] == pytest.approx(2 * sps.t.sf(abs(t), dof))
    assert res["n"] == 23 and res["df_resid"] == dof
    # the synthetic effect: semantic about 0.04 rad better, proficiency lowers the error
    assert -0.07 < res["coef_condition"] < -0.01 and res["coef_proficiency"] < 0


def test_ancova_and_welch_degrade_to_nan():
    rows = [r for r in _table() if r["condition"] == "semantic"]
    assert math.isnan(stats.ancova(rows, "day1", "rmse_dtw")["coef_condition"])
    assert math.isnan(stats.welch(rows, "day1", "rmse_dtw")["p"])


def test_paired_matches_ttest_rel_and_rejects_unpaired():
    dba = [0.05, 0.06, 0.07, 0.055, 0.065]
    sem = [0.03, 0.035, 0.05, 0.04, 0.036]
    p = stats.paired(dba, sem)
    ref = sps.ttest_rel(dba, sem)
    assert p == {"t": pytest.approx(ref.statistic), "p": pytest.approx(ref.pvalue), "n": 5}
    assert p["t"] > 0
    with pytest.raises(ValueError, match="pair"):
        stats.paired(dba, sem[:3])


def test_tidy_csv_round_trip_and_errors(tmp_path):
    rows = _table()
    path = stats.write_tidy_csv(rows, tmp_path / "study.csv")
    header = path.read_text().splitlines()[0].split(",")
    assert header[: len(stats.COLUMNS)] == list(stats.COLUMNS)
    assert header[-1] == "rmse_dtw__circle down"
    back = stats.read_tidy_csv(path)
    assert len(back) == len(rows)
    for a, b in zip(rows, back, strict=True):
        assert b["proficiency"] == a["proficiency"] and isinstance(b["replays"], int)
        assert b["rmse_dtw"] == a["rmse_dtw"]  # exact: written with repr
        assert (math.isnan(b["retention_gap_days"]) and math.isnan(a["retention_gap_days"])) or (
            b["retention_gap_days"] == a["retention_gap_days"]
        )
    bad = tmp_path / "bad.csv"
    bad.write_text(path.read_text().replace(",semantic,", ",labels,", 1))
    with pytest.raises(InputFileError, match="line 2"):
        stats.read_tidy_csv(bad)
    bad.write_text("a,b\n1,2\n")
    with pytest.raises(InputFileError, match="missing column"):
        stats.read_tidy_csv(bad)


def test_study_report_json_and_rich_tables():
    from rich.console import Console

    rows = _table()
    experts = []
    for i in range(4):
        experts.append(
            {
                "participant": f"E{i}",
                "method": "dba",
                "rmse_dtw": 0.05 + 0.01 * i,
                "rmse_time": 0.06,
            }
        )
        experts.append(
            {
                "participant": f"E{i}",
                "method": "semantic",
                "rmse_dtw": 0.03 + 0.012 * i,
                "rmse_time": 0.05 + 0.001 * i,
            }
        )
    rep = stats.study_report(rows, experts)
    assert rep.n == {"semantic": 7, "control": 6}
    assert rep.sessions == ["day1", "retention"]
    assert rep.welch["retention"]["rmse_dtw"]["p"] == pytest.approx(
        sps.ttest_ind(
            _vals(rows, "retention", "semantic"),
            _vals(rows, "retention", "control"),
            equal_var=False,
        ).pvalue
    )
    assert "circle down" in rep.subtasks["retention"]
    assert rep.expert["rmse_dtw"]["n"] == 4
    data = json.loads(json.dumps(rep.to_json()))
    assert data["retention_gap_days"]["semantic"]["mean"] == 3.0
    console = Console(file=io.StringIO(), width=140, record=True)
    tables = stats.rich_tables(rep)
    assert len(tables) == 4
    for t in tables:
        console.print(t)
    text = console.export_text()
    assert "Retention" in text and "Welch" in text and "circle down" in text
    assert "learned (DBA + projection) against semantic" in text


def test_plots_are_small_pngs(tmp_path):
    rows = _table()
    for sess in ("day1", "retention"):
        p = plot_day(rows, sess, tmp_path / f"{sess}.png")
        img = Image.open(p)
        assert img.format == "PNG" and img.size == (550, 440)
        assert p.stat().st_size < 100_000
        # not a blank canvas
        arr = np.asarray(img.convert("L"))
        assert arr.min() < 100
    p = plot_learning([0.05, 0.06, 0.07], [0.03, 0.045, 0.041], tmp_path / "fig2.png")
    assert Image.open(p).format == "PNG"


def test_plots_module_imports_no_matplotlib():
    import subprocess
    import sys

    code = (
        "import sys, baxter_tutor.study.plots, baxter_tutor.study.stats; "
        "print('matplotlib' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_figures_draw_each_point_once_keep_titles_inside_and_a_sensible_span():
    """Issue 14 item 9: no flier drawn besides its dot; the title fits the figure; with one
    or two nearly equal values the y axis still spans MIN_SPAN."""
    from baxter_tutor.study import plots

    plt = plots._pyplot()
    values = [0.10, 0.11, 0.12, 0.13, 0.9]  # 0.9 is an outlier
    fig = plots.box_figure(
        [values, [0.2, 0.21]],
        ["a", "b"],
        "Robot learning: learned (DBA + projection) vs semantic\np = 0.123, paired t-test, n = 9",
        "RMSE (rad)",
        caption=plots.SIM_CAPTION,
    )
    try:
        ax = fig.axes[0]
        flier_points = [
            y for line in ax.lines if line.get_marker() not in ("None", "", None)
            for y in np.atleast_1d(line.get_ydata())
        ]  # fmt: skip
        assert 0.9 not in flier_points
        dots = [y for c in ax.collections for y in c.get_offsets()[:, 1]]
        assert dots.count(0.9) == 1
        fig.canvas.draw()
        box = ax.title.get_window_extent()
        width, height = fig.canvas.get_width_height()
        assert box.x0 >= 0 and box.x1 <= width and box.y1 <= height
    finally:
        plt.close(fig)
    lo, hi = plots.y_span([0.0301, 0.0316])  # two experts, 0.0015 rad apart
    assert hi - lo >= plots.MIN_SPAN and lo <= 0.0301 and hi >= 0.0316
    lo, hi = plots.y_span([0.05, 0.45, 1.2])  # near zero: the axis starts at 0
    assert lo == 0.0 and hi > 1.2
