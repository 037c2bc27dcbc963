"""``baxter-tutor experiment``: the paper's experiments on simulated people.

``experiment learning`` is the robot-learning experiment (section 4, Figure 2); the tutoring
experiment adds ``experiment teaching`` to the same group.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from baxter_tutor.cli import main


@main.group("experiment")
def experiment() -> None:
    """Run the paper's experiments end to end on simulated people."""


def _cohort(seed: int | None, n_experts: int):
    """The bundled cohort, or (with ``seed``) a fresh one simulated with that seed."""
    if seed is None:
        from baxter_tutor.study.experts import cohort

        entries = list(cohort())
        if n_experts > len(entries):
            raise click.BadParameter(
                f"the bundled cohort has {len(entries)} experts", param_hint="--experts"
            )
        return entries[:n_experts]
    from baxter_tutor.data import load_gold_script
    from baxter_tutor.study.experts import simulate_cohort

    return list(simulate_cohort(load_gold_script(), seed=seed, n_experts=n_experts))


@experiment.command("learning")
@click.option(
    "--out",
    "out_dir",
    type=click.Path(path_type=Path, file_okay=False),
    help="Write results.json and learning-experiment.png into this folder.",
)
@click.option(
    "--seed",
    type=int,
    default=None,
    help="Simulate a fresh cohort with this seed instead of the bundled one.",
)
@click.option(
    "--experts",
    "n_experts",
    type=click.IntRange(2, 100),
    default=9,
    show_default=True,
    help="How many simulated experts (the paper had 9).",
)
@click.option("--json", "as_json", is_flag=True, help="Print the results as JSON on stdout.")
def learning(out_dir: Path | None, seed: int | None, n_experts: int, as_json: bool) -> None:
    """DBA-only vs semantic learning for each simulated expert (the paper's Figure 2).

    Each expert's 4 demonstrations are averaged by DBA; the learned motion then goes through
    the query dialogue answered by the simulated expert (the oracle). Both motions are scored
    against the gold standard with both RMSE definitions, and compared by a paired t-test.
    """
    import json

    from rich.console import Console
    from rich.progress import Progress

    from baxter_tutor.study.learning_experiment import run_learning_experiment, write_results

    err = Console(stderr=True)
    entries = _cohort(seed, n_experts)
    settings: dict[str, Any] = {"cohort": "bundled" if seed is None else f"simulated, seed {seed}"}
    settings["n_experts"] = len(entries)
    with Progress(console=err, transient=True) as progress:
        task = progress.add_task("experts", total=len(entries))
        result = run_learning_experiment(
            entries,
            progress=lambda i, n: progress.update(task, completed=i),
            settings=settings,
        )
    if as_json:
        click.echo(json.dumps(result.to_json(), indent=2))
    else:
        out = Console()
        for table in result_tables(result):
            out.print(table)
    if out_dir is not None:
        js, png = write_results(result, out_dir)
        err.print(f"wrote {js} and {png}")


def result_tables(result):  # noqa: ANN001, ANN201 - rich objects
    """Rich tables: per-expert RMSE (both definitions) and the paired t-tests."""
    from rich.table import Table

    from baxter_tutor.study.learning_experiment import METRICS, p_text

    per = Table(title="Learning experiment: RMSE against the gold standard (rad)")
    per.add_column("expert")
    per.add_column("skill", justify="right")
    per.add_column("segs", justify="right")
    per.add_column("lab/redo/unimp/skip", justify="center")
    per.add_column("DBA time", justify="right")
    per.add_column("sem. time", justify="right")
    per.add_column("DBA DTW", justify="right")
    per.add_column("sem. DTW", justify="right")
    for e in result.experts:
        v = e.verdicts
        counts = f"{v['label']}/{v['redo']}/{v['unimportant']}/{e.skipped}"
        skill = "" if e.skill is None else f"{e.skill:.2f}"
        cells = [e.name, skill, str(e.n_segments), counts]
        for m in METRICS:
            better = e.semantic[m] < e.dba[m]
            cells += [f"{e.dba[m]:.4f}", f"[{'green' if better else 'red'}]{e.semantic[m]:.4f}"]
        per.add_row(*cells)
    per.caption = "time = time-normalised RMSE, DTW = DTW-aligned RMSE (docs/metrics.md)"
    tests = Table(title="Paired t-test (scipy.stats.ttest_rel), DBA only vs semantic")
    for col in ("measure", "mean DBA", "mean sem.", "diff.", "t", "p", "better"):
        tests.add_column(col, justify="right")
    for m in METRICS:
        t = result.tests[m]
        tests.add_row(
            "time-normalised" if m == "time_normalised" else "DTW-aligned",
            f"{t['mean_dba']:.4f}",
            f"{t['mean_semantic']:.4f}",
            f"{t['mean_difference']:+.4f}",
            f"{t['t']:.2f}",
            p_text(t["p"]),
            f"{t['semantic_better']}/{t['n']}",
        )
    return [per, tests]
