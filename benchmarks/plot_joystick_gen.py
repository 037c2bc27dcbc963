"""Plot one demonstration per motion of the second simulated expert (joystick_gen).

For each motion: the recorded positions of the joints it moves (relative to the start, truth
spans shaded), the stick commands, and the truth spans per joint with the truth boundaries.
Saves docs/img/joystick-gen-<motion>.png at dpi 80.

Usage: python benchmarks/plot_joystick_gen.py [--skill 0.6] [--seed 11] [--out docs/img]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from baxter_tutor.study import joystick_gen as jg  # noqa: E402

COLOURS = dict(zip(jg.JOINTS, ["C0", "C1", "C2", "C3", "C4", "C5", "C6"], strict=True))


def plot(demo: jg.Demo, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    moved = [j for j in jg.JOINTS if any(j in s.joints for s in demo.spans)]
    fig, (ax_q, ax_c, ax_s) = plt.subplots(
        3, 1, figsize=(9, 6.4), sharex=True, gridspec_kw={"height_ratios": [3, 1.6, 1.4]}
    )
    t = demo.times
    for s in demo.spans:
        ax_q.axvspan(s.start, s.end, color="0.5", alpha=0.12, lw=0)
    for j in moved:
        k = jg.joint_index(j)
        ax_q.plot(t, demo.positions[:, k] - demo.positions[0, k], color=COLOURS[j], lw=1.2, label=j)
        ax_c.plot(t, demo.command[:, k], color=COLOURS[j], lw=1.0)
    ax_q.set_ylabel("position - start (rad)")
    ax_q.legend(loc="upper right", ncol=len(moved), fontsize=8, frameon=False)
    ax_q.set_title(
        f"{demo.motion}: skill {demo.skill:.2f}, seed {demo.seed}, demo {demo.index} "
        f"({len(demo.spans)} spans, {len(demo.boundaries())} truth boundaries)",
        fontsize=10,
    )
    ax_c.axhline(0, color="0.6", lw=0.6)
    ax_c.set_ylabel("stick")
    ax_c.set_ylim(-1.05, 1.05)
    rows = {j: r for r, j in enumerate(moved)}
    for s in demo.spans:
        for j, d in zip(s.joints, s.directions, strict=True):
            hatch = "////" if s.kind == "correction" else None
            ax_s.broken_barh(
                [(s.start, s.end - s.start)],
                (rows[j] - 0.4, 0.8),
                facecolors=COLOURS[j],
                alpha=0.85 if d > 0 else 0.4,
                hatch=hatch,
                edgecolor="k" if d > 0 else COLOURS[j],
                lw=0.5,
            )
    for b in demo.boundaries():
        for ax in (ax_q, ax_c, ax_s):
            ax.axvline(b, color="k", lw=0.5, ls=":", alpha=0.6)
    ax_s.set_yticks(range(len(moved)), moved)
    ax_s.set_ylim(-0.6, len(moved) - 0.4)
    ax_s.invert_yaxis()
    ax_s.set_ylabel("spans (dark +, pale -)", fontsize=8)
    ax_s.set_xlabel("time (s)")
    ax_s.set_xlim(t[0], t[-1])
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skill", type=float, default=0.6)
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "img")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for name in ("reach_and_place", "wave", "circle"):
        demo = jg.simulate(name, skill=args.skill, seed=args.seed, n_demos=1)[0]
        path = args.out / f"joystick-gen-{name}.png"
        plot(demo, path)
        print(
            path,
            f"{demo.duration:.1f} s",
            len(demo.spans),
            "spans",
            len(demo.boundaries()),
            "boundaries",
        )


if __name__ == "__main__":
    main()
