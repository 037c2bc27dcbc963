"""Box plots in the style of the paper's Figures 2 to 4 (RMSE per group, p in the title).

matplotlib is imported inside the functions with the Agg backend forced, so importing this
module costs nothing and no display is ever needed. The PNGs are small (5 x 4 in, 100 dpi).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from baxter_tutor.study.stats import METRICS, paired, welch

_LABELS = {"rmse_dtw": "RMSE after DTW alignment (rad)", "rmse_time": "RMSE, time-normalised (rad)"}


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _p_text(p: float) -> str:
    if p is None or math.isnan(p):
        return "p = n/a"
    return "p < 0.001" if p < 0.001 else f"p = {p:.3f}"


def _box(
    groups: Sequence[Sequence[float]],
    names: Sequence[str],
    title: str,
    ylabel: str,
    path: str | Path,
) -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5, 4), dpi=100)
    try:
        data = [[float(v) for v in g if not math.isnan(float(v))] for g in groups]
        ax.boxplot(data, tick_labels=list(names), widths=0.5)
        for k, g in enumerate(data, start=1):
            ax.scatter([k] * len(g), g, s=10, alpha=0.5, color="tab:blue", zorder=3)
        ax.set_title(title, fontsize=10)
        ax.set_ylabel(ylabel)
        ax.grid(axis="y", alpha=0.3)
        fig.tight_layout()
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(p, format="png")
    finally:
        plt.close(fig)
    return p


def plot_learning(
    dba: Sequence[float], semantic: Sequence[float], path: str | Path, *, metric: str = "rmse_dtw"
) -> Path:
    """Figure 2: RMSE of the DBA-only and the semantic learned motions (paired t-test p)."""
    p = paired(dba, semantic)["p"] if len(dba) == len(semantic) else math.nan
    title = f"Robot learning: DBA only vs semantic structure ({_p_text(p)}, paired t-test)"
    return _box([dba, semantic], ["DBA only", "semantic"], title, _LABELS.get(metric, metric), path)


def plot_day(
    rows: Sequence[Mapping[str, Any]], session: str, path: str | Path, *, metric: str = "rmse_dtw"
) -> Path:
    """Figures 3 (``session="day1"``) and 4 (``"retention"``): semantic vs control, Welch p."""
    if metric not in METRICS and not metric.startswith("rmse_"):
        raise ValueError(f"unknown metric {metric!r}")
    groups = []
    for c in ("semantic", "control"):
        groups.append(
            [
                float(r[metric])
                for r in rows
                if r.get("session") == session
                and r.get("condition") == c
                and r.get(metric) is not None
            ]
        )
    p = welch(rows, session, metric)["p"]
    when = {"day1": "day 1", "retention": "retention"}.get(session, session)
    title = f"Novices, {when}: semantic vs control ({_p_text(p)}, Welch)"
    return _box(
        groups,
        [f"semantic (n={len(groups[0])})", f"control (n={len(groups[1])})"],
        title,
        _LABELS.get(metric, metric),
        path,
    )
