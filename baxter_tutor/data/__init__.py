"""The bundled data: the "Hello, please" gold standard, one expert's demonstrations, a cohort.

Layout (``docs/experts.md``)::

    baxter_tutor/data/gold.ctl          the gold standard as a control script (9 inputs)
    baxter_tutor/data/demos/demo1..4.csv  one simulated expert (skill 0.8, seed 0), SDK CSVs
    baxter_tutor/data/demos/truth.json  the true control inputs and boundaries of those demos

The cohort (9 experts x 4 demonstrations, the paper's n = 9 per condition) is not shipped as
files: as SDK CSVs it would be about 11 MB. :func:`cohort` regenerates it deterministically
(seed :data:`COHORT_SEED`) in about a second and caches it for the process.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from baxter_tutor.control_script import ControlScript
    from baxter_tutor.experts import ExpertRecord, TrueInput
    from baxter_tutor.trajectory import Trajectory

DATA_DIR = Path(__file__).resolve().parent
DEMOS_DIR = DATA_DIR / "demos"
#: Seed and skill of the bundled default expert (``demos/``).
DEFAULT_SEED = 0
#: Seed of the cohort returned by :func:`cohort`.
COHORT_SEED = 2024
N_DEMOS = 4
N_EXPERTS = 9


def gold_script_path() -> Path:
    """Path of the gold standard control script ``gold.ctl``."""
    return DATA_DIR / "gold.ctl"


def load_gold_script() -> ControlScript:
    """The gold standard "Hello, please" as a parsed control script (9 inputs, 2 parts)."""
    from baxter_tutor.control_script import load_control_script

    return load_control_script(gold_script_path())


@lru_cache(maxsize=1)
def _gold() -> tuple[Trajectory, tuple[Any, ...]]:
    from baxter_tutor.control_script import run_control_script

    traj, spans = run_control_script(load_gold_script())
    return traj, tuple(spans)


def gold_trajectory() -> Trajectory:
    """The gold standard run through ``run_control_script`` at 100 Hz from t = 0 (cached).

    Shape: 7 left-arm joints, ``n_steps`` = 1 + total periods (about 17 s).
    """
    return _gold()[0]


def gold_spans() -> list[Any]:
    """The :class:`~baxter_tutor.control_script.InputSpan` of each gold input (cached)."""
    return list(_gold()[1])


def default_demo_paths() -> list[Path]:
    """The bundled expert's demonstration files, ``demos/demo1.csv`` ... ``demo4.csv``."""
    return [DEMOS_DIR / f"demo{i}.csv" for i in range(1, N_DEMOS + 1)]


def default_truth_path() -> Path:
    return DEMOS_DIR / "truth.json"


@lru_cache(maxsize=1)
def _default_demos() -> tuple[Trajectory, ...]:
    from baxter_tutor.sdk_csv import read_sdk_csv

    return tuple(read_sdk_csv(p) for p in default_demo_paths())


def default_demos() -> list[Trajectory]:
    """The bundled expert's 4 demonstrations of "Hello, please", read from the SDK CSVs.

    Each holds both arms (14 joints, right arm at untuck) and both grippers, as the recorder
    writes them; use ``.arm("left")`` for the demonstrating arm.
    """
    return list(_default_demos())


def default_truth() -> dict[str, Any]:
    """The bundled ``demos/truth.json`` (shape in ``docs/experts.md``)."""
    from baxter_tutor.experts import read_truth

    return read_truth(default_truth_path())


def default_true_inputs() -> list[list[TrueInput]]:
    """The true control inputs of each bundled demonstration, in file order."""
    from baxter_tutor.experts import TrueInput

    demos = default_truth()["experts"][0]["demos"]
    return [[TrueInput.from_json(i) for i in d["inputs"]] for d in demos]


@lru_cache(maxsize=1)
def _cohort() -> tuple[ExpertRecord, ...]:
    from baxter_tutor.experts import simulate_cohort

    return tuple(
        simulate_cohort(load_gold_script(), n_experts=N_EXPERTS, n_demos=N_DEMOS, seed=COHORT_SEED)
    )


def cohort() -> list[ExpertRecord]:
    """9 simulated experts x 4 demonstrations of the gold standard, with their truth.

    Generated deterministically (seed :data:`COHORT_SEED`) and cached; a test checks every
    demonstration is collision free on the PyBullet model.
    """
    return list(_cohort())


# labelled_path(): the hand-labelled calibration file is owned by the learning helper.
