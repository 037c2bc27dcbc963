"""The shipped hand-labelled demonstration: a real simulated expert, labelled from its motion.

``learning/data/labelled.csv`` is the file ``baxter-tutor calibrate`` reads by default and
from which :data:`baxter_tutor.learning.primitives.DEFAULT_ETA` is computed. It is one
demonstration of the gold standard by a simulated expert
(:func:`baxter_tutor.study.experts.simulate_demonstration`, skill :data:`SKILL`, seed :data:`SEED`;
the cohort uses other seeds, so eta is not calibrated on the data it is evaluated on), with a
direction label for every joint on every row.

How the labels are made (what a careful person marking the recording would mark): the true
control inputs give the commanded velocity per 10 ms period, including the arm controller's
40 ms ramps (:data:`baxter_tutor.study.experts.RAMP`); integrating it with
:func:`baxter_tutor.robot.teleop.jog_step` from the script's start pose reproduces the noise-free
motion, joint limits included (a joint pushed against its limit does not move, whatever the
stick says). A joint's label at a sample is the sign of the noise-free central difference
``q[i+1] - q[i-1]``: 1 if it increases, 3 if it decreases, 2 if it is at rest. So a sample
is moving as soon as the noise-free pose leaves it (the first ramp sample included) and
until it has stopped. :func:`motion_labels` checks that the reconstruction agrees with the
recording to within the sensor noise before labelling.

Regenerate with ``python -m baxter_tutor.study.labels``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from baxter_tutor.robot.joints import CONTROL_HZ, SHORT_NAMES

#: The simulated expert of the shipped file.
SKILL = 0.7
SEED = 4
#: A reconstruction further than this (rad) from the recording at any sample is refused
#: (the sensor noise is 0.4 mrad, so 6 sigma).
MAX_RESIDUAL = 0.0025


def commanded_velocity(times: np.ndarray, inputs: object, n_joints: int = 7) -> np.ndarray:
    """Per-period commanded velocity, shape ``(n, n_joints)``: row ``k`` moves sample ``k`` to
    ``k + 1``; each input held over its periods with the controller's ramps at both ends."""
    from baxter_tutor.study.experts import RAMP

    n = len(times)
    out = np.zeros((n, n_joints))
    ramp = max(int(round(RAMP * CONTROL_HZ)), 1)
    for inp in inputs:  # type: ignore[attr-defined]
        s = int(np.argmin(np.abs(times - inp.start)))
        e = int(np.argmin(np.abs(times - inp.end)))
        k = np.arange(e - s)
        f = np.minimum(1.0, np.minimum((k + 1) / ramp, (e - s - k) / ramp))
        for name, rate in inp.rates.items():
            out[s:e, SHORT_NAMES.index(name)] += f * rate
    return out


def motion_labels(demo: object, start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Labels ``(n, 7)`` in {1, 2, 3} and the noise-free positions ``(n, 7)`` of ``demo``.

    ``demo`` is an :class:`baxter_tutor.study.experts.Demonstration`; ``start`` the pose (7,) its
    script starts from. Raises ``ValueError`` if the reconstruction does not match the
    recording (then the labels would not describe it).
    """
    from baxter_tutor.robot.teleop import jog_step

    traj = demo.trajectory  # type: ignore[attr-defined]
    vel = commanded_velocity(traj.times, demo.inputs)  # type: ignore[attr-defined]
    n = traj.n_steps
    clean = np.empty((n, 7))
    q = np.asarray(start, dtype=float)
    clean[0] = q
    for k in range(n - 1):
        q, _, _ = jog_step(q, vel[k], 1.0 / CONTROL_HZ)
        clean[k + 1] = q
    resid = float(np.abs(clean - traj.positions).max())
    if resid > MAX_RESIDUAL:
        raise ValueError(f"reconstruction differs from the recording by {resid:.4f} rad")
    diff = np.zeros((n, 7))
    diff[1:-1] = clean[2:] - clean[:-2]
    diff[0] = clean[1] - clean[0]
    diff[-1] = clean[-1] - clean[-2]
    tiny = 1e-9
    labels = np.where(diff > tiny, 1, np.where(diff < -tiny, 3, 2)).astype(np.int8)
    return labels, clean


def labelled_demonstration() -> tuple[object, np.ndarray]:
    """The shipped demonstration (left arm, 7 joints) and its labels ``(n, 7)``."""
    from baxter_tutor.data import load_gold_script
    from baxter_tutor.study.experts import simulate_demonstration

    script = load_gold_script()
    demo = simulate_demonstration(script, skill=SKILL, seed=SEED)
    labels, _ = motion_labels(demo, script.start)
    return demo.trajectory, labels


def write_shipped_file(path: Path | None = None) -> Path:
    """Regenerate ``learning/data/labelled.csv`` (or ``path``)."""
    from baxter_tutor.learning.calibration import LABELLED_FILE, write_labelled

    out = Path(path) if path is not None else LABELLED_FILE
    out.parent.mkdir(parents=True, exist_ok=True)
    traj, labels = labelled_demonstration()
    write_labelled(out, traj, labels)  # type: ignore[arg-type]
    return out


if __name__ == "__main__":
    p = write_shipped_file()
    print(f"wrote {p}")
