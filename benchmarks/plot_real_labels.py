"""Plot the real Baxter recordings joint by joint, with the hand annotations overlaid.

Run: ``.venv/bin/python benchmarks/plot_real_labels.py [--out /tmp/real_plots]
[--recording STEM ...] [--window T0 T1] [--joints s0 e1 ...] [--arm left|right]
[--half-window 0.025] [--no-labels]``

For every recording in the shared data directory (``/work/shared/data/real-baxter`` or
``--data``) this draws, for each joint of the moving arm(s) (the arm named at the end of the
file name), its position and a lightly smoothed velocity (central difference over 50 ms) against
time. When ``tests/data/real_labels/<stem>.json`` exists its spans are shaded (green: class 1,
rising; red: class 3, falling) and its boundaries drawn as vertical lines on every panel
(dashed orange for the ones listed as uncertain). ``--window`` zooms into a time range (the
y axes are rescaled to the window). ``--no-labels`` draws the raw data only, as used while
labelling. PNGs go to ``--out``; they are not meant to be committed.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import MultipleLocator  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from real_labels import DATA_DIR, JOINTS, LABELS_DIR, arm_joints, read_recording, velocity  # noqa: E402

SPAN_COLOURS = {1: "tab:green", 3: "tab:red"}


def arm_of(stem: str, ann: dict | None) -> str:
    if ann is not None:
        return ann["arm"]
    last = stem.rsplit("_", 1)[-1]
    return last if last in ("left", "right", "both") else "both"


def plot_one(
    csv_path: Path,
    out: Path,
    window,
    joints_filter,
    half_window: float,
    use_labels: bool,
    labels_dir: Path,
    only_arm: str | None = None,
) -> Path:
    stem = csv_path.stem
    t, cols = read_recording(csv_path)
    ann_path = labels_dir / f"{stem}.json"
    ann = json.loads(ann_path.read_text()) if (use_labels and ann_path.exists()) else None
    arm = arm_of(stem, ann)
    names = arm_joints(cols, arm)
    if only_arm:
        names = [n for n in names if n.startswith(only_arm)]
    if joints_filter:
        names = [n for n in names if n.split("_", 1)[1] in joints_filter]
    grippers = [
        c
        for c in cols
        if c.endswith("gripper")
        and (arm == "both" or c.startswith(arm))
        and (not only_arm or c.startswith(only_arm))
    ]

    if window is not None:
        sel = (t >= window[0]) & (t <= window[1])
    else:
        sel = np.ones_like(t, dtype=bool)
    tw = t[sel]
    nrows = len(names) + (1 if grippers else 0)
    fig, axes = plt.subplots(nrows, 2, figsize=(18, 1.6 * nrows + 1), sharex=True, squeeze=False)
    uncertain = {round(u["time"], 3) for u in ann["uncertain"]} if ann else set()

    def overlay(ax, joint=None):
        if ann is None:
            return
        if joint is not None:
            for s in ann["joints"].get(joint, []):
                ax.axvspan(s["start"], s["end"], color=SPAN_COLOURS[s["class"]], alpha=0.18, lw=0)
        for b in ann["boundaries"]:
            unsure = round(b, 3) in uncertain
            ax.axvline(
                b,
                color="tab:orange" if unsure else "k",
                lw=0.8,
                ls="--" if unsure else "-",
                alpha=0.7,
            )

    for i, name in enumerate(names):
        x = cols[name]
        v = velocity(t, x, half_window)
        axp, axv = axes[i]
        axp.plot(tw, x[sel], lw=1)
        axp.set_ylabel(name, rotation=0, ha="right", fontsize=9)
        rng = np.ptp(x[sel]) if sel.any() else 0.0
        axp.text(0.005, 0.9, f"range {rng:.3f}", transform=axp.transAxes, fontsize=7, va="top")
        axv.plot(tw, v[sel], lw=1, color="tab:purple")
        axv.axhline(0, color="grey", lw=0.5)
        for thr in (0.03, -0.03):
            axv.axhline(thr, color="grey", lw=0.4, ls=":")
        overlay(axp, name)
        overlay(axv, name)
    if grippers:
        axp, axv = axes[-1]
        for g in grippers:
            axp.plot(tw, cols[g][sel], lw=1, label=g)
        axp.set_ylabel("gripper", rotation=0, ha="right", fontsize=9)
        axp.legend(fontsize=7)
        speed = np.sqrt(sum(velocity(t, cols[n], half_window) ** 2 for n in arm_joints(cols, arm)))
        axv.plot(tw, speed[sel], lw=1, color="k")
        axv.set_ylabel("|v| arm", rotation=0, ha="right", fontsize=9)
        overlay(axp)
        overlay(axv)
    span = (tw[-1] - tw[0]) if len(tw) > 1 else 1.0
    major = 0.1 if span <= 2.5 else (0.5 if span <= 6 else 1.0)
    for ax in axes.ravel():
        ax.xaxis.set_major_locator(MultipleLocator(major))
        ax.xaxis.set_minor_locator(MultipleLocator(major / 5))
        ax.grid(True, which="major", lw=0.4, alpha=0.6)
        ax.grid(True, which="minor", lw=0.2, alpha=0.3)
        ax.tick_params(labelsize=7)
        if window is not None:
            ax.set_xlim(*window)
    axes[0, 0].set_title("position (rad)", fontsize=9)
    axes[0, 1].set_title(
        f"velocity (rad/s, central difference over {2 * half_window * 1000:.0f} ms)", fontsize=9
    )
    tag = (
        f"{stem}"
        + (f" ({only_arm} arm only)" if only_arm else "")
        + (f"  [{window[0]:.2f}, {window[1]:.2f}] s" if window else "")
    )
    fig.suptitle(tag + ("  (annotated)" if ann else ""), fontsize=10)
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    suffix = (f"_{only_arm}" if only_arm else "") + (
        f"_{window[0]:.2f}-{window[1]:.2f}" if window else ""
    )
    png = out / f"{stem}{suffix}.png"
    fig.savefig(png, dpi=80)
    plt.close(fig)
    return png


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("/tmp/real_plots"))
    ap.add_argument("--data", type=Path, default=DATA_DIR)
    ap.add_argument("--labels", type=Path, default=LABELS_DIR)
    ap.add_argument("--recording", nargs="*", help="stems (or substrings) to plot; default all")
    ap.add_argument("--window", nargs=2, type=float, metavar=("T0", "T1"))
    ap.add_argument("--joints", nargs="*", choices=JOINTS)
    ap.add_argument(
        "--arm", choices=("left", "right"), help="for two-arm recordings: plot one arm only"
    )
    ap.add_argument(
        "--half-window",
        type=float,
        default=0.025,
        help="half width of the central difference, s (default 0.025: 50 ms)",
    )
    ap.add_argument("--no-labels", action="store_true")
    args = ap.parse_args(argv)
    files = sorted(args.data.glob("*.csv"))
    if args.recording:
        files = [f for f in files if any(r in f.stem for r in args.recording)]
    for f in files:
        png = plot_one(
            f,
            args.out,
            args.window,
            args.joints,
            args.half_window,
            not args.no_labels,
            args.labels,
            args.arm,
        )
        print(png)
    return 0


if __name__ == "__main__":
    sys.exit(main())
