"""The learning experiment (the paper's section 4 and Figure 2), with simulated experts.

For every expert of a cohort (the bundled one: 9 experts x 4 demonstrations, the paper's
n = 9): learn the motion from its demonstrations without the dialogue (:func:`learn_motion`: DBA,
segmentation, projection onto the primitives; "DBA only" in the tables), then run
the query dialogue on that learned motion with the simulated expert
(:class:`~baxter_tutor.study.oracle.OracleExpert`) and take the semantic motion it yields. Both are
scored against the gold standard with both RMSE definitions of ``docs/metrics.md``
(:func:`baxter_tutor.learning.pipeline.score`: time-normalised and DTW-aligned, over the arm's
7 joints), and a paired t-test (``scipy.stats.ttest_rel``) compares them per definition.

Figures and the commands that made them: ``docs/results.md``.
"""

from __future__ import annotations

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

    ``dba``/``semantic`` map a metric of :data:`METRICS` to the RMSE (rad) against the gold.
    ``verdicts`` counts the oracle's answers (``label``, ``redo``, ``unimportant``);
    ``skipped`` the still segments the dialogue did not ask about; ``labels`` the labels of
    the kept subtasks in order; ``decisions`` the oracle's decision for each asked segment.
    """

    expert: int
    name: str
    skill: float | None
    n_demos: int
    n_segments: int
    dba: dict[str, float]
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

    ``tests[metric]``: ``t``, ``p`` (two-sided), ``n``, ``mean_dba``, ``mean_semantic``,
    ``mean_difference`` (DBA minus semantic; positive = the semantic motion is closer),
    ``semantic_better`` (how many experts have a smaller semantic error). The keys
    ``chained_diagnostic/<metric>`` hold the same test for :func:`chained_motion`.
    """

    experts: tuple[ExpertResult, ...]
    tests: dict[str, dict[str, float]]
    n_gold_inputs: int
    settings: dict[str, Any] = field(default_factory=dict)

    def values(self, method: str, metric: str) -> np.ndarray:
        """RMSE of ``method`` (``"dba"`` or ``"semantic"``) per expert, shape ``(n_experts,)``."""
        return np.array([getattr(e, method)[metric] for e in self.experts], dtype=float)

    def to_json(self) -> dict[str, Any]:
        return {
            "experiment": "learning",
            "unit": "rad",
            "n_experts": len(self.experts),
            "n_gold_inputs": self.n_gold_inputs,
            "metrics": {m: METRIC_TITLES[m] for m in METRICS},
            "settings": dict(self.settings),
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


def run_expert(
    demos: Sequence[Trajectory],
    gold_script: ControlScript,
    gold: Trajectory,
    *,
    expert: int = 1,
    name: str | None = None,
    skill: float | None = None,
    arm: Side = "left",
    oracle_kwargs: dict[str, Any] | None = None,
) -> ExpertResult:
    """DBA-only and semantic learning for one expert's demonstrations, scored on the gold."""
    from baxter_tutor.dialogue import normalize_label
    from baxter_tutor.dialogue.answers import label_components
    from baxter_tutor.learning.pipeline import learn_motion
    from baxter_tutor.study.oracle import OracleExpert

    lm = learn_motion(list(demos), arm=arm)
    oracle = OracleExpert(
        gold_script, gold, learned=lm.trajectory, arm=arm, **(oracle_kwargs or {})
    )
    dialogue = oracle.run_dialogue(lm.trajectory, lm.segments)
    semantic = dialogue.semantic_motion()
    plan = oracle.plan(lm.trajectory, lm.segments)
    verdicts = {"label": 0, "redo": 0, "unimportant": 0}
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
        dba=_scores(lm.trajectory, gold, arm),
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
    oracle_kwargs: dict[str, float] | None = None,
    progress: Callable[[int, int], None] | None = None,
    settings: dict[str, Any] | None = None,
) -> LearningExperiment:
    """Run the experiment on ``cohort`` (default: the bundled 9 experts x 4 demonstrations).

    Each cohort entry is one expert's demonstrations (see :func:`_demo_trajectories`).
    ``gold_script``/``gold`` default to the bundled gold standard. ``progress(i, n)`` is
    called after each expert.
    """
    from baxter_tutor.robot.control_script import run_control_script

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
                arm=arm,
                oracle_kwargs=oracle_kwargs,
            )
        )
        if progress is not None:
            progress(i + 1, len(entries))
    tests = {}
    for m in METRICS:
        tests[m] = paired_test([r.dba[m] for r in results], [r.semantic[m] for r in results])
        tests[f"chained_diagnostic/{m}"] = paired_test(
            [r.dba[m] for r in results], [r.chained[m] for r in results]
        )
    return LearningExperiment(
        experts=tuple(results),
        tests=tests,
        n_gold_inputs=len(gold_script.inputs),
        settings=dict(settings or {}),
    )


# ------------------------------------------------------------------------------ output
def p_text(p: float) -> str:
    """``p < 0.001`` or ``p = 0.0123`` (``p = n/a`` for NaN)."""
    if p != p:  # NaN
        return "p = n/a"
    return "p < 0.001" if p < 0.001 else f"p = {p:.3g}"


def plot_learning_experiment(result: LearningExperiment, path: str | Path) -> Path:
    """Box plots in the style of the paper's Figure 2: per metric, DBA only vs semantic.

    Each panel shows the two boxes, every expert's point and a grey line joining each
    expert's pair; the paired t-test's p is in the panel title. A small PNG (8 x 3.6 in,
    90 dpi), drawn with matplotlib's Agg backend (no display).
    """
    import matplotlib

    matplotlib.use("Agg", force=True)
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 3.6), dpi=90)
    axes = fig.subplots(1, 2)
    for ax, m in zip(axes, METRICS, strict=True):
        a = result.values("dba", m)
        b = result.values("semantic", m)
        ax.boxplot([a, b], tick_labels=["DBA only", "semantic"], widths=0.5)
        for x0, x1 in zip(a, b, strict=True):
            ax.plot([1, 2], [x0, x1], color="0.75", lw=0.8, zorder=1)
        ax.scatter(np.ones_like(a), a, s=14, color="tab:red", zorder=3)
        ax.scatter(np.full_like(b, 2.0), b, s=14, color="tab:blue", zorder=3)
        t = result.tests[m]
        title = f"{METRIC_TITLES[m]}\npaired t-test {p_text(t['p'])}, n = {t['n']}"
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("RMSE vs gold standard (rad)", fontsize=8)
        ax.set_ylim(bottom=0)
        ax.tick_params(labelsize=8)
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle("Learned motion: DBA alone vs semantic dialogue (simulated experts)", fontsize=10)
    fig.tight_layout()
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(p, format="png")
    return p


def write_results(result: LearningExperiment, out_dir: str | Path) -> tuple[Path, Path]:
    """Write ``results.json`` and ``learning-experiment.png`` into ``out_dir`` (atomically)."""
    import json

    from baxter_tutor.session.store import atomic_write_text

    d = Path(out_dir)
    d.mkdir(parents=True, exist_ok=True)
    js = d / "results.json"
    atomic_write_text(js, json.dumps(result.to_json(), indent=2, allow_nan=True) + "\n")
    png = plot_learning_experiment(result, d / "learning-experiment.png")
    return js, png


__all__ = [
    "METRICS",
    "chained_motion",
    "ExpertResult",
    "LearningExperiment",
    "paired_test",
    "plot_learning_experiment",
    "run_expert",
    "run_learning_experiment",
    "write_results",
]
