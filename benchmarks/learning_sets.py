"""The data sets the learning benchmarks measure on, none written with the learning code.

* the bundled cohort (``study.experts.cohort()``: 9 simulated experts x 4 demonstrations of
  the gold standard; truth ``experts.true_boundaries``);
* the second generator (``study.joystick_gen``, written from another spec; truth its command
  spans, ``truth_boundaries``): 3 motions x 9 experts x 4 demonstrations per seed;
* the nine real Baxter recordings with their hand labels (``tests/data/real_labels``; read
  from ``../shared/data/real-baxter`` by ``tests/real_recordings.py``).

Also the velocities the ruptures baselines see and their penalty calibration.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "tests"))

import real_recordings as real  # noqa: E402

from baxter_tutor.robot.trajectory import Trajectory  # noqa: E402

TOL = 0.2


def need_real() -> None:
    """Stop with a clear message (exit 1) when the real recordings are not here: a benchmark
    has no pytest to turn ``real_recordings.require``'s skip into a reason."""
    if not real.REAL_DIR.is_dir():
        raise SystemExit(
            f"the real recordings are not here: {real.REAL_DIR} is absent (set "
            "BAXTER_REAL_DATA to the folder of ../shared/data/real-baxter)"
        )


MOTIONS = ("reach_and_place", "wave", "circle")
SEEDS = (0, 1, 2)


@dataclass(frozen=True)
class Case:
    """One single demonstration with its true boundaries (s, on its own clock)."""

    set: str
    key: str
    traj: Trajectory
    truth: np.ndarray


def cohort_cases() -> Iterator[Case]:
    from baxter_tutor.learning.evaluation import interior
    from baxter_tutor.study.experts import cohort, true_boundaries

    for rec in cohort():
        for k, d in enumerate(rec.demos):
            tr = d.trajectory.arm("left")
            yield Case(
                "cohort", f"{rec.expert_id}/{k}", tr, interior(true_boundaries(d), tr.start, tr.end)
            )


def gen2_cases(seeds: tuple[int, ...] = SEEDS) -> Iterator[Case]:
    from baxter_tutor.learning.evaluation import interior
    from baxter_tutor.study import joystick_gen as jg

    names = tuple(f"left_{j}" for j in jg.JOINTS)
    for seed in seeds:
        for motion in MOTIONS:
            for e, demos in enumerate(jg.cohort(motion, seed=seed)):
                for d in demos:
                    tr = Trajectory(d.times, d.positions, names)
                    truth = interior(jg.truth_boundaries(d.spans), tr.start, tr.end)
                    yield Case("gen2", f"{seed}/{motion}/E{e}/{d.index}", tr, truth)


def real_cases() -> Iterator[Case]:
    from baxter_tutor.learning.evaluation import interior

    need_real()
    for name in real.names():
        tr = real.moving_arm(name)
        truth = interior(real.labels(name)["boundaries"], tr.start, tr.end)
        yield Case("real", name, tr, truth)


def velocities(traj: Trajectory) -> tuple[Trajectory, np.ndarray]:
    """The uniform recording and its Savitzky-Golay velocity (0.11 s), what ruptures sees."""
    from baxter_tutor.learning.segmentation import estimate_velocity, uniform

    u = uniform(traj)
    return u, estimate_velocity(u.positions)


def ruptures_boundaries(traj: Trajectory, method: str, pen: float) -> np.ndarray:
    """Change points (s) by ruptures on the velocity: ``kernel`` = KernelCPD(linear),
    ``pelt`` = Pelt(rbf); ``min_size`` 20 samples (our 0.2 s minimum duration)."""
    import ruptures as rpt

    u, V = velocities(traj)
    if method == "kernel":
        bkps = rpt.KernelCPD(kernel="linear", min_size=20).fit(V).predict(pen=pen)
    else:
        bkps = rpt.Pelt(model="rbf", min_size=20, jump=5).fit(V).predict(pen=pen)
    return u.times[np.asarray(bkps[:-1], dtype=int)]


PENALTIES = {"kernel": np.geomspace(1e-3, 1e2, 26), "pelt": np.geomspace(1e-2, 1e2, 21)}


def calibrate_penalty(method: str, traj: Trajectory, truth: np.ndarray) -> float:
    """The penalty with the best F1 on one calibration recording (the geometric middle of
    the best ones), like eta: nothing else is looked at."""
    from baxter_tutor.learning.evaluation import change_point_f1

    pens = PENALTIES[method]
    scores = [change_point_f1(ruptures_boundaries(traj, method, p), truth, TOL).f1 for p in pens]
    best = np.flatnonzero(np.isclose(scores, max(scores)))
    return float(np.sqrt(pens[best[0]] * pens[best[-1]]))


def labelled_file_case() -> Case:
    """The shipped simulated labelled file (its truth: the rows where a label changes)."""
    from baxter_tutor.learning.calibration import LABELLED_FILE, read_labelled

    lt = read_labelled(LABELLED_FILE)
    change = np.flatnonzero(np.any(lt.labels[1:] != lt.labels[:-1], axis=1)) + 1
    return Case("calibration", "labelled.csv", lt.trajectory, lt.trajectory.times[change])


def gen2_calibration_case() -> Case:
    """One demonstration of the second generator from a seed the benchmarks do not score
    (99; the middle expert of reach_and_place), for a penalty chosen on that generator."""
    from baxter_tutor.learning.evaluation import interior
    from baxter_tutor.study import joystick_gen as jg

    d = jg.cohort("reach_and_place", seed=99)[4][0]
    tr = Trajectory(d.times, d.positions, tuple(f"left_{j}" for j in jg.JOINTS))
    return Case(
        "calibration", "gen2 seed 99", tr, interior(jg.truth_boundaries(d.spans), tr.start, tr.end)
    )


def real_calibration_case() -> Case:
    """The real recording eta is calibrated on (``primitives.ETA_RECORDING``)."""
    from baxter_tutor.learning.primitives import ETA_RECORDING

    return next(c for c in real_cases() if c.key == ETA_RECORDING)


def replace_block(path: Path, marker: str, body: str) -> None:
    """Replace the text between ``<!-- bench:marker -->`` and ``<!-- /bench:marker -->`` in
    ``path`` (appended at the end when the markers are missing)."""
    start, end = f"<!-- bench:{marker} -->", f"<!-- /bench:{marker} -->"
    text = path.read_text()
    block = f"{start}\n{body.rstrip()}\n{end}"
    if start in text:
        pre, rest = text.split(start, 1)
        _, post = rest.split(end, 1)
        text = pre + block + post
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    path.write_text(text)


def table(headers: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out) + "\n"
