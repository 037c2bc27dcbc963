"""The learning commands from the command line, on the bundled demonstrations."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from baxter_tutor.data import default_demo_paths
from baxter_tutor.robot.joints import POSES
from baxter_tutor.robot.sdk_csv import read_sdk_csv, write_sdk_csv
from baxter_tutor.robot.trajectory import Trajectory

EXE = [sys.executable, "-m", "baxter_tutor.cli"]


def run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([*EXE, *args], capture_output=True, text=True, cwd=cwd)


def test_learn_writes_the_learned_motion_and_its_segments(tmp_path: Path):
    out, seg = tmp_path / "L.csv", tmp_path / "seg.json"
    r = run("learn", *map(str, default_demo_paths()), "-o", str(out), "--segments", str(seg))
    assert r.returncode == 0, r.stderr
    learned = read_sdk_csv(out).arm("left")
    assert learned.n_steps > 1000 and learned.start == 0.0
    segments = json.loads(seg.read_text())
    assert len(segments) >= 5
    assert {"start", "end", "classes", "displacement", "description"} <= set(segments[0])
    assert segments[-1]["end"] == round(learned.end, 4)
    assert all(a["end"] == b["start"] for a, b in zip(segments, segments[1:], strict=False))


def test_learn_no_projection_writes_the_dba_average(tmp_path: Path):
    """With the projection (default) a joint the segments call still does not move there,
    except where a hold would leave the demonstrations' spread (then the average is kept, and
    it drifts less than the noise); ``--no-projection`` writes the average, where it drifts."""
    paths = list(map(str, default_demo_paths()))
    for flag, name in (([], "proj"), (["--no-projection"], "raw")):
        r = run(
            "learn",
            *paths,
            "-o",
            str(tmp_path / f"{name}.csv"),
            "--segments",
            str(tmp_path / f"{name}.json"),
            *flag,
        )
        assert r.returncode == 0, r.stderr
    drift = {}
    for name in ("proj", "raw"):
        q = read_sdk_csv(tmp_path / f"{name}.csv").arm("left").positions
        segs = json.loads((tmp_path / f"{name}.json").read_text())
        drift[name] = np.array(
            [
                float(np.ptp(q[round(s["start"] * 100) : round(s["end"] * 100) + 1, j]))
                for s in segs
                for j, c in enumerate(s["classes"])
                if c == 2
            ]
        )
    held = drift["proj"] < 1e-4  # exact holds, up to the CSV's rounding
    assert held.mean() >= 0.9, drift["proj"]
    assert drift["proj"].max() < 0.01
    assert drift["raw"].max() > 0.01 and (drift["raw"] < 1e-4).mean() < 0.5


def test_segment_json_on_one_demonstration():
    r = run("segment", str(default_demo_paths()[0]), "--json")
    assert r.returncode == 0, r.stderr
    segments = json.loads(r.stdout)
    moving = [s for s in segments if any(c != 2 for c in s["classes"])]
    assert len(moving) >= 9  # the 9 gold inputs, plus any nudge or correction
    assert all(len(s["classes"]) == 7 == len(s["displacement"]) for s in segments)


def test_score_json_has_both_definitions_per_joint():
    r = run("score", str(default_demo_paths()[0]), "--json")
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout)
    for key in ("time_normalised_rmse", "dtw_rmse"):
        assert 0 < result[key]["overall"] < 1
        assert set(result[key]["per_joint"]) == set(result["joints"])
    assert result["dtw_rmse"]["overall"] <= result["time_normalised_rmse"]["overall"]


def test_learn_refuses_one_demonstration(tmp_path: Path):
    r = run("learn", str(default_demo_paths()[0]), "-o", str(tmp_path / "L.csv"))
    assert r.returncode == 2
    assert "at least two demonstrations" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "L.csv").exists()


def test_learn_refuses_a_constant_recording(tmp_path: Path):
    still = tmp_path / "still.csv"
    t = 0.5 + np.arange(500) / 100
    q = np.tile(POSES["untuck"]["left"], (500, 1))
    write_sdk_csv(still, Trajectory(t, q, [f"left_{j}" for j in "s0 s1 e0 e1 w0 w1 w2".split()]))
    r = run("learn", str(default_demo_paths()[0]), str(still), "-o", str(tmp_path / "L.csv"))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "still.csv" in r.stderr


def test_learn_refuses_demonstrations_of_different_arms(tmp_path: Path):
    demo = read_sdk_csv(default_demo_paths()[0])
    right = tmp_path / "right.csv"
    # Move the right arm instead of the left: the mirror of the left arm's motion.
    left = demo.arm("left").positions
    mirrored = left * np.array([-1, 1, -1, 1, -1, 1, -1])
    names = [f"right_{j}" for j in "s0 s1 e0 e1 w0 w1 w2".split()]
    write_sdk_csv(right, Trajectory(demo.times, mirrored, names))
    r = run("learn", str(default_demo_paths()[1]), str(right), "-o", str(tmp_path / "L.csv"))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "right" in r.stderr


def test_calibrate_the_shipped_labelled_file():
    from baxter_tutor.learning.calibration import calibrate_file
    from baxter_tutor.learning.primitives import DEFAULT_ETA

    path = Path(__file__).resolve().parent.parent / "baxter_tutor/learning/data/labelled.csv"
    r = run("calibrate", str(path), "--json")
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout)
    assert result["eta"] == calibrate_file(path).eta
    # the default comes from a real recording; the simulated file leaves eta open
    assert result["eta_range"][0] < result["eta"] < result["eta_range"][1] < DEFAULT_ETA
