"""Box plots in the style of the paper's Figures 2 to 4 (RMSE per group, p in the title).

matplotlib is imported inside the functions with the Agg backend forced, so importing this
module costs nothing and no display is ever needed. The PNGs are small (5.5 x 4.4 in, 100
dpi). Every point is drawn once: the boxes draw no fliers of their own, each participant is a
dot. The y axis spans at least :data:`MIN_SPAN` rad, so a figure of one or two nearly equal
values does not blow their difference up to fill the axis. Figures of simulated people carry
:data:`SIM_CAPTION`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from baxter_tutor.study.stats import METRICS, paired, welch

_LABELS = {"rmse_dtw": "RMSE after DTW alignment (rad)", "rmse_time": "RMSE, time-normalised (rad)"}
#: The smallest y-axis span (rad) of a figure.
MIN_SPAN = 0.05
#: What a figure of simulated people says under it.
SIM_CAPTION = (
    "Simulated people: the outcome follows from the stated assumptions and cannot confirm "
    "the paper (docs/results.md)."
)


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _p_text(p: float) -> str:
    if p is None or math.isnan(p):
        return "p = n/a"
    return "p < 0.001" if p < 0.001 else f"p = {p:.3f}"


def fliers_off() -> dict[str, Any]:
    """Box-plot keywords that leave the points to the scatter (no flier drawn twice)."""
    return {"showfliers": False}


def y_span(values: Sequence[float] | np.ndarray, min_span: float = MIN_SPAN) -> tuple[float, float]:
    """Y limits holding every value with a margin, at least ``min_span`` tall, from 0 when
    the values are near it."""
    v = np.asarray([x for x in np.asarray(values, dtype=float).ravel() if math.isfinite(x)])
    if v.size == 0:
        return 0.0, min_span
    lo, hi = float(v.min()), float(v.max())
    pad = 0.08 * max(hi - lo, min_span)
    lo, hi = lo - pad, hi + pad
    if hi - lo < min_span:
        mid = 0.5 * (lo + hi)
        lo, hi = mid - min_span / 2, mid + min_span / 2
    if lo < 0.25 * (hi - lo):  # near zero (an RMSE is never negative): start at 0
        lo = 0.0
        hi = max(hi, min_span)
    return lo, hi


def draw_groups(ax: Any, groups: Sequence[Sequence[float]], names: Sequence[str]) -> None:
    """Boxes without fliers and every value once as a dot, on ``ax``; y limits from
    :func:`y_span`."""
    data = [[float(v) for v in g if not math.isnan(float(v))] for g in groups]
    ax.boxplot(data, tick_labels=list(names), widths=0.5, **fliers_off())
    for k, g in enumerate(data, start=1):
        ax.scatter([k] * len(g), g, s=10, alpha=0.6, color="tab:blue", zorder=3)
    ax.set_ylim(*y_span([v for g in data for v in g]))


def box_figure(
    groups: Sequence[Sequence[float]],
    names: Sequence[str],
    title: str,
    ylabel: str,
    *,
    caption: str | None = None,
) -> Any:
    """The figure :func:`plot_day` and :func:`plot_learning` save (a pyplot Figure; the
    caller closes it)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 4.4), dpi=100)
    draw_groups(ax, groups, names)
    ax.set_title(title, fontsize=9)
    ax.set_ylabel(ylabel)
    ax.grid(axis="y", alpha=0.3)
    if caption:
        fig.text(0.5, 0.01, caption, ha="center", va="bottom", fontsize=6.5, wrap=True)
        fig.tight_layout(rect=(0, 0.08, 1, 1))
    else:
        fig.tight_layout()
    return fig


def _box(
    groups: Sequence[Sequence[float]],
    names: Sequence[str],
    title: str,
    ylabel: str,
    path: str | Path,
    *,
    caption: str | None = None,
) -> Path:
    plt = _pyplot()
    fig = box_figure(groups, names, title, ylabel, caption=caption)
    try:
        from baxter_tutor.common.files import atomic_write_figure

        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_figure(p, fig)
    finally:
        plt.close(fig)
    return p


def plot_learning(
    dba: Sequence[float],
    semantic: Sequence[float],
    path: str | Path,
    *,
    metric: str = "rmse_dtw",
    caption: str | None = None,
) -> Path:
    """Figure 2: RMSE of the expert sessions' learned motions (``learned.csv``: DBA projected
    onto the primitives, no dialogue) and their semantic motions (paired t-test p)."""
    p = paired(dba, semantic)["p"] if len(dba) == len(semantic) else math.nan
    title = (
        f"Robot learning: learned (no dialogue) vs semantic\n{_p_text(p)}, paired t-test, "
        f"n = {len(dba)}"
    )
    return _box(
        [dba, semantic],
        ["learned\n(DBA + projection)", "semantic"],
        title,
        _LABELS.get(metric, metric),
        path,
        caption=caption,
    )


def plot_day(
    rows: Sequence[Mapping[str, Any]],
    session: str,
    path: str | Path,
    *,
    metric: str = "rmse_dtw",
    caption: str | None = None,
) -> Path:
    """Figures 3 (``session="day1"``) and 4 (``"retention"``): semantic vs control, Welch p.

    ``caption``: a line under the figure (the simulated study passes :data:`SIM_CAPTION`
    and its assumptions' summary)."""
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
    title = f"Novices, {when}: semantic vs control\n{_p_text(p)}, Welch t-test"
    return _box(
        groups,
        [f"semantic (n={len(groups[0])})", f"control (n={len(groups[1])})"],
        title,
        _LABELS.get(metric, metric),
        path,
        caption=caption,
    )
