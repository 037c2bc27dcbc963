"""A power analysis for the teaching study: how many participants would a real study need?

A simulation cannot say whether labels help real people; it can say how noisy the outcome is
and how large an effect a study of a given size would detect. This module takes the outcomes
of simulated participants (tidy rows, :mod:`baxter_tutor.study.stats`) as the populations,
adds an **explicit, named, hypothesised effect** and resamples studies from them:

- ``effect`` is a relative error reduction of the semantic group: every semantic outcome is
  multiplied by ``1 - effect`` (0: no effect beyond what the simulated mechanisms produce;
  0.2: labels cut the error by 20 %). It is applied here only; the simulated sessions are
  never changed.
- A study draws ``n`` participants per group with replacement from each population and runs
  the report's Welch test (``scipy.stats`` t distribution, the same formula as
  ``scipy.stats.ttest_ind(equal_var=False)``, vectorised over the studies).
- ``power`` is the share of studies with p below ``alpha``; :func:`n_for_power` the smallest
  equal group size reaching a target power; :func:`effect_for_median_p` the effect at which
  the median study's p equals a given value (the paper's day-1 p of about 0.5, its retention
  p of 0.18), searched on the side where the semantic group has the smaller error.

Everything is seeded (``numpy.random.default_rng([seed, ...])``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "PAPER_P",
    "PowerAnalysis",
    "effect_for_median_p",
    "n_for_power",
    "power_analysis",
    "simulated_studies",
]

#: The paper's p values: day 1 (Figure 3, "p about 0.5") and retention (Figure 4, 0.18).
PAPER_P: dict[str, float] = {"day1": 0.5, "retention": 0.18}


def _welch_p(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Two-sided Welch p per row of ``a`` (studies x n_a) against ``b`` (studies x n_b)."""
    from scipy import stats

    na, nb = a.shape[1], b.shape[1]
    va, vb = a.var(axis=1, ddof=1) / na, b.var(axis=1, ddof=1) / nb
    se = np.sqrt(va + vb)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (a.mean(axis=1) - b.mean(axis=1)) / se
        df = (va + vb) ** 2 / (va**2 / (na - 1) + vb**2 / (nb - 1))
    p = 2.0 * stats.t.sf(np.abs(t), df)
    return np.where(np.isfinite(p), p, 1.0)


def simulated_studies(
    semantic: Sequence[float],
    control: Sequence[float],
    *,
    effect: float = 0.0,
    n: tuple[int, int] = (20, 18),
    reps: int = 2000,
    seed: int = 0,
) -> np.ndarray:
    """The p values of ``reps`` resampled studies, shape ``(reps,)``."""
    a = np.asarray(semantic, dtype=float) * (1.0 - float(effect))
    b = np.asarray(control, dtype=float)
    if a.size < 2 or b.size < 2:
        raise ValueError("each group needs at least two simulated participants")
    rng = np.random.default_rng([int(seed), int(n[0]), int(n[1]), 0xB0])
    sa = a[rng.integers(0, a.size, size=(reps, n[0]))]
    sb = b[rng.integers(0, b.size, size=(reps, n[1]))]
    return _welch_p(sa, sb)


def n_for_power(
    semantic: Sequence[float],
    control: Sequence[float],
    *,
    effect: float = 0.0,
    target: float = 0.8,
    alpha: float = 0.05,
    reps: int = 2000,
    seed: int = 0,
    n_max: int = 2000,
) -> int | None:
    """The smallest equal group size whose power reaches ``target`` (None: not by
    ``n_max``). Doubling, then bisection."""

    def power(k: int) -> float:
        p = simulated_studies(semantic, control, effect=effect, n=(k, k), reps=reps, seed=seed)
        return float(np.mean(p < alpha))

    lo, hi = 2, 5
    while power(hi) < target:
        lo, hi = hi, hi * 2
        if hi > n_max:
            return None if power(n_max) < target else n_max
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if power(mid) >= target:
            hi = mid
        else:
            lo = mid
    return hi


def effect_for_median_p(
    semantic: Sequence[float],
    control: Sequence[float],
    target_p: float,
    *,
    n: tuple[int, int] = (20, 18),
    reps: int = 2000,
    seed: int = 0,
) -> float:
    """The effect at which the median resampled study has p = ``target_p``.

    Searched from the effect that makes the group means equal (median p near its largest)
    toward the semantic group having the smaller error (p falling), by bisection.
    """
    a = float(np.mean(semantic))
    b = float(np.mean(control))
    lo = 1.0 - b / a if a > 0 else 0.0  # the means are equal here

    def median_p(e: float) -> float:
        return float(
            np.median(simulated_studies(semantic, control, effect=e, n=n, reps=reps, seed=seed))
        )

    hi = min(0.99, lo + 0.05)
    while median_p(hi) > target_p and hi < 0.99:
        hi = min(0.99, hi + max(0.05, (hi - lo)))
    if median_p(lo) <= target_p:
        return lo
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        if median_p(mid) > target_p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@dataclass
class PowerAnalysis:
    """The power analysis per session (``day1``, ``retention``) of one metric.

    ``sessions[s]``: ``effect``, ``power`` (p < alpha at ``n``), ``median_p``,
    ``populations_p`` (Welch's p between the whole populations, before the effect; with no
    pool, the simulated study's own), ``n_for_power`` (per group, equal groups),
    ``means`` (the populations' means before the effect) and, when asked, ``paper_effects``:
    the effect giving the paper's p and the power and n at that effect.
    """

    metric: str
    n: tuple[int, int]
    alpha: float
    target: float
    reps: int
    pool: dict[str, int]
    sessions: dict[str, dict[str, Any]] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        def clean(x: Any) -> Any:
            if isinstance(x, dict):
                return {k: clean(v) for k, v in x.items()}
            if isinstance(x, float) and math.isnan(x):
                return None
            return x

        return clean(
            {
                "metric": self.metric,
                "n": list(self.n),
                "alpha": self.alpha,
                "target_power": self.target,
                "replications": self.reps,
                "pool": self.pool,
                "sessions": self.sessions,
            }
        )


def _contrast(sem: Sequence[float], ctl: Sequence[float], effect: float) -> dict[str, float]:
    """How different the populations are once ``effect`` is applied: the semantic mean's
    relative difference to the control mean, and Cohen's d (pooled sd; negative = the
    semantic group has the smaller error)."""
    a = np.asarray(sem, dtype=float) * (1.0 - effect)
    b = np.asarray(ctl, dtype=float)
    pooled = math.sqrt(
        ((a.size - 1) * a.var(ddof=1) + (b.size - 1) * b.var(ddof=1)) / (a.size + b.size - 2)
    )
    return {
        "relative_difference": float(a.mean() / b.mean() - 1.0),
        "cohens_d": float((a.mean() - b.mean()) / pooled) if pooled > 0 else math.nan,
    }


def _groups(rows: Sequence[Mapping[str, Any]], session: str, metric: str) -> tuple[list, list]:
    def vals(c: str) -> list[float]:
        return [
            float(r[metric])
            for r in rows
            if r.get("session") == session
            and r.get("condition") == c
            and r.get(metric) is not None
            and not math.isnan(float(r[metric]))
        ]

    return vals("semantic"), vals("control")


def power_analysis(
    rows: Sequence[Mapping[str, Any]],
    *,
    effect: float = 0.0,
    metric: str = "rmse_dtw",
    n: tuple[int, int] = (20, 18),
    alpha: float = 0.05,
    target: float = 0.8,
    reps: int = 2000,
    seed: int = 0,
    paper_p: Mapping[str, float] | None = None,
) -> PowerAnalysis:
    """Power at ``n`` and the n for ``target`` power, per session, with ``effect`` added.

    ``paper_p`` (e.g. :data:`PAPER_P`): also find, per session, the effect that gives the
    median study that p, and the power and n at that effect.
    """
    from scipy import stats

    out = PowerAnalysis(metric, (int(n[0]), int(n[1])), alpha, target, reps, {})
    for session in ("day1", "retention"):
        sem, ctl = _groups(rows, session, metric)
        out.pool[session] = min(len(sem), len(ctl))
        if len(sem) < 2 or len(ctl) < 2:
            continue
        p = simulated_studies(sem, ctl, effect=effect, n=n, reps=reps, seed=seed)
        whole = stats.ttest_ind(sem, ctl, equal_var=False).pvalue
        block: dict[str, Any] = {
            "effect": float(effect),
            "power": float(np.mean(p < alpha)),
            "median_p": float(np.median(p)),
            "populations_p": float(whole),
            "n_for_power": n_for_power(
                sem, ctl, effect=effect, target=target, alpha=alpha, reps=reps, seed=seed
            ),
            "means": {"semantic": float(np.mean(sem)), "control": float(np.mean(ctl))},
            "pool": {"semantic": len(sem), "control": len(ctl)},
            **_contrast(sem, ctl, effect),
        }
        if paper_p and session in paper_p:
            e = effect_for_median_p(sem, ctl, paper_p[session], n=n, reps=reps, seed=seed)
            pp = simulated_studies(sem, ctl, effect=e, n=n, reps=reps, seed=seed)
            block["paper_effect"] = {
                "paper_p": float(paper_p[session]),
                "effect": float(e),
                "power": float(np.mean(pp < alpha)),
                "median_p": float(np.median(pp)),
                "n_for_power": n_for_power(
                    sem, ctl, effect=e, target=target, alpha=alpha, reps=reps, seed=seed
                ),
                **_contrast(sem, ctl, e),
            }
        out.sessions[session] = block
    return out


def rich_power_table(pa: PowerAnalysis) -> Any:
    """The power analysis as a Rich table."""
    from rich.table import Table

    t = Table(
        title=f"Power analysis ({pa.metric}; Welch p < {pa.alpha:g}; {pa.reps} resampled "
        f"studies; effect = relative error reduction of the semantic group)"
    )
    cols = (
        "session",
        "effect",
        "semantic vs control",
        "d",
        f"power at n = {pa.n[0]}/{pa.n[1]}",
        "median p",
        f"n per group for power {pa.target:g}",
    )
    for col in cols:
        t.add_column(col, justify="right")
    for s, b in pa.sessions.items():
        blocks = [(b, "")]
        if "paper_effect" in b:
            blocks.append((b["paper_effect"], f" (paper's p {b['paper_effect']['paper_p']:g})"))
        for blk, tag in blocks:
            nn = blk["n_for_power"]
            t.add_row(
                s + tag,
                f"{blk['effect']:+.3f}",
                f"{blk['relative_difference']:+.0%}",
                f"{blk['cohens_d']:+.2f}",
                f"{blk['power']:.2f}",
                f"{blk['median_p']:.3f}",
                "> 2000" if nn is None else str(nn),
            )
    return t
