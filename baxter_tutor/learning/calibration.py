"""The noise threshold eta from a hand-labelled trajectory (``baxter-tutor calibrate``).

Labelled-file format (docs/learning.md): a Baxter SDK ``joint_recorder`` CSV (the 17 columns,
header exactly as the recorder writes it) followed by one label column per labelled joint,
named ``<joint>_label`` (e.g. ``left_s1_label``), holding 1 (counter-clockwise, positive
velocity), 2 (stationary) or 3 (clockwise, negative velocity) for every row. Any subset of
the 14 joints may be labelled; the file is plain text, one row per sample, so a person can
correct labels in an editor or a spreadsheet.

Rule for eta: fit the action primitives (k-means, Gaussians) on the labelled joints'
velocities exactly as segmentation does, then choose the eta that maximises the per-sample
agreement of the predicted classes with the labels, over the labelled joints that move. The
agreement is a step function of eta; the best steps form an interval of densities and eta is
its geometric midpoint (the threshold sits between the last stationary and the first moving
sample in log-density, the scale on which densities spread).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from baxter_tutor.errors import InputFileError
from baxter_tutor.joints import CONTROL_HZ
from baxter_tutor.learning.primitives import STATIONARY, ActionPrimitives
from baxter_tutor.trajectory import Trajectory

#: The shipped labelled demonstration.
LABELLED_FILE = Path(__file__).resolve().parent / "data" / "labelled.csv"

_SDK_COLUMNS = (
    "time",
    *(f"left_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")),
    "left_gripper",
    *(f"right_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")),
    "right_gripper",
)
_JOINTS = tuple(c for c in _SDK_COLUMNS if c != "time" and not c.endswith("_gripper"))
_FORMAT_HINT = (
    "a labelled file is the 17 joint_recorder columns followed by columns named "
    "<joint>_label (e.g. left_s1_label) with 1, 2 or 3 on every row; see docs/learning.md"
)


@dataclass(frozen=True)
class CalibrationResult:
    """What ``calibrate`` reports: eta and how well it reproduces the labels."""

    eta: float
    accuracy: float  #: per-sample agreement over the labelled moving joints at ``eta``
    n_samples: int
    joints: tuple[str, ...]  #: labelled joints
    per_joint_accuracy: dict[str, float] = field(default_factory=dict)
    path: str | None = None

    def to_json(self) -> dict[str, object]:
        return {
            "path": self.path,
            "eta": self.eta,
            "accuracy": self.accuracy,
            "n_samples": self.n_samples,
            "joints": list(self.joints),
            "per_joint_accuracy": self.per_joint_accuracy,
        }


@dataclass(frozen=True)
class LabelledTrajectory:
    """A trajectory with per-sample labels shape ``(n_steps, n_joints)`` for its joints."""

    trajectory: Trajectory
    labels: np.ndarray


def calibrate_eta(
    velocities: np.ndarray, labels: np.ndarray, *, primitives: ActionPrimitives | None = None
) -> tuple[float, float, ActionPrimitives]:
    """eta by the documented rule from ``velocities`` (n, J) and ``labels`` (n, J) in {1,2,3}.

    Returns ``(eta, accuracy at eta, fitted primitives)``. Raises ``ValueError`` when no
    labelled joint moves (eta is then undetermined).
    """
    V = np.asarray(velocities, dtype=float)
    L = np.asarray(labels)
    if V.shape != L.shape or V.ndim != 2:
        raise ValueError(f"velocities {V.shape} and labels {L.shape} must be equal (n, J)")
    prim = primitives if primitives is not None else ActionPrimitives()
    prim.fit(V)
    moving = prim.moving_ & np.any(L != STATIONARY, axis=0)
    if not np.any(moving):
        raise ValueError("no labelled joint moves, so the labels say nothing about eta")
    lab = L[:, moving].ravel()
    p2 = prim.stationary_probability(V)[:, moving].ravel()
    mc = prim.predict(V, eta=np.inf)[:, moving].ravel()  # the moving class of every sample
    order = np.argsort(p2, kind="stable")
    p2s, labs, mcs = p2[order], lab[order], mc[order]
    # threshold below sample k (k = 0..N): samples k.. are stationary, ..k-1 moving
    stat_ok = (labs == STATIONARY).astype(np.int64)
    move_ok = ((labs != STATIONARY) & (mcs == labs)).astype(np.int64)
    correct = np.concatenate([[0], np.cumsum(move_ok)]) + np.concatenate(
        [np.cumsum(stat_ok[::-1])[::-1], [0]]
    )
    # only thresholds that separate distinct density values are real choices
    valid = np.ones(correct.size, dtype=bool)
    valid[1:-1] = p2s[1:] > p2s[:-1]
    best = correct[valid].max()
    ks = np.flatnonzero(valid & (correct == best))
    k = int(ks[len(ks) // 2])
    lo_d = p2s[k - 1] if k > 0 else 0.0
    hi_d = p2s[k] if k < p2s.size else 1.0
    eta = float(0.5 * (lo_d + hi_d))
    pred = prim.predict(V, eta=eta)
    acc = float((pred[:, moving] == L[:, moving]).mean())
    return eta, acc, prim


def read_labelled(path: str | Path) -> LabelledTrajectory:
    """Read a labelled file (format above); :class:`InputFileError` with the line on problems."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputFileError(p, "does not exist", hint="check the path") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputFileError(p, f"cannot be read as text ({exc})", hint=_FORMAT_HINT) from None
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise InputFileError(p, "is empty", line=1, hint=_FORMAT_HINT)
    header = [h.strip() for h in lines[0].split(",")]
    if tuple(header[:17]) != _SDK_COLUMNS:
        raise InputFileError(
            p,
            "the header does not start with the 17 joint_recorder columns",
            line=1,
            hint=_FORMAT_HINT,
        )
    label_cols = header[17:]
    if not label_cols:
        raise InputFileError(p, "has no label columns", line=1, hint=_FORMAT_HINT)
    joints = []
    for name in label_cols:
        joint = name[: -len("_label")] if name.endswith("_label") else None
        if joint not in _JOINTS:
            raise InputFileError(
                p,
                f"column {name!r} is not <joint>_label for a Baxter joint",
                line=1,
                hint=_FORMAT_HINT,
            )
        if joint in joints:
            raise InputFileError(p, f"column {name!r} appears twice", line=1, hint=_FORMAT_HINT)
        joints.append(joint)
    n_cols = len(header)
    rows: list[list[float]] = []
    labs: list[list[int]] = []
    for lineno, raw in enumerate(lines[1:], start=2):
        if not raw.strip():
            continue
        cells = [c.strip() for c in raw.split(",")]
        if len(cells) != n_cols:
            raise InputFileError(
                p, f"has {len(cells)} fields, expected {n_cols}", line=lineno, hint=_FORMAT_HINT
            )
        try:
            vals = [float(c) for c in cells[:17]]
        except ValueError:
            bad = next(c for c in cells[:17] if not _is_float(c))
            raise InputFileError(
                p, f"{bad!r} is not a number", line=lineno, hint=_FORMAT_HINT
            ) from None
        if not all(math.isfinite(v) for v in vals):
            raise InputFileError(p, "contains NaN or infinity", line=lineno, hint=_FORMAT_HINT)
        row_labels = []
        for name, c in zip(label_cols, cells[17:], strict=True):
            if c not in ("1", "2", "3"):
                raise InputFileError(
                    p,
                    f"label {c!r} in column {name} is not 1, 2 or 3",
                    line=lineno,
                    hint="1 = counter-clockwise (positive velocity), 2 = stationary, "
                    "3 = clockwise (negative velocity)",
                )
            row_labels.append(int(c))
        if rows and vals[0] <= rows[-1][0]:
            raise InputFileError(
                p, f"time {cells[0]} does not increase", line=lineno, hint=_FORMAT_HINT
            )
        rows.append(vals)
        labs.append(row_labels)
    if len(rows) < 20:
        raise InputFileError(
            p, f"has {len(rows)} samples; calibration needs at least 20", hint=_FORMAT_HINT
        )
    table = np.asarray(rows)
    idx = [_SDK_COLUMNS.index(j) for j in joints]
    traj = Trajectory(table[:, 0], table[:, idx], tuple(joints))
    return LabelledTrajectory(traj, np.asarray(labs, dtype=np.int8))


def _is_float(c: str) -> bool:
    try:
        float(c)
    except ValueError:
        return False
    return True


def calibrate_file(path: str | Path = LABELLED_FILE) -> CalibrationResult:
    """eta from a labelled file, for ``baxter-tutor calibrate LABELLED.csv``."""
    from baxter_tutor.learning.segmentation import estimate_velocity, uniform

    lt = read_labelled(path)
    u = uniform(lt.trajectory)
    # labels follow the samples onto the uniform grid (nearest earlier sample)
    src = np.searchsorted(lt.trajectory.times, u.times, side="right") - 1
    labels = lt.labels[np.clip(src, 0, lt.labels.shape[0] - 1)]
    V = estimate_velocity(u.positions, CONTROL_HZ)
    try:
        eta, acc, prim = calibrate_eta(V, labels)
    except ValueError as exc:
        raise InputFileError(
            path, str(exc), hint="label at least one joint that moves (1 or 3 on some rows)"
        ) from None
    pred = prim.predict(V, eta=eta)
    per = {name: float((pred[:, j] == labels[:, j]).mean()) for j, name in enumerate(u.joint_names)}
    return CalibrationResult(
        eta=eta,
        accuracy=acc,
        n_samples=u.n_steps,
        joints=u.joint_names,
        per_joint_accuracy=per,
        path=str(path),
    )


def write_labelled(path: str | Path, traj: Trajectory, labels: np.ndarray) -> None:
    """Write ``traj`` (joints of one or both arms) with ``labels`` (n, J) as a labelled file.

    Joints absent from ``traj`` are written at the untuck pose, grippers at 100 (open).
    """
    from baxter_tutor.sdk_csv import sdk_csv_text

    body = sdk_csv_text(traj).splitlines()
    head = body[0] + "," + ",".join(f"{n}_label" for n in traj.joint_names)
    lab = np.asarray(labels, dtype=np.int64)
    out = [head]
    for row, lrow in zip(body[1:], lab, strict=True):
        out.append(row + "," + ",".join(str(int(v)) for v in lrow))
    Path(path).write_text("\n".join(out) + "\n", encoding="utf-8")
