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
    help="Write results.json and learning-experiment.png (with --sweep also sweep.json and "
    "learning-sweep.png) into this folder.",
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
    help="How many simulated experts (the paper had 9); with --sweep, per cell.",
)
@click.option(
    "--sweep",
    is_flag=True,
    help="Instead of the cohort: a grid of expert skill (0.3-0.9) and error rate (x0.5-x2) "
    "with fresh experts per cell, where the dialogue helps and where not.",
)
@click.option(
    "--workers", type=click.IntRange(1, 16), default=1, show_default=True, help="Sweep only."
)
@click.option("--json", "as_json", is_flag=True, help="Print the results as JSON on stdout.")
def learning(
    out_dir: Path | None,
    seed: int | None,
    n_experts: int,
    sweep: bool,
    workers: int,
    as_json: bool,
) -> None:
    """DBA alone, DBA + projection and the semantic dialogue for each simulated expert (the
    paper's Figure 2).

    Each expert's demonstrations are averaged by DBA (the paper's DBA alone), projected onto
    the action primitives, and the projected motion goes through the query dialogue answered
    by the simulated expert at the expert's own skill (its re-demonstrations go through the
    error model). The three motions are scored against the gold standard with both RMSE
    definitions and compared by paired t-tests. Simulated experts cannot confirm the paper.
    """
    import json

    from rich.console import Console
    from rich.progress import Progress

    err = Console(stderr=True)
    if sweep:
        _sweep(out_dir, seed, n_experts if n_experts != 9 else 6, workers, as_json, err)
        return
    from baxter_tutor.study.learning_experiment import run_learning_experiment, write_results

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


def _sweep(
    out_dir: Path | None, seed: int | None, n_experts: int, workers: int, as_json: bool, err: Any
) -> None:
    import json

    from rich.console import Console
    from rich.progress import Progress

    from baxter_tutor.study.learning_experiment import plot_sweep, run_sweep

    with Progress(console=err, transient=True) as progress:
        task = progress.add_task("sweep cells", total=None)
        result = run_sweep(
            seed=0 if seed is None else seed,
            n_experts=n_experts,
            workers=workers,
            progress=lambda i, n: progress.update(task, completed=i, total=n),
        )
    if as_json:
        click.echo(json.dumps(result, indent=2))
    else:
        Console().print(sweep_table(result))
    if out_dir is not None:
        from baxter_tutor.common.files import atomic_write_text

        out_dir.mkdir(parents=True, exist_ok=True)
        js = out_dir / "sweep.json"
        atomic_write_text(js, json.dumps(result, indent=2) + "\n")
        png = plot_sweep(result, out_dir / "learning-sweep.png")
        err.print(f"wrote {js} and {png}")


def sweep_table(result: dict[str, Any]) -> Any:
    """The sweep as a Rich table: per cell the three motions' mean DTW-aligned RMSE."""
    from rich.table import Table

    from baxter_tutor.study.learning_experiment import p_text

    n = result["settings"]["n_experts"]
    t = Table(title=f"Learning sweep: mean DTW-aligned RMSE (rad), {n} simulated experts per cell")
    for col in (
        "skill",
        "errors",
        "DBA alone",
        "DBA + proj.",
        "semantic",
        "sem. vs DBA",
        "paired p",
        "better",
        "redo/expert",
    ):
        t.add_column(col, justify="right")
    for c in result["cells"]:
        m = c["mean"]
        test = c["tests"]["dtw"]
        change = c["semantic_vs_dba"]["dtw"]
        t.add_row(
            f"{c['skill']:g}",
            f"x{c['error_scale']:g}",
            f"{m['dba']['dtw']:.4f}",
            f"{m['projected']['dtw']:.4f}",
            f"[{'green' if change < 0 else 'red'}]{m['semantic']['dtw']:.4f}",
            f"{change:+.0%}",
            p_text(test["p"]),
            f"{test['semantic_better']}/{test['n']}",
            f"{c['redo_per_expert']:.1f}",
        )
    pooled = result.get("pooled", {}).get("dtw")
    if pooled:
        t.caption = (
            f"All {pooled['n']} experts: DBA alone {pooled['mean_dba']:.4f}, semantic "
            f"{pooled['mean_semantic']:.4f}, paired {p_text(pooled['p'])}, semantic better for "
            f"{pooled['semantic_better']}. Simulated experts."
        )
    return t


def result_tables(result: Any) -> list[Any]:
    """Rich tables: per-expert RMSE (three motions, both definitions) and the paired tests."""
    from rich.table import Table

    from baxter_tutor.study.learning_experiment import METRICS, p_text

    per = Table(title="Learning experiment: RMSE against the gold standard (rad)")
    for col in ("expert", "skill", "segs", "lab/cont/redo/unimp/skip"):
        per.add_column(col, justify="right" if col != "expert" else "left")
    for m in METRICS:
        short = "time" if m == "time_normalised" else "DTW"
        for name in ("DBA", "proj.", "sem."):
            per.add_column(f"{name} {short}", justify="right")
    for e in result.experts:
        v = e.verdicts
        counts = f"{v['label']}/{v['continue']}/{v['redo']}/{v['unimportant']}/{e.skipped}"
        skill = "" if e.skill is None else f"{e.skill:.2f}"
        cells = [e.name, skill, str(e.n_segments), counts]
        for m in METRICS:
            better = e.semantic[m] < e.dba[m]
            cells += [
                f"{e.dba[m]:.4f}",
                f"{e.projected[m]:.4f}",
                f"[{'green' if better else 'red'}]{e.semantic[m]:.4f}",
            ]
        per.add_row(*cells)
    per.caption = (
        "DBA = DBA alone (the paper's), proj. = DBA + projection onto the primitives, sem. = "
        "the dialogue; time = time-normalised, DTW = DTW-aligned RMSE (docs/metrics.md). "
        "Simulated experts."
    )
    tests = Table(title="Paired t-tests (scipy.stats.ttest_rel)")
    for col in ("measure", "pair", "mean first", "mean second", "diff.", "t", "p", "2nd better"):
        tests.add_column(col, justify="right")
    pairs = (
        ("", "DBA alone / semantic"),
        ("projected_vs_semantic/", "DBA + proj. / semantic"),
        ("dba_vs_projected/", "DBA alone / DBA + proj."),
    )
    for m in METRICS:
        for prefix, label in pairs:
            t = result.tests[f"{prefix}{m}"]
            tests.add_row(
                "time-normalised" if m == "time_normalised" else "DTW-aligned",
                label,
                f"{t['mean_dba']:.4f}",
                f"{t['mean_semantic']:.4f}",
                f"{t['mean_difference']:+.4f}",
                f"{t['t']:.2f}",
                p_text(t["p"]),
                f"{t['semantic_better']}/{t['n']}",
            )
    return [per, tests]
