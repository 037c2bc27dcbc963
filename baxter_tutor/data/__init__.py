"""The bundled data: two tasks' gold standards, one expert's demonstrations, a cohort.

Layout (``docs/experts.md``)::

    baxter_tutor/data/gold.ctl          the gold standard "Hello, please" (9 inputs)
    baxter_tutor/data/hello_please_listen_to_me.ctl
                                        the whole sentence the paper first planned (20 inputs,
                                        with repeated subtasks)
    baxter_tutor/data/demos/demo1..4.csv  one simulated expert (skill 0.8, seed 0), SDK CSVs
    baxter_tutor/data/demos/truth.json  the true control inputs and boundaries of those demos

This package only reads files. The simulated people who made them, and the cohort of nine
simulated experts (regenerated deterministically rather than shipped), live in
:mod:`baxter_tutor.study.experts`.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from baxter_tutor.robot.control_script import ControlScript
    from baxter_tutor.robot.trajectory import Trajectory

DATA_DIR = Path(__file__).resolve().parent
DEMOS_DIR = DATA_DIR / "demos"
#: Seed and skill of the bundled default expert (``demos/``).
DEFAULT_SEED = 0
N_DEMOS = 4


#: The bundled tasks: key -> (task name, control script file in this folder).
TASKS: dict[str, tuple[str, str]] = {
    "hello-please": ("Hello, please", "gold.ctl"),
    "hello-please-listen-to-me": ("Hello, please listen to me", "hello_please_listen_to_me.ctl"),
}
#: The default task (the paper's experiments).
DEFAULT_TASK = "hello-please"


def task_script_path(key: str = DEFAULT_TASK) -> Path:
    """Path of a bundled task's gold standard (a control script); KeyError for an unknown key."""
    if key not in TASKS:
        raise KeyError(f"no bundled task {key!r}; the tasks are {', '.join(TASKS)}")
    return DATA_DIR / TASKS[key][1]


def load_task_script(key: str = DEFAULT_TASK) -> ControlScript:
    """A bundled task's gold standard, parsed."""
    from baxter_tutor.robot.control_script import load_control_script

    return load_control_script(task_script_path(key))


def task_name(key: str = DEFAULT_TASK) -> str:
    """The task's name as the robot says it ("Hello, please listen to me")."""
    return TASKS[key][0]


def gold_script_path() -> Path:
    """Path of the gold standard control script ``gold.ctl``."""
    return DATA_DIR / "gold.ctl"


def load_gold_script() -> ControlScript:
    """The gold standard "Hello, please" as a parsed control script (9 inputs, 2 parts)."""
    from baxter_tutor.robot.control_script import load_control_script

    return load_control_script(gold_script_path())


@lru_cache(maxsize=1)
def _gold() -> tuple[Trajectory, tuple[Any, ...]]:
    from baxter_tutor.robot.control_script import run_control_script

    traj, spans = run_control_script(load_gold_script())
    return traj, tuple(spans)


def gold_trajectory() -> Trajectory:
    """The gold standard run through ``run_control_script`` at 100 Hz from t = 0 (cached).

    Shape: 7 left-arm joints, ``n_steps`` = 1 + total periods (about 17 s).
    """
    return _gold()[0]


def gold_spans() -> list[Any]:
    """The :class:`~baxter_tutor.robot.control_script.InputSpan` of each gold input (cached)."""
    return list(_gold()[1])


def default_demo_paths() -> list[Path]:
    """The bundled expert's demonstration files, ``demos/demo1.csv`` ... ``demo4.csv``."""
    return [DEMOS_DIR / f"demo{i}.csv" for i in range(1, N_DEMOS + 1)]


def default_truth_path() -> Path:
    return DEMOS_DIR / "truth.json"


@lru_cache(maxsize=1)
def _default_demos() -> tuple[Trajectory, ...]:
    from baxter_tutor.robot.sdk_csv import read_sdk_csv

    return tuple(read_sdk_csv(p) for p in default_demo_paths())


def default_demos() -> list[Trajectory]:
    """The bundled expert's 4 demonstrations of "Hello, please", read from the SDK CSVs.

    Each holds both arms (14 joints, right arm at untuck) and both grippers, as the recorder
    writes them; use ``.arm("left")`` for the demonstrating arm.
    """
    return list(_default_demos())
