"""The noise threshold eta from a hand-labelled trajectory (``baxter-tutor calibrate``).

Labelled-file format (docs/learning.md): a Baxter SDK ``joint_recorder`` CSV (the 17 columns,
header exactly as the recorder writes it) followed by one label column per labelled joint,
named ``<joint>_label`` (e.g. ``left_s1_label``), holding 1 (counter-clockwise, positive
velocity), 2 (stationary) or 3 (clockwise, negative velocity) for every row. Any subset of
the 14 joints may be labelled; the file is plain text, one row per sample, so a person can
correct labels in an editor or a spreadsheet.

Rule for eta (docs/learning.md): fit the action primitives (k-means, Gaussians) on the
labelled joints' velocities exactly as segmentation does; leave out the samples within half a
velocity window of a change of that joint's label (the velocity filter mixes both sides there,
so those samples say nothing about noise); over the rest of the labelled joints that move,
take the eta that maximises the per-sample agreement of the predicted classes with the labels.
The agreement is a step function of eta; the best steps form an interval of densities
``(eta_low, eta_high)`` and eta is its geometric midpoint (the threshold sits halfway, in
log-density, between the densest moving sample and the least dense stationary one).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from baxter_tutor.common.errors import InputFileError
from baxter_tutor.learning.primitives import STATIONARY, ActionPrimitives
from baxter_tutor.robot.joints import CONTROL_HZ
from baxter_tutor.robot.trajectory import Trajectory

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
    #: the interval of equally good thresholds; eta is its geometric midpoint
    eta_range: tuple[float, float] = (0.0, 0.0)
    #: agreement away from the label edges (the samples the rule uses)
    accuracy_away_from_edges: float = 0.0

    def to_json(self) -> dict[str, object]:
        return {
            "path": self.path,
            "eta": self.eta,
            "eta_range": list(self.eta_range),
            "accuracy": self.accuracy,
            "accuracy_away_from_edges": self.accuracy_away_from_edges,
            "n_samples": self.n_samples,
            "joints": list(self.joints),
            "per_joint_accuracy": self.per_joint_accuracy,
        }


@dataclass(frozen=True)
class LabelledTrajectory:
    """A trajectory with per-sample labels shape ``(n_steps, n_joints)`` for its joints."""

    trajectory: Trajectory
    labels: np.ndarray


@dataclass(frozen=True)
class EtaFit:
    """The result of :func:`calibrate_eta`."""

    eta: float
    eta_low: float
    eta_high: float
    accuracy: float  #: over every sample of the used joints
    accuracy_away_from_edges: float  #: over the samples the rule uses
    used: np.ndarray  #: bool (J,), the joints the rule used
    primitives: ActionPrimitives


def edge_mask(labels: np.ndarray, guard: int) -> np.ndarray:
    """``True`` for samples within ``guard`` samples of a change of their joint's label,
    shape ``labels.shape`` (n, J)."""
    L = np.asarray(labels)
    near = np.zeros(L.shape, dtype=bool)
    n = L.shape[0]
    for j in range(L.shape[1]):
        for c in np.flatnonzero(L[1:, j] != L[:-1, j]) + 1:
            near[max(0, c - guard) : min(n, c + guard), j] = True
    return near


def calibrate_eta(
    velocities: np.ndarray,
    labels: np.ndarray,
    *,
    primitives: ActionPrimitives | None = None,
    guard: int = 6,
) -> EtaFit:
    """eta by the documented rule from ``velocities`` (n, J) and ``labels`` (n, J) in {1,2,3}.

    ``guard``: samples this close (in samples) to a label change of their joint are left out
    (half the velocity window plus one). Raises ``ValueError`` when no labelled joint moves
    (eta is then undetermined).
    """
    V = np.asarray(velocities, dtype=float)
    L = np.asarray(labels)
    if V.shape != L.shape or V.ndim != 2:
        raise ValueError(f"velocities {V.shape} and labels {L.shape} must be equal (n, J)")
    prim = primitives if primitives is not None else ActionPrimitives()
    prim.fit(V)
    used = prim.moving_ & np.any(L != STATIONARY, axis=0)
    if not np.any(used):
        raise ValueError("no labelled joint moves, so the labels say nothing about eta")
    keep = ~edge_mask(L, guard)
    keep[:, ~used] = False
    lab = L[keep]
    ld = prim.log_stationary_density(V)[keep]
    mc = prim.moving_class(V)[keep]
    order = np.argsort(ld, kind="stable")
    lds, labs, mcs = ld[order], lab[order], mc[order]
    # threshold between sorted samples k-1 and k (k = 0..N): samples k.. are stationary
    stat_ok = (labs == STATIONARY).astype(np.int64)
    move_ok = ((labs != STATIONARY) & (mcs == labs)).astype(np.int64)
    correct = np.concatenate([[0], np.cumsum(move_ok)]) + np.concatenate(
        [np.cumsum(stat_ok[::-1])[::-1], [0]]
    )
    valid = np.ones(correct.size, dtype=bool)  # only thresholds between distinct densities
    valid[1:-1] = lds[1:] > lds[:-1]
    valid[0] = valid[-1] = False  # "everything moving" / "everything still" are no thresholds
    if not np.any(valid):
        raise ValueError("the labelled samples do not separate stationary from moving")
    best = correct[valid].max()
    ks = np.flatnonzero(valid & (correct == best))
    k = int(ks[len(ks) // 2])
    lo, hi = float(lds[k - 1]), float(lds[k])
    eta = float(np.exp(0.5 * (lo + hi)))
    pred = prim.predict(V, eta=eta)
    acc = float((pred[:, used] == L[:, used]).mean())
    acc_far = float(best / lab.size)
    return EtaFit(eta, float(np.exp(lo)), float(np.exp(hi)), acc, acc_far, used, prim)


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


def span_labels(
    times: np.ndarray, joint_names: Sequence[str], spans: dict[str, Sequence[dict[str, float]]]
) -> np.ndarray:
    """Per-sample labels shape ``(len(times), len(joint_names))`` from per-joint spans
    ``{joint: [{"start", "end", "class"}, ...]}`` (class 1 or 3; 2 outside every span), the
    form of the hand labels of the real recordings (``tests/data/real_labels``)."""
    t = np.asarray(times, dtype=float)
    out = np.full((t.size, len(joint_names)), STATIONARY, dtype=np.int8)
    for j, name in enumerate(joint_names):
        for span in spans.get(name, ()):
            inside = (t >= float(span["start"])) & (t < float(span["end"]))
            out[inside, j] = int(span["class"])
    return out


def calibrate_trajectory(traj: Trajectory, labels: np.ndarray) -> EtaFit:
    """eta from a recording ``traj`` and its per-sample ``labels`` ``(n_steps, n_joints)``,
    with the velocities the segmentation computes (on the uniform 100 Hz grid, windows from
    the recording's noise); the guard is half the longest window plus one sample."""
    from baxter_tutor.learning.segmentation import estimate_velocity, uniform, velocity_windows

    u = uniform(traj)
    t = traj.times
    nxt = np.clip(np.searchsorted(t, u.times), 0, t.size - 1)
    prv = np.clip(nxt - 1, 0, t.size - 1)
    src = np.where(np.abs(t[prv] - u.times) <= np.abs(t[nxt] - u.times), prv, nxt)
    windows = velocity_windows(traj)
    V = estimate_velocity(u.positions, CONTROL_HZ, windows)
    guard = int(float(np.max(windows)) * CONTROL_HZ / 2) + 1
    return calibrate_eta(V, np.asarray(labels)[src], guard=guard)


def calibrate_file(path: str | Path = LABELLED_FILE) -> CalibrationResult:
    """eta from a labelled file, for ``baxter-tutor calibrate LABELLED.csv``."""
    lt = read_labelled(path)
    try:
        fit = calibrate_trajectory(lt.trajectory, lt.labels)
    except ValueError as exc:
        raise InputFileError(
            path, str(exc), hint="label at least one joint that moves (1 or 3 on some rows)"
        ) from None
    from baxter_tutor.learning.segmentation import estimate_velocity, uniform, velocity_windows

    u = uniform(lt.trajectory)
    V = estimate_velocity(u.positions, CONTROL_HZ, velocity_windows(lt.trajectory))
    labels = lt.labels[
        np.clip(np.searchsorted(lt.trajectory.times, u.times), 0, len(lt.labels) - 1)
    ]
    pred = fit.primitives.predict(V, eta=fit.eta)
    per = {name: float((pred[:, j] == labels[:, j]).mean()) for j, name in enumerate(u.joint_names)}
    return CalibrationResult(
        eta=fit.eta,
        accuracy=fit.accuracy,
        n_samples=u.n_steps,
        joints=u.joint_names,
        per_joint_accuracy=per,
        path=str(path),
        eta_range=(fit.eta_low, fit.eta_high),
        accuracy_away_from_edges=fit.accuracy_away_from_edges,
    )


def write_labelled(path: str | Path, traj: Trajectory, labels: np.ndarray) -> None:
    """Write ``traj`` (joints of one or both arms) with ``labels`` (n, J) as a labelled file.

    Joints absent from ``traj`` are written at the untuck pose, grippers at 100 (open).
    """
    from baxter_tutor.robot.sdk_csv import sdk_csv_text

    body = sdk_csv_text(traj).splitlines()
    head = body[0] + "," + ",".join(f"{n}_label" for n in traj.joint_names)
    lab = np.asarray(labels, dtype=np.int64)
    out = [head]
    for row, lrow in zip(body[1:], lab, strict=True):
        out.append(row + "," + ",".join(str(int(v)) for v in lrow))
    from baxter_tutor.common.files import atomic_write_text

    atomic_write_text(path, "\n".join(out) + "\n")
