"""The real Baxter recordings of ``../shared/data/real-baxter`` and their hand labels.

The recordings are not in the repository; a test that needs them calls :func:`require`,
which skips with the reason when the shared folder is absent (CI always has it).

:func:`load` reads them with ``robot.sdk_csv.read_sdk_csv``, which knows their three
layouts (17 columns, 15 without grippers, one arm's 9 columns).
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import pytest

from baxter_tutor.robot.trajectory import Trajectory

REAL_DIR = Path(os.environ.get("BAXTER_REAL_DATA", "/work/shared/data/real-baxter"))
LABELS_DIR = Path(__file__).resolve().parent / "data" / "real_labels"

#: The real oscillation (there is no real "goodbye wave" in the shared data): shoulder yaw
#: s0 sweeps side to side, -1.34 -> -1.66 -> -0.84 -> -1.29 rad, between 5 and 10 s.
WAVE = "shibatalab_calibration_motion1_left.csv"
#: The part of it used where a short file is enough: rest, the sweeps, rest after them.
WAVE_SPAN = (3.0, 10.1)


def require() -> Path:
    """The folder of real recordings, or skip the test saying why."""
    if not REAL_DIR.is_dir():
        pytest.skip(f"the real recordings are not here: {REAL_DIR} is absent")
    return REAL_DIR


def names() -> list[str]:
    """File names of the recordings that have hand labels."""
    return sorted(p.stem + ".csv" for p in LABELS_DIR.glob("*.json"))


def labels(name: str) -> dict:
    """The hand labels of recording ``name`` (tests/data/real_labels/<stem>.json), checked
    against the recording itself: the labels are keyed by its sha256, so a changed or
    different file is an error here, not a silently wrong truth."""
    doc = json.loads((LABELS_DIR / (Path(name).stem + ".json")).read_text())
    digest = hashlib.sha256((require() / name).read_bytes()).hexdigest()
    if doc["sha256"] != digest:
        raise AssertionError(
            f"{name}: sha256 {digest} is not the one the labels were made on ({doc['sha256']})"
        )
    return doc


def load(name: str) -> Trajectory:
    """Recording ``name`` as a Trajectory of the joints (and grippers) it has."""
    from baxter_tutor.robot.sdk_csv import read_sdk_csv

    return read_sdk_csv(require() / name)


def moving_arm(name: str) -> Trajectory:
    """The labelled arm(s) of recording ``name``."""
    traj = load(name)
    arm = labels(name)["arm"]
    return traj if arm == "both" else traj.arm(arm)
