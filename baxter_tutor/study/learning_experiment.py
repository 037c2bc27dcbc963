"""The learning experiment (the paper's section 4 and Figure 2), with simulated experts.

For every expert of a cohort (the bundled one: 9 experts x 4 demonstrations, the paper's
n = 9) three motions are scored against the gold standard:

1. **DBA alone**: the DTW barycenter average of the demonstrations, as the paper's
   traditional LfD (``learn_motion(project=False)``);
2. **DBA + projection**: that average projected onto its action primitives (ramps and
   holds, :func:`baxter_tutor.learning.projection.fit_primitives`): what the robot learns
   without the dialogue, and what the dialogue asks about;
3. **semantic**: the query dialogue on the projected motion, answered by the simulated
   expert (:class:`~baxter_tutor.study.oracle.OracleExpert`) at **the expert's own skill**:
   every re-demonstration goes through the simulated experts' error model for a single
   subtask (:data:`baxter_tutor.study.experts.REDEMONSTRATION`), from the pose where the last
   kept subtask ended.

Both RMSE definitions of ``docs/metrics.md`` (:func:`baxter_tutor.learning.pipeline.score`)
and paired t-tests (``scipy.stats.ttest_rel``) between each pair of motions.
:func:`run_sweep` repeats this over a grid of skill and error rate. Every result carries
:func:`learning_assumptions` (the experts' error rates, the oracle's thresholds and its
offset correction), which the command prints beside it: simulated experts cannot confirm
the paper.

Figures and the commands that made them: ``docs/results.md``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from baxter_tutor.robot.control_script import ControlScript
from baxter_tutor.robot.joints import Side
from baxter_tutor.robot.trajectory import Trajectory

#: The two error measures, keys of the per-expert figures: docs/metrics.md.
METRICS: tuple[str, str] = ("time_normalised", "dtw")
METRIC_TITLES = {
    "time_normalised": "time-normalised RMSE (rad)",
    "dtw": "DTW-aligned RMSE (rad)",
}


@dataclass(frozen=True)
class ExpertResult:
    """One simulated expert: the error of each learned motion and what the dialogue did.

    ``dba`` (DBA alone), ``projected`` (DBA + projection) and ``semantic`` map a metric of
    :data:`METRICS` to the RMSE (rad) against the gold.
    ``verdicts`` counts the oracle's answers (``label``, ``continue``, ``redo``,
    ``unimportant``);
    ``skipped`` the still segments the dialogue did not ask about; ``labels`` the labels of
    the kept subtasks in order; ``decisions`` the oracle's decision for each asked segment.
    """

    expert: int
    name: str
    skill: float | None
    n_demos: int
    n_segments: int
    dba: dict[str, float]
    projected: dict[str, float]
    semantic: dict[str, float]
    verdicts: dict[str, int]
    skipped: int
    labels: tuple[str, ...]
    gold_labels_found: int
    dba_duration: float
    semantic_duration: float
    chained: dict[str, float] = field(default_factory=dict)
    decisions: tuple[dict[str, Any], ...] = ()

    def to_json(self) -> dict[str, Any]:
        return {
            "expert": self.expert,
            "name": self.name,
            "skill": self.skill,
            "n_demos": self.n_demos,
            "n_segments": self.n_segments,
            "rmse": {
                "dba": {m: self.dba[m] for m in METRICS},
                "dba_projected": {m: self.projected[m] for m in METRICS},
                "semantic": {m: self.semantic[m] for m in METRICS},
                "chained_diagnostic": {m: self.chained[m] for m in self.chained},
            },
            "verdicts": dict(self.verdicts),
            "skipped": self.skipped,
            "labels": list(self.labels),
            "gold_labels_found": self.gold_labels_found,
            "dba_duration": round(self.dba_duration, 3),
            "semantic_duration": round(self.semantic_duration, 3),
            "decisions": list(self.decisions),
        }


@dataclass(frozen=True)
class LearningExperiment:
    """The whole experiment: per-expert results and the paired t-test per metric.

    ``tests[metric]``: DBA alone against semantic: ``t``, ``p`` (two-sided), ``n``,
    ``mean_dba``, ``mean_semantic``, ``mean_difference`` (first minus second; positive = the
    semantic motion is closer), ``semantic_better`` (how many experts have a smaller
    semantic error). ``tests["projected_vs_semantic/<metric>"]`` and
    ``tests["dba_vs_projected/<metric>"]`` the other pairs (the keys stay ``mean_dba`` and
    ``mean_semantic`` for the first and second); ``chained_diagnostic/<metric>`` the test for
    :func:`chained_motion`.
    """

    experts: tuple[ExpertResult, ...]
    tests: dict[str, dict[str, float]]
    n_gold_inputs: int
    settings: dict[str, Any] = field(default_factory=dict)
    assumptions: list[dict[str, Any]] = field(default_factory=list)

    def values(self, method: str, metric: str) -> np.ndarray:
        """RMSE of ``method`` (``"dba"``, ``"projected"`` or ``"semantic"``) per expert, shape
        ``(n_experts,)``."""
        return np.array([getattr(e, method)[metric] for e in self.experts], dtype=float)

    def to_json(self) -> dict[str, Any]:
        return {
            "experiment": "learning",
            "unit": "rad",
            "n_experts": len(self.experts),
            "n_gold_inputs": self.n_gold_inputs,
            "metrics": {m: METRIC_TITLES[m] for m in METRICS},
            "settings": dict(self.settings),
            "assumptions": [dict(a) for a in self.assumptions],
            "tests": {m: dict(v) for m, v in self.tests.items()},
            "experts": [e.to_json() for e in self.experts],
        }


def paired_test(dba: Sequence[float], semantic: Sequence[float]) -> dict[str, float]:
    """Paired t-test of per-expert errors (``scipy.stats.ttest_rel(dba, semantic)``).

    ``t > 0`` means the semantic errors are smaller. With fewer than 2 pairs, or no
    variation at all in the differences, ``t`` and ``p`` are NaN.
    """
    from scipy import stats

    a = np.asarray(dba, dtype=float)
    b = np.asarray(semantic, dtype=float)
    if a.shape != b.shape:
        raise ValueError("the DBA and semantic errors must pair up (same length)")
    out: dict[str, float] = {
        "n": int(a.size),
        "mean_dba": float(a.mean()) if a.size else float("nan"),
        "mean_semantic": float(b.mean()) if b.size else float("nan"),
        "mean_difference": float((a - b).mean()) if a.size else float("nan"),
        "semantic_better": int(np.sum(b < a)),
    }
    diff = a - b
    if a.size < 2 or np.ptp(diff) <= 1e-12 * max(1.0, float(np.abs(diff).max())):
        out["t"] = float("nan")
        out["p"] = float("nan")
    else:
        r = stats.ttest_rel(a, b)
        out["t"] = float(r.statistic)
        out["p"] = float(r.pvalue)
    return out


def _demo_trajectories(expert: Any) -> list[Trajectory]:
    """The demonstrations of one cohort entry: Trajectories, or objects with ``.trajectory``
    (``experts.Demonstration``), or an object with ``.demonstrations`` / ``.demos``."""
    for attr in ("demonstrations", "demos"):
        if hasattr(expert, attr):
            expert = getattr(expert, attr)
            break
    return [d if isinstance(d, Trajectory) else d.trajectory for d in expert]


def chained_motion(dialogue: Any) -> Trajectory:
    """Diagnostic: the kept subtasks joined *relatively*, each continuing from where the
    previous one ended (its joint displacements applied from there), shape ``(n, 7)``.

    :meth:`ExpertDialogue.semantic_motion` keeps each learned piece at its absolute pose in
    the learned motion, so an offset left by a discarded nudge or by a badly executed input
    that was re-demonstrated persists in every later learned piece (a transition jumps back
    to it). Chaining is the other reading of the paper's "progresses to the next motion from
    there". It is reported beside the official semantic motion to show how much the joining
    rule matters, not instead of it. Pieces are put on the 100 Hz grid; the first starts
    where the learned motion starts.
    """
    from baxter_tutor.robot.joints import CONTROL_HZ

    pieces = dialogue.trajectories()
    learned = dialogue.learned_trajectory
    cur = np.asarray(learned.positions[0], dtype=float)
    blocks = [cur.reshape(1, -1)]
    for m in dialogue.hierarchy.motions_in_order():
        piece = pieces[m["trajectory_file"]].select(list(learned.joint_names))
        n = max(2, int(np.ceil(piece.duration * CONTROL_HZ - 1e-9)) + 1)
        q = piece.at(np.linspace(piece.start, piece.end, n))
        q = q - q[0] + cur
        blocks.append(q[1:])
        cur = q[-1]
    q = np.vstack(blocks)
    return Trajectory(np.arange(q.shape[0]) / CONTROL_HZ, q, learned.joint_names)


def _scores(attempt: Trajectory, gold: Trajectory, arm: str) -> dict[str, float]:
    from baxter_tutor.learning.pipeline import score

    s = score(attempt, gold, arm=arm)
    return {
        "time_normalised": float(s["time_normalised_rmse"]["overall"]),
        "dtw": float(s["dtw_rmse"]["overall"]),
    }


def learn_both(demos: Sequence[Trajectory], arm: Side = "left") -> tuple[Trajectory, Any]:
    """DBA alone (the average, shape ``(n, 7)``) and the learned motion projected onto its
    primitives (a :class:`~baxter_tutor.learning.pipeline.LearnedMotion`, as
    ``learn_motion()`` returns it), from one DBA run."""
    from baxter_tutor.learning.pipeline import learn_motion, project_motion

    raw = learn_motion(list(demos), arm=arm, project=False)
    projected = project_motion(raw)
    return raw.trajectory, projected


def run_expert(
    demos: Sequence[Trajectory],
    gold_script: ControlScript,
    gold: Trajectory,
    *,
    expert: int = 1,
    name: str | None = None,
    skill: float | None = None,
    seed: int = 0,
    arm: Side = "left",
    redo_rates: Any = None,
    oracle_kwargs: dict[str, Any] | None = None,
) -> ExpertResult:
    """The three learned motions of one expert's demonstrations, scored on the gold.

    The oracle re-demonstrates at ``skill`` (None: the bundled default 0.8) with the
    single-subtask error model ``redo_rates`` (default
    :data:`~baxter_tutor.study.experts.REDEMONSTRATION`); ``seed`` is the expert's seed.
    """
    from baxter_tutor.dialogue import normalize_label
    from baxter_tutor.dialogue.answers import label_components
    from baxter_tutor.study.experts import DEFAULT_SKILL, REDEMONSTRATION
    from baxter_tutor.study.oracle import OracleExpert

    dba, lm = learn_both(demos, arm)
    oracle = OracleExpert(
        gold_script,
        gold,
        learned=lm.trajectory,
        arm=arm,
        skill=DEFAULT_SKILL if skill is None else float(skill),
        redo_rates=REDEMONSTRATION if redo_rates is None else redo_rates,
        seed=seed,
        **(oracle_kwargs or {}),
    )
    dialogue = oracle.run_dialogue(lm.trajectory, lm.segments, parts=gold_script.parts or None)
    semantic = dialogue.semantic_motion()
    plan = oracle.plan(lm.trajectory, lm.segments)
    verdicts = {"label": 0, "continue": 0, "redo": 0, "unimportant": 0}
    for d in plan.values():
        verdicts[d.verdict] += 1
    kept = dialogue.hierarchy.motions_in_order()
    labels = tuple(str(m["label"]) for m in kept)
    named = {normalize_label(c) for lab in labels for c in label_components(lab)}
    found = sum(1 for i in oracle.inputs if normalize_label(i.label) in named)
    return ExpertResult(
        expert=expert,
        name=name or f"E{expert:02d}",
        skill=skill,
        n_demos=len(demos),
        n_segments=len(lm.segments),
        dba=_scores(dba, gold, arm),
        projected=_scores(lm.trajectory, gold, arm),
        semantic=_scores(semantic, gold, arm),
        verdicts=verdicts,
        skipped=len(dialogue.hierarchy.skipped),
        labels=labels,
        gold_labels_found=found,
        dba_duration=lm.trajectory.duration,
        semantic_duration=semantic.duration,
        chained=_scores(chained_motion(dialogue), gold, arm),
        decisions=tuple(d.to_json() for d in plan.values()),
    )


def run_learning_experiment(
    cohort: Sequence[Any] | None = None,
    *,
    gold_script: ControlScript | None = None,
    gold: Trajectory | None = None,
    arm: Side = "left",
    oracle_kwargs: dict[str, Any] | None = None,
    progress: Callable[[int, int], None] | None = None,
    settings: dict[str, Any] | None = None,
    demo_rates: Any = None,
) -> LearningExperiment:
    """Run the experiment on ``cohort`` (default: the bundled 9 experts x 4 demonstrations).

    Each cohort entry is one expert's demonstrations (see :func:`_demo_trajectories`).
    ``gold_script``/``gold`` default to the bundled gold standard. ``oracle_kwargs`` go to
    every :class:`~baxter_tutor.study.oracle.OracleExpert` (``correct_offsets=False``: the
    re-demonstrations repeat the gold rates from wherever the arm is). ``demo_rates``: the
    error model the cohort's demonstrations were simulated with (default
    :data:`~baxter_tutor.study.experts.WHOLE_SEQUENCE`, the bundled cohort's), recorded in
    the assumptions. ``progress(i, n)`` is called after each expert.
    """
    from baxter_tutor.learning.dba import warm_up
    from baxter_tutor.robot.control_script import run_control_script

    warm_up()  # many fits: the compiled kernels pay for their loading (the same results)
    if gold_script is None:
        from baxter_tutor.data import load_gold_script

        gold_script = load_gold_script()
    if gold is None:
        gold, _ = run_control_script(gold_script)
    if cohort is None:
        from baxter_tutor.study.experts import cohort as bundled

        cohort = bundled()
    entries = list(cohort)
    results = []
    for i, entry in enumerate(entries):
        demos = _demo_trajectories(entry)
        results.append(
            run_expert(
                demos,
                gold_script,
                gold,
                expert=i + 1,
                name=getattr(entry, "expert_id", None),
                skill=getattr(entry, "skill", None),
                seed=int(getattr(entry, "seed", 0)),
                arm=arm,
                oracle_kwargs=oracle_kwargs,
            )
        )
        if progress is not None:
            progress(i + 1, len(entries))
    tests = _tests(results)
    from baxter_tutor.study.experts import DEFAULT_SKILL, REDEMONSTRATION, WHOLE_SEQUENCE

    skills = ", ".join(
        f"{r.name} {DEFAULT_SKILL if r.skill is None else r.skill:.2f}" for r in results
    )
    listed = learning_assumptions(
        skills=skills or "none",
        whole_rates=(WHOLE_SEQUENCE if demo_rates is None else demo_rates).describe(),
        whole_source="assumption: practised experts (the paper: 40 minutes of supervised "
        "practice) leave no input out and add none (docs/experts.md)",
        redo_rates=REDEMONSTRATION.describe(),
        n_demos=", ".join(str(n) for n in sorted({r.n_demos for r in results})),
        oracle_kwargs=oracle_kwargs,
    )
    return LearningExperiment(
        experts=tuple(results),
        tests=tests,
        n_gold_inputs=len(gold_script.inputs),
        settings=dict(settings or {}),
        assumptions=listed,
    )


def learning_assumptions(
    *,
    skills: str,
    whole_rates: str,
    whole_source: str,
    redo_rates: str,
    n_demos: int | str,
    oracle_kwargs: dict[str, Any] | None = None,
) -> list[dict[str, Any]]:
    """``[{name, value, source}]``: what the learning experiment's outcome follows from,
    printed beside it and written into ``results.json`` / ``sweep.json``.

    The oracle's settings are :class:`~baxter_tutor.study.oracle.OracleExpert`'s defaults
    with ``oracle_kwargs`` applied; the rates are
    :meth:`~baxter_tutor.study.experts.ErrorRates.describe` strings.
    """
    from baxter_tutor.study.oracle import (
        DEFAULT_GOOD_COVER,
        DEFAULT_MERGE_COVER,
        DEFAULT_MIN_MOVE,
        DEFAULT_TOLERANCE,
    )

    o = {
        "tolerance": DEFAULT_TOLERANCE,
        "min_move": DEFAULT_MIN_MOVE,
        "good_cover": DEFAULT_GOOD_COVER,
        "merge_cover": DEFAULT_MERGE_COVER,
        "correct_offsets": True,
        **(oracle_kwargs or {}),
    }
    if o["correct_offsets"]:
        offsets = (
            "a re-demonstration drives the input's joints to the gold's pose at the input's "
            "end, from where the dialogue starts it (a careful person stops where the arm "
            "should be); the whole-sequence demonstrations get no such correction. An "
            "assumption in the dialogue's favour: docs/results.md gives the sweep with and "
            "without it (--no-offset-correction)"
        )
    else:
        offsets = (
            "off (--no-offset-correction): a re-demonstration repeats the gold's rates from "
            "wherever the arm is, as the whole-sequence demonstrations do"
        )
    return [
        {
            "name": "simulated",
            "value": "experts and the expert answering the dialogue",
            "source": "simulated people cannot confirm the paper: the result follows from "
            "these assumptions",
        },
        {"name": "skills", "value": skills, "source": "assumption (0 clumsy, 1 machine-like)"},
        {"name": "demonstrations", "value": n_demos, "source": "the paper: at least four"},
        {"name": "whole_sequence_errors", "value": whole_rates, "source": whole_source},
        {
            "name": "redemonstration_errors",
            "value": redo_rates,
            "source": "assumption: one input shown again with the attention on it, about half "
            "the whole-sequence rates, never a skip",
        },
        {
            "name": "oracle_tolerance",
            "value": f"{o['tolerance']:g} rad",
            "source": "design value (about 6 degrees, some 10 cm at the hand), not fitted: "
            "the largest displacement error of a segment the expert accepts",
        },
        {
            "name": "oracle_min_move, good_cover, merge_cover",
            "value": f"{o['min_move']:g} rad, {o['good_cover']:g}, {o['merge_cover']:g}",
            "source": "design values (study/oracle.py)",
        },
        {"name": "correct_offsets", "value": bool(o["correct_offsets"]), "source": offsets},
        {
            "name": "oracle_knows",
            "value": "the gold's labelled control inputs",
            "source": "what a careful expert means; never the demonstrations' truth",
        },
    ]


def _tests(results: Sequence[ExpertResult]) -> dict[str, dict[str, float]]:
    tests = {}
    for m in METRICS:
        dba = [r.dba[m] for r in results]
        proj = [r.projected[m] for r in results]
        sem = [r.semantic[m] for r in results]
        tests[m] = paired_test(dba, sem)
        tests[f"projected_vs_semantic/{m}"] = paired_test(proj, sem)
        tests[f"dba_vs_projected/{m}"] = paired_test(dba, proj)
        tests[f"chained_diagnostic/{m}"] = paired_test(dba, [r.chained[m] for r in results])
    return tests


# ------------------------------------------------------------------------------ output
def p_text(p: float) -> str:
    """``p < 0.001`` or ``p = 0.0123`` (``p = n/a`` for NaN)."""
    if p != p:  # NaN
        return "p = n/a"
    return "p < 0.001" if p < 0.001 else f"p = {p:.3g}"


def plot_learning_experiment(result: LearningExperiment, path: str | Path) -> Path:
    """Box plots in the style of the paper's Figure 2: per metric, DBA alone, DBA +
    projection and semantic, every expert's points joined by a grey line; the paired
    t-tests against the semantic motion in the panel title. A small PNG (9 x 4 in, 90 dpi),
    matplotlib's Agg backend (no display)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    from matplotlib.figure import Figure

    from baxter_tutor.study.plots import SIM_CAPTION, fliers_off, y_span

    fig = Figure(figsize=(9, 4.2), dpi=90)
    axes = fig.subplots(1, 2)
    names = ["DBA alone", "DBA +\nprojection", "semantic"]
    colors = ["tab:red", "tab:orange", "tab:blue"]
    for ax, m in zip(axes, METRICS, strict=True):
        cols = [result.values(k, m) for k in ("dba", "projected", "semantic")]
        ax.boxplot(cols, tick_labels=names, widths=0.5, **fliers_off())
        for row in zip(*cols, strict=True):
            ax.plot([1, 2, 3], row, color="0.75", lw=0.8, zorder=1)
        for k, (v, c) in enumerate(zip(cols, colors, strict=True), start=1):
            ax.scatter(np.full_like(v, float(k)), v, s=14, color=c, zorder=3)
        t1 = result.tests[m]
        t2 = result.tests[f"projected_vs_semantic/{m}"]
        ax.set_title(
            f"{METRIC_TITLES[m]}\nvs semantic: DBA {p_text(t1['p'])}, "
            f"projected {p_text(t2['p'])} (n = {t1['n']})",
            fontsize=8,
        )
        ax.set_ylabel("RMSE vs gold standard (rad)", fontsize=8)
        lo, hi = y_span(np.concatenate(cols))
        ax.set_ylim(lo, hi)
        ax.tick_params(labelsize=7)
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle("Learned motion: DBA alone, DBA + projection, semantic dialogue", fontsize=10)
    fig.text(0.5, 0.01, SIM_CAPTION, ha="center", fontsize=7, color="0.3")
    fig.tight_layout(rect=(0, 0.05, 1, 0.95))
    from baxter_tutor.common.files import atomic_write_figure

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_figure(p, fig)
    return p


def write_results(result: LearningExperiment, out_dir: str | Path) -> tuple[Path, Path]:
    """Write ``results.json`` and ``learning-experiment.png`` into ``out_dir`` (atomically)."""
    import json

    from baxter_tutor.common.files import atomic_write_text

    d = Path(out_dir)
    d.mkdir(parents=True, exist_ok=True)
    js = d / "results.json"
    atomic_write_text(js, json.dumps(result.to_json(), indent=2, allow_nan=True) + "\n")
    png = plot_learning_experiment(result, d / "learning-experiment.png")
    return js, png


# ------------------------------------------------------------------------------ the sweep
#: The sweep's default grid: the expert's skill, and a factor on every error probability.
SWEEP_SKILLS: tuple[float, ...] = (0.3, 0.5, 0.7, 0.9)
SWEEP_SCALES: tuple[float, ...] = (0.5, 1.0, 2.0)


def _sweep_cell(
    job: tuple[int, float, float, int, int, int, Any, dict[str, Any] | None],
) -> dict[str, Any]:
    """One cell of the sweep (a worker's unit): ``n_experts`` fresh experts."""
    from baxter_tutor.robot.control_script import run_control_script
    from baxter_tutor.study.experts import (
        NAIVE_WHOLE_SEQUENCE,
        REDEMONSTRATION,
        simulate_expert,
    )

    index, skill, scale, n_experts, n_demos, seed, script, oracle_kwargs = job
    gold, _ = run_control_script(script)
    whole = NAIVE_WHOLE_SEQUENCE.scaled(scale)
    redo = REDEMONSTRATION.scaled(scale)
    results = []
    for k in range(n_experts):
        s = int(seed) * 100000 + index * 100 + k + 1
        demos = [
            d.trajectory
            for d in simulate_expert(script, n_demos=n_demos, skill=skill, seed=s, rates=whole)
        ]
        results.append(
            run_expert(
                demos,
                script,
                gold,
                expert=k + 1,
                skill=skill,
                seed=s,
                redo_rates=redo,
                oracle_kwargs=oracle_kwargs,
            )
        )
    return _cell_summary(skill, scale, results)


def _cell_summary(skill: float, scale: float, results: Sequence[ExpertResult]) -> dict[str, Any]:
    tests = _tests(results)
    out: dict[str, Any] = {
        "skill": skill,
        "error_scale": scale,
        "n": len(results),
        "mean": {
            method: {m: float(np.mean([getattr(r, method)[m] for r in results])) for m in METRICS}
            for method in ("dba", "projected", "semantic")
        },
        "tests": {k: dict(v) for k, v in tests.items() if not k.startswith("chained")},
        "redo_per_expert": float(np.mean([r.verdicts["redo"] for r in results])),
        "labels_per_expert": float(np.mean([r.verdicts["label"] for r in results])),
        "unimportant_per_expert": float(np.mean([r.verdicts["unimportant"] for r in results])),
        "continue_per_expert": float(np.mean([r.verdicts["continue"] for r in results])),
        "experts": [
            {method: getattr(r, method)["dtw"] for method in ("dba", "projected", "semantic")}
            for r in results
        ],
    }
    for m in METRICS:
        d, sm = out["mean"]["dba"][m], out["mean"]["semantic"][m]
        out.setdefault("semantic_vs_dba", {})[m] = sm / d - 1.0 if d > 0 else math.nan
        pj = out["mean"]["projected"][m]
        out.setdefault("semantic_vs_projected", {})[m] = sm / pj - 1.0 if pj > 0 else math.nan
    return out


def run_sweep(
    gold_script: ControlScript | None = None,
    *,
    skills: Sequence[float] = SWEEP_SKILLS,
    scales: Sequence[float] = SWEEP_SCALES,
    n_experts: int = 6,
    n_demos: int = 4,
    seed: int = 0,
    workers: int = 1,
    progress: Callable[[int, int], None] | None = None,
    oracle_kwargs: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The learning experiment over a grid of expert skill and error rate.

    In each cell ``n_experts`` fresh simulated experts of that ``skill`` make ``n_demos``
    whole-sequence demonstrations with
    :data:`~baxter_tutor.study.experts.NAIVE_WHOLE_SEQUENCE` scaled by the cell's factor
    (wrong joints, overshoots, skipped and extra inputs), and re-demonstrate on request with
    :data:`~baxter_tutor.study.experts.REDEMONSTRATION` scaled by the same factor. Returns
    ``{"settings": ..., "cells": [...], "pooled": ...}`` (each cell: the three motions' mean
    RMSEs, the paired tests, the relative change semantic against DBA alone and against DBA +
    projection, the dialogue's verdict counts, each expert's DTW-aligned RMSEs; ``pooled``:
    the paired test of DBA alone against semantic over every expert of the grid;
    ``assumptions``: :func:`learning_assumptions`). ``oracle_kwargs`` as for
    :func:`run_learning_experiment`.
    """
    if gold_script is None:
        from baxter_tutor.data import load_gold_script

        gold_script = load_gold_script()
    jobs = [
        (
            i * len(scales) + j,
            float(sk),
            float(sc),
            n_experts,
            n_demos,
            seed,
            gold_script,
            oracle_kwargs,
        )
        for i, sk in enumerate(skills)
        for j, sc in enumerate(scales)
    ]
    cells: list[dict[str, Any]] = []
    if workers <= 1:
        for k, job in enumerate(jobs):
            cells.append(_sweep_cell(job))
            if progress is not None:
                progress(k + 1, len(jobs))
    else:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            for k, cell in enumerate(pool.map(_sweep_cell, jobs)):
                cells.append(cell)
                if progress is not None:
                    progress(k + 1, len(jobs))
    pooled = {
        "dtw": paired_test(
            [e["dba"] for c in cells for e in c["experts"]],
            [e["semantic"] for c in cells for e in c["experts"]],
        )
    }
    from baxter_tutor.study.experts import NAIVE_WHOLE_SEQUENCE, REDEMONSTRATION

    scales_text = ", ".join(f"x{sc:g}" for sc in scales)
    listed = learning_assumptions(
        skills=", ".join(f"{sk:g}" for sk in skills) + f" ({n_experts} fresh experts each)",
        whole_rates=f"({NAIVE_WHOLE_SEQUENCE.describe()}) {scales_text}",
        whole_source="assumption: experts 'not well acquainted with robotic motions or with "
        "the control inputs' (the paper) also leave inputs out and add some (docs/experts.md)",
        redo_rates=f"({REDEMONSTRATION.describe()}) {scales_text}",
        n_demos=n_demos,
        oracle_kwargs=oracle_kwargs,
    )
    return {
        "experiment": "learning sweep",
        "assumptions": listed,
        "pooled": pooled,
        "unit": "rad",
        "settings": {
            "skills": list(skills),
            "error_scales": list(scales),
            "n_experts": n_experts,
            "n_demos": n_demos,
            "seed": seed,
            "whole_sequence_rates": "NAIVE_WHOLE_SEQUENCE x scale",
            "redemonstration_rates": "REDEMONSTRATION x scale",
            "oracle": dict(oracle_kwargs or {}),
        },
        "cells": cells,
    }


def plot_sweep(sweep: dict[str, Any], path: str | Path, metric: str = "dtw") -> Path:
    """A heat map of the sweep: the semantic motion's relative change of error against DBA
    alone (blue: the dialogue helps), each cell annotated with the change and the paired
    p. PNG, Agg backend."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    from matplotlib.figure import Figure

    from baxter_tutor.study.plots import SIM_CAPTION

    skills = sweep["settings"]["skills"]
    scales = sweep["settings"]["error_scales"]
    grid = np.full((len(skills), len(scales)), np.nan)
    notes = {}
    for c in sweep["cells"]:
        i, j = skills.index(c["skill"]), scales.index(c["error_scale"])
        grid[i, j] = 100.0 * c["semantic_vs_dba"][metric]
        notes[i, j] = f"{grid[i, j]:+.0f}%\n{p_text(c['tests'][metric]['p'])}"
    fig = Figure(figsize=(6, 4.6), dpi=90)
    ax = fig.subplots()
    lim = max(5.0, float(np.nanmax(np.abs(grid)))) if np.isfinite(grid).any() else 5.0
    im = ax.imshow(grid, cmap="RdBu_r", vmin=-lim, vmax=lim, origin="lower", aspect="auto")
    for (i, j), text in notes.items():
        dark = abs(grid[i, j]) > 0.6 * lim
        ax.text(j, i, text, ha="center", va="center", fontsize=7, color="w" if dark else "k")
    ax.set_xticks(range(len(scales)), [f"x{s:g}" for s in scales])
    ax.set_yticks(range(len(skills)), [f"{s:g}" for s in skills])
    ax.set_xlabel("error rates (wrong joint, overshoot, skip, extra) x factor", fontsize=8)
    ax.set_ylabel("expert skill", fontsize=8)
    ax.set_title(
        f"Semantic vs DBA alone, {METRIC_TITLES[metric]}: change in %\n"
        f"({sweep['settings']['n_experts']} simulated experts per cell)",
        fontsize=9,
    )
    fig.colorbar(im, ax=ax, label="% change of RMSE (negative: the dialogue helps)")
    fig.text(0.5, 0.01, SIM_CAPTION, ha="center", fontsize=6.5, color="0.3")
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    from baxter_tutor.common.files import atomic_write_figure

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_figure(p, fig)
    return p


__all__ = [
    "METRICS",
    "SWEEP_SCALES",
    "SWEEP_SKILLS",
    "learn_both",
    "learning_assumptions",
    "plot_sweep",
    "run_sweep",
    "chained_motion",
    "ExpertResult",
    "LearningExperiment",
    "paired_test",
    "plot_learning_experiment",
    "run_expert",
    "run_learning_experiment",
    "write_results",
]
