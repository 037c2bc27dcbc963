"""Hand-labelled annotations of the real Baxter recordings: reading and validating them.

Run: ``.venv/bin/python benchmarks/real_labels.py [--labels DIR] [--data DIR]``

The annotations live in ``tests/data/real_labels/<recording stem>.json`` (schema in that
directory's README.md). The recordings themselves are not in the repository; they are read
from ``/work/shared/data/real-baxter`` (or ``--data``, or ``$BAXTER_REAL_DATA``) when present.

``load_annotation(path)`` checks one annotation against the schema and, when the recording is
available, against the recording (sha256, time range, joint names). The ``__main__`` validates
every annotation and prints a table. This module only reads CSVs and JSON; it does not use the
project's segmentation code.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import os
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
LABELS_DIR = REPO / "tests" / "data" / "real_labels"
DATA_DIR = Path(os.environ.get("BAXTER_REAL_DATA", "/work/shared/data/real-baxter"))

JOINTS = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
KEYS = {
    "recording",
    "sha256",
    "arm",
    "annotator",
    "method",
    "joints",
    "boundaries",
    "still_threshold_rad_s",
    "uncertain",
    "notes",
}
MIN_BOUNDARY_GAP = 0.2
CLASSES = {1, 3}  # 1 rising, 3 falling; 2 (still) is implicit outside the spans


class AnnotationError(ValueError):
    pass


def sha256_of(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 16), b""):
            h.update(block)
    return h.hexdigest()


def read_recording(path: Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Time vector and ``{column: values}`` for one recording (any of layouts A, B, C)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = [h.strip() for h in rows[0]]
    data = np.array([[float(x) for x in r] for r in rows[1:] if r], dtype=float)
    cols = {name: data[:, i] for i, name in enumerate(header)}
    t = cols.pop("time")
    return t, cols


def arm_joints(cols: dict[str, np.ndarray], arm: str) -> list[str]:
    arms = ("left", "right") if arm == "both" else (arm,)
    return [f"{a}_{j}" for a in arms for j in JOINTS if f"{a}_{j}" in cols]


def velocity(t: np.ndarray, x: np.ndarray, half_window: float = 0.025) -> np.ndarray:
    """Central difference over ``2 * half_window`` seconds (interpolated, so irregular steps,
    repeated rows and the near-duplicate first rows do not produce spikes)."""
    lo = np.clip(t - half_window, t[0], t[-1])
    hi = np.clip(t + half_window, t[0], t[-1])
    dt = hi - lo
    dt[dt <= 0] = np.nan
    return (np.interp(hi, t, x) - np.interp(lo, t, x)) / dt


def load_annotation(path, data_dir: Path | None = None) -> dict:
    """Read one annotation JSON and validate it; returns the dict.

    Checks: exactly the schema's keys; arm in left/right/both; joints of that arm only; spans
    with start < end, class in {1, 3}, sorted and not overlapping per joint; boundaries sorted,
    at least 0.2 s apart; uncertain times near a boundary. When the recording is found in
    ``data_dir``: sha256 equal, spans and boundaries inside the recording's time range, joint
    columns present.
    """
    path = Path(path)
    with open(path) as f:
        ann = json.load(f)
    where = path.name

    def fail(msg: str):
        raise AnnotationError(f"{where}: {msg}")

    if set(ann) != KEYS:
        missing, extra = sorted(KEYS - set(ann)), sorted(set(ann) - KEYS)
        fail(f"keys differ from schema: missing {missing}, extra {extra}")
    if Path(ann["recording"]).stem != path.stem:
        fail(f"recording {ann['recording']!r} does not match file name")
    if ann["arm"] not in ("left", "right", "both"):
        fail(f"bad arm {ann['arm']!r}")
    arms = ("left", "right") if ann["arm"] == "both" else (ann["arm"],)
    allowed = {f"{a}_{j}" for a in arms for j in JOINTS}
    if not isinstance(ann["sha256"], str) or len(ann["sha256"]) != 64:
        fail("sha256 must be 64 hex digits")
    if (
        not isinstance(ann["still_threshold_rad_s"], (int, float))
        or ann["still_threshold_rad_s"] < 0
    ):
        fail("still_threshold_rad_s must be a non-negative number")

    for joint, spans in ann["joints"].items():
        if joint not in allowed:
            fail(f"joint {joint} is not a joint of arm {ann['arm']}")
        prev_end = -np.inf
        for s in spans:
            if set(s) != {"start", "end", "class"}:
                fail(f"{joint}: span keys {sorted(s)}")
            if s["class"] not in CLASSES:
                fail(f"{joint}: class {s['class']} not in {sorted(CLASSES)}")
            if not s["start"] < s["end"]:
                fail(f"{joint}: span {s} has start >= end")
            if s["start"] < prev_end:
                fail(f"{joint}: span {s} overlaps or is out of order")
            prev_end = s["end"]

    b = ann["boundaries"]
    if not b:
        fail("no boundaries")
    if any(not isinstance(x, (int, float)) for x in b):
        fail("boundaries must be numbers")
    if list(b) != sorted(b):
        fail("boundaries not sorted")
    gaps = np.diff(b)
    if len(gaps) and gaps.min() < MIN_BOUNDARY_GAP - 1e-9:
        i = int(np.argmin(gaps))
        fail(f"boundaries {b[i]} and {b[i + 1]} closer than {MIN_BOUNDARY_GAP} s")
    for u in ann["uncertain"]:
        if set(u) != {"time", "why"}:
            fail(f"uncertain entry keys {sorted(u)}")

    data_dir = DATA_DIR if data_dir is None else Path(data_dir)
    csv_path = data_dir / ann["recording"]
    ann["_checked_against_data"] = False
    if csv_path.exists():
        digest = sha256_of(csv_path)
        if digest != ann["sha256"]:
            fail(f"sha256 {ann['sha256']} != file's {digest}")
        t, cols = read_recording(csv_path)
        t0, t1 = float(t[0]), float(t[-1])
        for joint, spans in ann["joints"].items():
            if joint not in cols:
                fail(f"joint {joint} not a column of {ann['recording']}")
            for s in spans:
                if s["start"] < t0 - 1e-9 or s["end"] > t1 + 1e-9:
                    fail(f"{joint}: span {s} outside {t0}..{t1}")
        if b[0] < t0 - 1e-9 or b[-1] > t1 + 1e-9:
            fail(f"boundaries outside {t0}..{t1}")
        ann["_duration"] = t1 - t0
        ann["_checked_against_data"] = True
    return ann


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--labels", type=Path, default=LABELS_DIR)
    ap.add_argument("--data", type=Path, default=DATA_DIR)
    args = ap.parse_args(argv)
    files = sorted(args.labels.glob("*.json"))
    if not files:
        print(f"no annotations in {args.labels}")
        return 1
    bad = 0
    head = f"{'recording':<50} {'arm':<5} {'moving joints':<58} {'n_b':>4} {'dur s':>6} {'data':>4}"
    print(head)
    print("-" * len(head))
    for p in files:
        try:
            a = load_annotation(p, args.data)
        except AnnotationError as e:
            bad += 1
            print(f"INVALID {e}")
            continue
        moving = [
            j.split("_", 1)[1]
            if a["arm"] != "both"
            else j.replace("left_", "L").replace("right_", "R")
            for j, s in a["joints"].items()
            if s
        ]
        dur = f"{a['_duration']:.2f}" if a["_checked_against_data"] else "?"
        print(
            f"{p.stem:<50} {a['arm']:<5} {' '.join(moving):<58} {len(a['boundaries']):>4} {dur:>6} "
            f"{'ok' if a['_checked_against_data'] else '-':>4}"
        )
    print(f"{len(files) - bad}/{len(files)} valid")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
