"""Read and write Baxter SDK ``joint_recorder`` CSV files.

A recording made on a real Baxter with ``rosrun baxter_examples joint_recorder.py`` and a file
written here are the same format (``docs/sdk-csv.md``): the exact 17-column header, then one
row per sample with the time (``%f``), the 7 left joints, the left gripper, the 7 right joints
and the right gripper. Files we write are accepted by the SDK's two playback scripts, and a
file read and written again keeps every value bit for bit.

Every problem with a file raises :class:`~baxter_tutor.common.errors.TrajectoryFileError` naming the
file, the 1-based line and the problem, with a hint, so the CLI can print one clear message.
Reading uses numpy's C ``loadtxt`` on the whole body (a few seconds for 10^6 rows) and only scans
line by line to locate a problem once the fast path has failed.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import NoReturn

import numpy as np

from baxter_tutor.common.errors import (
    NoSpaceError,
    SessionError,
    TrajectoryFileError,
    open_user_file,
)
from baxter_tutor.common.files import atomic_write_text
from baxter_tutor.robot.joints import ARMS, LOWER, POSES, SHORT_NAMES, UPPER, Side, joint_names
from baxter_tutor.robot.trajectory import Trajectory

#: The header ``joint_recorder.py`` writes, column for column.
SDK_COLUMNS: tuple[str, ...] = (
    "time",
    *joint_names("left"),
    "left_gripper",
    *joint_names("right"),
    "right_gripper",
)
SDK_HEADER: str = ",".join(SDK_COLUMNS)
N_COLUMNS = len(SDK_COLUMNS)  # 17

#: How far (rad) a recorded angle may sit past a joint limit and still load. A real Baxter's
#: encoders read slightly past a limit when a joint rests on it; the SDK itself treats a joint
#: within 0.0087 rad (0.5 deg) of a target as arrived. Values are kept as read (not clipped) so
#: a file round-trips exactly; the simulated arm clips on playback.
LIMIT_TOLERANCE = 0.01
#: Gripper positions are percent, 0 (closed) to 100 (open); this much slack (percent) is allowed.
GRIPPER_TOLERANCE = 1.0

_JOINT_COLS = {
    "left": list(range(1, 8)),
    "right": list(range(9, 16)),
}
_GRIPPER_COL: dict[str, int] = {"left": 8, "right": 16}
_ANGLE_COLS = np.array(_JOINT_COLS["left"] + _JOINT_COLS["right"])
_ANGLE_LOWER = np.concatenate([LOWER, LOWER])
_ANGLE_UPPER = np.concatenate([UPPER, UPPER])

_HEADER_HINT = f"the first line must be exactly the joint_recorder header: {SDK_HEADER}"
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)
_NONFINITE = re.compile(r"[+-]?(?:nan|inf|infinity)", re.ASCII | re.IGNORECASE)


def _show(cell: str, limit: int = 40) -> str:
    """A cell quoted for a message, shortened so a 1 MB line does not flood the terminal."""
    return repr(cell if len(cell) <= limit else cell[:limit] + "...")


# ------------------------------------------------------------------------------ reading
def read_sdk_csv(path: str | Path, *, limit_tolerance: float = LIMIT_TOLERANCE) -> Trajectory:
    """Load a ``joint_recorder`` CSV file.

    Returns a :class:`Trajectory` with all 14 joints (``left_s0`` .. ``right_w2``; positions
    shape ``(n_steps, 14)``) and grippers ``{"left": (n_steps,), "right": (n_steps,)}``. Times
    are kept as recorded (they start above 0 in real files); use ``.arm(side)`` for one arm.

    Raises :class:`TrajectoryFileError` for a missing, unreadable or malformed file.
    """
    p = Path(path)
    with open_user_file(
        p,
        TrajectoryFileError,
        what="a CSV file",
        missing_hint="check the path; recordings end in .csv",
        directory_hint="give the path of one .csv recording",
        read_hint="check the file's permissions",
    ) as fh:
        raw = fh.read()
    return read_sdk_csv_text(raw, p, limit_tolerance=limit_tolerance)


def _decode(raw: bytes, path: str | Path | None) -> str:
    nul = raw.find(b"\x00")
    if nul >= 0:
        raise TrajectoryFileError(
            path,
            "is a binary file, not a joint_recorder CSV (it holds a NUL byte)",
            line=raw.count(b"\n", 0, nul) + 1,
            hint="give a text CSV written by joint_recorder.py or by baxter-tutor",
        )
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise TrajectoryFileError(
            path,
            f"is not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start})",
            line=raw.count(b"\n", 0, exc.start) + 1,
            hint="joint_recorder files are plain ASCII; was this file edited or converted?",
        ) from None


def read_sdk_csv_text(
    text: str | bytes,
    path: str | Path | None = None,
    *,
    limit_tolerance: float = LIMIT_TOLERANCE,
) -> Trajectory:
    """Parse the contents of a ``joint_recorder`` CSV (``str``, or ``bytes`` taken as UTF-8).

    ``path`` is only used in error messages. Same result and errors as :func:`read_sdk_csv`.
    """
    if isinstance(text, bytes | bytearray | memoryview):
        text = _decode(bytes(text), path)
    elif "\x00" in text:
        raise TrajectoryFileError(
            path,
            "is a binary file, not a joint_recorder CSV (it holds a NUL character)",
            line=text.count("\n", 0, text.index("\x00")) + 1,
            hint="give a text CSV written by joint_recorder.py or by baxter-tutor",
        )
    if text.startswith("\ufeff"):  # a BOM left by a spreadsheet
        text = text[1:]
    if "\r\n" in text:
        text = text.replace("\r\n", "\n")
    lines = text.split("\n")
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise TrajectoryFileError(
            path,
            "the file is empty",
            line=1,
            hint="record with joint_recorder.py (stop it with Ctrl-C after the motion)",
        )
    _check_header(lines[0], path)
    body = lines[1:]
    if len(body) < 2:
        raise TrajectoryFileError(
            path,
            f"has {len(body)} data row{'s' if len(body) != 1 else ''}; a trajectory needs at "
            "least two",
            line=len(lines),
            hint="the recording was stopped at once, or the file was cut short",
        )
    data = _parse_body(body, path, limit_tolerance)
    _check_values(data, path, limit_tolerance)
    names = tuple(joint_names("left") + joint_names("right"))
    return Trajectory(
        times=data[:, 0],
        positions=data[:, _ANGLE_COLS],
        joint_names=names,
        grippers={side: data[:, _GRIPPER_COL[side]] for side in ARMS},
    )


def _check_header(line: str, path: str | Path | None) -> None:
    cells = [c.strip() for c in line.split(",")]
    if cells == list(SDK_COLUMNS):
        return
    if cells and (_NUMBER.fullmatch(cells[0]) or _NONFINITE.fullmatch(cells[0])):
        problem = "has no header: the first line holds numbers"
    else:
        problem = ""
        missing = [c for c in SDK_COLUMNS if c not in cells]
        extra = [c for c in cells if c not in SDK_COLUMNS]
        if len(cells) < N_COLUMNS and missing:
            problem = (
                f"wrong header: column {missing[0]!r} is missing (the header has "
                f"{len(cells)} columns, joint_recorder writes {N_COLUMNS})"
            )
        elif len(cells) > N_COLUMNS:
            first_extra = extra[0] if extra else cells[N_COLUMNS]
            problem = (
                f"wrong header: unexpected column {_show(first_extra)} (the header has "
                f"{len(cells)} columns, joint_recorder writes {N_COLUMNS})"
            )
        else:
            for i, (got, want) in enumerate(zip(cells, SDK_COLUMNS, strict=False)):
                if got != want:
                    problem = f"wrong header: column {i + 1} is {_show(got)}, expected {want!r}"
                    break
    raise TrajectoryFileError(path, problem, line=1, hint=_HEADER_HINT)


_CHUNK = 20_000  # lines per loadtxt call when locating a problem


def _loadtxt(lines: list[str]) -> np.ndarray | None:
    """``lines`` as floats, shape ``(len(lines), 17)``, or None if any line is not 17 numbers."""
    if "" in lines:  # loadtxt would skip empty lines silently
        return None
    try:
        data = np.loadtxt(lines, delimiter=",", comments=None, ndmin=2, dtype=float)
    except Exception:  # noqa: BLE001 - any loadtxt failure is located by the scan
        return None
    return data if data.shape == (len(lines), N_COLUMNS) else None


def _parse_body(body: list[str], path: str | Path | None, limit_tolerance: float) -> np.ndarray:
    """Rows as floats, shape ``(len(body), 17)``; locates the first bad line on failure."""
    data = _loadtxt(body)
    if data is not None:
        return data
    _scan_body(body, path, limit_tolerance)


def _cell_value(cell: str) -> float | None:
    c = cell.strip(" \t")
    if _NUMBER.fullmatch(c) or _NONFINITE.fullmatch(c):
        return float(c)
    return None


def _line_problem(
    text: str, line: int, last: bool, path: str | Path | None
) -> tuple[list[float] | None, TrajectoryFileError | None]:
    """The values of one data line, or the problem that stops it being 17 numbers."""
    if not text.strip():
        return None, TrajectoryFileError(
            path,
            "empty line in the middle of the data",
            line=line,
            hint="delete the empty line; every line after the header is one sample",
        )
    cells = text.split(",")
    if len(cells) != N_COLUMNS:
        cut = last and len(cells) < N_COLUMNS
        return None, TrajectoryFileError(
            path,
            f"wrong number of cells: {len(cells)}, expected {N_COLUMNS}"
            + (" (the last line is cut short)" if cut else ""),
            line=line,
            hint=(
                "the file was truncated while being written; delete the incomplete last line"
                if cut
                else "every row needs time, 7 left joints, left gripper, 7 right joints, "
                "right gripper, separated by commas"
            ),
        )
    values = [_cell_value(c) for c in cells]
    bad = next((k for k, v in enumerate(values) if v is None), None)
    if bad is not None:
        return None, TrajectoryFileError(
            path,
            f"non-numeric value {_show(cells[bad].strip())} in column {SDK_COLUMNS[bad]!r}",
            line=line,
            hint="every cell after the header must be a number such as 0.413201 or -1.19",
        )
    return values, None  # type: ignore[return-value]


def _scan_body(body: list[str], path: str | Path | None, limit_tolerance: float) -> NoReturn:
    """Find and raise the first problem in ``body`` after the fast path failed.

    Chunks that loadtxt accepts are skipped; the first chunk it refuses is scanned line by
    line. Rows before the first malformed line are checked for value problems (NaN, time,
    limits) first, so the error reported is always the earliest one in the file.
    """
    parsed: list[np.ndarray] = []
    problem: TrajectoryFileError | None = None
    for begin in range(0, len(body), _CHUNK):
        chunk = body[begin : begin + _CHUNK]
        arr = _loadtxt(chunk)
        if arr is None:
            rows: list[list[float]] = []
            for i, text in enumerate(chunk):
                k = begin + i
                values, problem = _line_problem(text, k + 2, k == len(body) - 1, path)
                if problem is not None:
                    break
                rows.append(values)  # type: ignore[arg-type]
            arr = np.array(rows, dtype=float).reshape(-1, N_COLUMNS)
        parsed.append(arr)
        if problem is not None:
            break
    if parsed:
        _check_values(np.vstack(parsed), path, limit_tolerance)
    if problem is None:  # loadtxt refused something the scan accepts
        problem = TrajectoryFileError(
            path, "cannot be parsed as numbers", hint="check the file in a text editor"
        )
    raise problem


def _check_values(
    data: np.ndarray,
    path: str | Path | None,
    limit_tolerance: float,
) -> None:
    """Raise for the first row with a NaN/inf, a time that does not increase or a bad angle.

    ``data`` shape ``(n_rows, 17)``; row ``i`` is file line ``i + 2``. Within one row NaN/inf
    is reported before time, time before limits. ``limit_tolerance=inf`` skips the limits.
    """
    n = data.shape[0]
    problems: list[tuple[int, int, str]] = []  # (row, priority, kind)

    finite = np.isfinite(data)
    if not finite.all():
        problems.append((int(np.argmin(finite.all(axis=1))), 0, "finite"))
    t = data[:, 0]
    if n > 1:
        with np.errstate(invalid="ignore"):
            dec = ~(np.diff(t) > 0) & np.isfinite(t[1:]) & np.isfinite(t[:-1])
        if dec.any():
            problems.append((int(np.argmax(dec)) + 1, 1, "time"))
    if np.isfinite(limit_tolerance):
        ang = data[:, _ANGLE_COLS]
        with np.errstate(invalid="ignore"):
            out = (ang < _ANGLE_LOWER - limit_tolerance) | (ang > _ANGLE_UPPER + limit_tolerance)
        if out.any():
            problems.append((int(np.argmax(out.any(axis=1))), 2, "limit"))
        grip = data[:, [8, 16]]
        with np.errstate(invalid="ignore"):
            gout = (grip < -GRIPPER_TOLERANCE) | (grip > 100.0 + GRIPPER_TOLERANCE)
        if gout.any():
            problems.append((int(np.argmax(gout.any(axis=1))), 3, "gripper"))
    if not problems:
        return
    row, _, kind = min(problems)
    line = row + 2
    r = data[row]
    if kind == "finite":
        col = int(np.argmin(np.isfinite(r)))
        raise TrajectoryFileError(
            path,
            f"{'NaN' if np.isnan(r[col]) else 'infinite value'} in column {SDK_COLUMNS[col]!r}",
            line=line,
            hint="a sensor dropout or an edited file: remove the row or fill in the value",
        )
    if kind == "time":
        raise TrajectoryFileError(
            path,
            f"time does not increase: {float(r[0])!r} s follows "
            f"{float(data[row - 1, 0])!r} s on line {line - 1}",
            line=line,
            hint="rows must be in recording order with strictly increasing times; were two "
            "recordings pasted together?",
        )
    if kind == "limit":
        ang = r[_ANGLE_COLS]
        out = (ang < _ANGLE_LOWER - limit_tolerance) | (ang > _ANGLE_UPPER + limit_tolerance)
        k = int(np.argmax(out))
        name = SDK_COLUMNS[int(_ANGLE_COLS[k])]
        if ang[k] < _ANGLE_LOWER[k]:
            where = f"below its lower limit {_ANGLE_LOWER[k]:.4f}"
        else:
            where = f"above its upper limit {_ANGLE_UPPER[k]:.4f}"
        raise TrajectoryFileError(
            path,
            f"angle outside the joint limits: {name} = {float(ang[k])!r} rad is {where} rad "
            f"(tolerance {limit_tolerance} rad)",
            line=line,
            hint="Baxter cannot reach this angle; is it in degrees, or from another robot?",
        )
    g = r[[8, 16]]
    k = int(np.argmax((g < -GRIPPER_TOLERANCE) | (g > 100.0 + GRIPPER_TOLERANCE)))
    raise TrajectoryFileError(
        path,
        f"gripper value {float(g[k])!r} in column {SDK_COLUMNS[[8, 16][k]]!r} is outside 0..100",
        line=line,
        hint="gripper positions are percent open, 0 to 100",
    )


# ------------------------------------------------------------------------------ writing
def _fmt_time(t: float) -> str:
    """``%f`` as the recorder writes, unless that would change the value; then repr."""
    s = f"{t:f}"
    return s if float(s) == t else repr(t)


def _full_table(traj: Trajectory, fill_pose: str) -> np.ndarray:
    """The 17 columns for ``traj``, shape ``(n_steps, 17)``, filling absent joints."""
    if fill_pose not in POSES:
        raise ValueError(f"unknown fill pose {fill_pose!r}; one of {sorted(POSES)}")
    known = set(SDK_COLUMNS[1:])
    for name in traj.joint_names:
        if name not in known or name.endswith("_gripper"):
            raise ValueError(
                f"joint {name!r} is not a Baxter arm joint (expected names like 'left_s0')"
            )
    n = traj.n_steps
    table = np.empty((n, N_COLUMNS))
    table[:, 0] = traj.times
    for side in ARMS:
        side_t: Side = side
        for k, short in enumerate(SHORT_NAMES):
            name = f"{side}_{short}"
            col = _JOINT_COLS[side][k]
            if name in traj.joint_names:
                table[:, col] = traj.positions[:, traj.joint_names.index(name)]
            else:
                table[:, col] = POSES[fill_pose][side_t][k]
        table[:, _GRIPPER_COL[side]] = traj.grippers.get(side, np.full(n, 100.0))
    return table


def sdk_csv_text(
    traj: Trajectory,
    *,
    fill_pose: str = "untuck",
    path: str | Path | None = None,
    limit_tolerance: float = LIMIT_TOLERANCE,
) -> str:
    """The ``joint_recorder`` CSV text of ``traj`` (header, one ``\\n``-terminated row per step).

    Joints the trajectory lacks (usually the whole other arm) are written at their
    ``POSES[fill_pose]`` angle and a missing gripper at 100 (open), as the recorder would show
    an arm held still. Angles are written with ``repr`` (shortest exact form, as the recorder's
    ``str(angle)``), times with ``%f`` unless 6 decimals would change the value, so reading the
    text back gives identical floats.

    Raises :class:`TrajectoryFileError` (naming ``path``) if the result would not load: fewer
    than two steps, NaN/inf, an angle beyond the limits or a gripper outside 0..100.
    """
    table = _full_table(traj, fill_pose)
    if table.shape[0] < 2:
        raise TrajectoryFileError(
            path,
            f"cannot write a trajectory of {table.shape[0]} step(s); a file needs two rows",
            hint="record or generate a longer motion",
        )
    try:
        _check_values(table, path, limit_tolerance)
    except TrajectoryFileError as exc:
        raise TrajectoryFileError(
            path,
            f"refusing to write step {(exc.line or 2) - 1}: {exc.problem}",
            hint="the trajectory itself is invalid; fix it before saving",
        ) from None
    out = [SDK_HEADER]
    for row in table.tolist():
        out.append(_fmt_time(row[0]) + "," + ",".join(map(repr, row[1:])))
    out.append("")
    return "\n".join(out)


def write_sdk_csv(
    path: str | Path,
    traj: Trajectory,
    *,
    fill_pose: str = "untuck",
    limit_tolerance: float = LIMIT_TOLERANCE,
) -> None:
    """Write ``traj`` as a ``joint_recorder`` CSV at ``path`` (see :func:`sdk_csv_text`).

    The file is written to a temporary file beside it and moved into place
    (:func:`~baxter_tutor.common.files.atomic_write_text`), so a crash or a power loss leaves
    either the old file or the complete new one, never half of either. A failed write raises
    the helper's error (:class:`~baxter_tutor.common.errors.NoSpaceError` for a full disk).
    """
    p = Path(path)
    text = sdk_csv_text(traj, fill_pose=fill_pose, path=p, limit_tolerance=limit_tolerance)
    try:
        atomic_write_text(p, text)  # the one atomic-write helper: temp, fsync, rename, dir fsync
    except NoSpaceError:
        raise
    except SessionError as exc:
        cause = exc.__cause__
        reason = cause.strerror if isinstance(cause, OSError) and cause.strerror else exc.message
        raise TrajectoryFileError(
            p, f"cannot be written ({reason})", hint="check that the folder exists and is writable"
        ) from None
