"""Read and write Baxter SDK ``joint_recorder`` CSV files.

A recording made on a real Baxter with ``rosrun baxter_examples joint_recorder.py`` and a file
written here are the same format (``docs/sdk-csv.md``): the exact 17-column header, then one
row per sample with the time (``%f``), the 7 left joints, the left gripper, the 7 right joints
and the right gripper. Files we write are accepted by the SDK's two playback scripts, and a
file read and written again keeps every value bit for bit.

Real recordings found in the wild also come in two other layouts (:data:`LAYOUTS`): both arms
without the gripper columns, and one arm with its gripper. They are read as they are: the
trajectory then holds only the joints and grippers the file had.

Every problem with a file raises :class:`~baxter_tutor.common.errors.TrajectoryFileError` naming
the file, the 1-based line and the problem, with a hint, so the CLI can print one clear
message. That includes times the rest of the program could not use (:class:`TimeLimits`): a
recording of days, a pause of seconds, samples nanoseconds apart. Such a file would make
every later resampling at 100 Hz allocate without bound, so it is refused here, once.

Reading is vectorised: a small file goes through numpy's C ``loadtxt`` in one call; a large
one (hundreds of thousands of rows) through a compiled one-pass parser (``_csv_jit.py``),
since converting the numbers, not reading the bytes, is what costs. Only a row either refuses
is read line by line, to say what is wrong with it.
"""

from __future__ import annotations

import os
import re
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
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
#: encoders read past a limit when a joint is pushed onto it: a real recording
#: (birl_baxter_tasks' open-drawer segment 4) holds right_e1 at 0.0143 rad (37 encoder counts)
#: above its 2.618 rad upper limit. Values are kept as read (not clipped) so a file
#: round-trips exactly; the simulated arm clips on playback.
LIMIT_TOLERANCE = 0.02
#: Gripper positions are percent, 0 (closed) to 100 (open); this much slack (percent) is allowed.
GRIPPER_TOLERANCE = 1.0


@dataclass(frozen=True)
class Layout:
    """One accepted column layout: its letter, what it is, and its exact header."""

    name: str
    title: str
    columns: tuple[str, ...]
    #: What one row holds, for the hint of a row with the wrong number of cells.
    row_hint: str

    @property
    def header(self) -> str:
        return ",".join(self.columns)

    @property
    def joint_cols(self) -> np.ndarray:
        """Column indices of the joint angles, in file order."""
        return np.array([i for i, c in enumerate(self.columns) if c in _ARM_JOINTS])

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(self.columns[i] for i in self.joint_cols)

    @property
    def gripper_cols(self) -> dict[str, int]:
        return {c.split("_")[0]: i for i, c in enumerate(self.columns) if c.endswith("_gripper")}

    @property
    def sides(self) -> tuple[str, ...]:
        return tuple(s for s in ARMS if f"{s}_s0" in self.columns)

    @property
    def order(self) -> np.ndarray:
        """File columns in the order rows are held: time, the joints, then the grippers.

        Holding the joints side by side lets the trajectory take them as one slice (one copy
        of a 10^6-row table instead of two)."""
        return np.array([0, *self.joint_cols, *self.gripper_cols.values()])

    @property
    def stored(self) -> tuple[str, ...]:
        """The column names in :attr:`order`."""
        return tuple(self.columns[i] for i in self.order)


_ARM_JOINTS = frozenset(joint_names("left") + joint_names("right"))


def _one_arm(side: Side) -> tuple[str, ...]:
    return ("time", *joint_names(side), f"{side}_gripper")


#: The layouts real recordings use (``/work/shared/data/real-baxter/README.md``): the SDK's
#: own (A), both arms without grippers (B, written by recorders whose robot had no gripper
#: fitted) and one arm with its gripper (C, written by recorders that log the arm being
#: guided). The order is the order they are named in messages.
LAYOUTS: tuple[Layout, ...] = (
    Layout(
        "A",
        "the SDK joint_recorder's 17 columns",
        SDK_COLUMNS,
        "time, 7 left joints, left gripper, 7 right joints, right gripper",
    ),
    Layout(
        "B",
        "both arms without grippers, 15 columns",
        ("time", *joint_names("left"), *joint_names("right")),
        "time, 7 left joints, 7 right joints",
    ),
    Layout(
        "C",
        "the right arm and its gripper, 9 columns",
        _one_arm("right"),
        "time, 7 right joints, right gripper",
    ),
    Layout(
        "C",
        "the left arm and its gripper, 9 columns",
        _one_arm("left"),
        "time, 7 left joints, left gripper",
    ),
)
LAYOUT_A = LAYOUTS[0]


@dataclass(frozen=True)
class TimeLimits:
    """What the time column of a recording must look like to be used.

    The defaults come from the recorders: ``joint_recorder`` samples at 100 Hz, the real files
    run from about 32 Hz to 200 Hz, their longest pause is 0.64 s (in a still phase) and one
    sample pair only 0.2 ms apart (the recorder's first row). A median step outside
    ``min_step .. max_step`` is a time column in the wrong unit (ms or ns read as s); a longer
    pause than ``max_gap`` is a recorder that stalled or rows cut out; more than
    ``max_duration`` is pasted recordings or a wrong unit (a 10^6-row recording at 100 Hz,
    2.8 h, is still accepted). Each would make a 100 Hz resampling of the motion meaningless
    or unboundedly large.
    """

    max_duration: float = 4 * 3600.0
    max_gap: float = 1.0
    min_step: float = 1e-3
    max_step: float = 0.5


#: The limits :func:`read_sdk_csv` and :func:`sdk_csv_text` apply by default.
TIME_LIMITS = TimeLimits()

_HEADER_HINT = (
    "the first line must name the columns of one accepted layout: "
    + "; ".join(f"{lay.name}, {lay.title}: {lay.header}" for lay in LAYOUTS[:3])
    + " (or the same for the left arm)"
)
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)
_NONFINITE = re.compile(r"[+-]?(?:nan|inf|infinity)", re.ASCII | re.IGNORECASE)
#: Bytes of a body that only holds numbers of the reader's grammar (no nan/inf): for these,
#: loadtxt accepts exactly what the line-by-line reader accepts.
_PLAIN_BYTES = b"0123456789.+-eE, \t\n"
_BOM = b"\xef\xbb\xbf"


def _show(cell: str, limit: int = 40) -> str:
    """A cell quoted for a message, shortened so a 1 MB line does not flood the terminal."""
    return repr(cell if len(cell) <= limit else cell[:limit] + "...")


# ------------------------------------------------------------------------------ reading
def read_sdk_csv(
    path: str | Path,
    *,
    limit_tolerance: float = LIMIT_TOLERANCE,
    time_limits: TimeLimits | None = TIME_LIMITS,
    arm: str | None = None,
) -> Trajectory:
    """Load a recording in one of the :data:`LAYOUTS` (the SDK's ``joint_recorder`` CSV first).

    Returns a :class:`Trajectory` with the joints the file has, in file order (all 14,
    ``left_s0`` .. ``right_w2``, for the SDK layout; positions shape ``(n_steps, n_joints)``)
    and grippers ``{side: (n_steps,)}`` for the gripper columns it has. Times are kept as
    recorded (they start above 0 in real files). ``arm="left"`` returns only that arm, and a
    clear error if the file has none. ``time_limits=None`` skips the checks of
    :class:`TimeLimits`.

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
    return read_sdk_csv_text(
        raw, p, limit_tolerance=limit_tolerance, time_limits=time_limits, arm=arm
    )


def _decode(raw: bytes, path: str | Path | None) -> str:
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
    time_limits: TimeLimits | None = TIME_LIMITS,
    arm: str | None = None,
) -> Trajectory:
    """Parse the contents of a recording (``str``, or ``bytes`` taken as UTF-8).

    ``path`` is only used in error messages. Same result and errors as :func:`read_sdk_csv`.
    """
    if isinstance(text, str):
        data = text.encode("utf-8", "surrogatepass")
    else:
        data = bytes(text)
    nul = data.find(b"\x00")
    if nul >= 0:
        raise TrajectoryFileError(
            path,
            "is a binary file, not a joint_recorder CSV (it holds a NUL byte)",
            line=data.count(b"\n", 0, nul) + 1,
            hint="give a text CSV written by joint_recorder.py or by baxter-tutor",
        )
    if not data.isascii():
        _decode(data, path)  # only to report a bad byte; the parsers read the bytes
    if data.startswith(_BOM):  # a BOM left by a spreadsheet
        data = data[len(_BOM) :]
    if b"\r" in data:
        data = data.replace(b"\r\n", b"\n")
    end = _content_end(data)
    if end == 0:
        raise TrajectoryFileError(
            path,
            "the file is empty",
            line=1,
            hint="record with joint_recorder.py (stop it with Ctrl-C after the motion)",
        )
    header_end = data.find(b"\n", 0, end)
    header_end = end if header_end < 0 else header_end
    layout = _layout_of(data[:header_end].decode("utf-8"), path)
    n_rows = _rows_up_to_two(data, header_end, end)
    if n_rows < 2:
        raise TrajectoryFileError(
            path,
            f"has {n_rows} data row{'s' if n_rows != 1 else ''}; a trajectory needs at least two",
            line=n_rows + 1,
            hint="the recording was stopped at once, or the file was cut short",
        )
    if arm is not None and arm not in layout.sides:
        raise TrajectoryFileError(
            path,
            f"has no {arm} arm: its header is layout {layout.name}, {layout.title}",
            line=1,
            hint=f"give a recording of the {arm} arm, or choose the arm it has "
            f"(--arm {layout.sides[0]})",
        )
    table = _parse_body(data, header_end + 1, end, layout, path, limit_tolerance)
    _check_values(table, layout, path, limit_tolerance)
    if time_limits is not None:
        _check_times(table[:, 0], path, time_limits)
    n_joints = len(layout.joint_names)
    traj = Trajectory(
        times=table[:, 0],
        positions=table[:, 1 : 1 + n_joints],
        joint_names=layout.joint_names,
        grippers={side: table[:, 1 + n_joints + k] for k, side in enumerate(layout.gripper_cols)},
    )
    return traj if arm is None else traj.arm(arm)


def _rows_up_to_two(data: bytes, header_end: int, end: int) -> int:
    """How many data lines follow the header, counted only up to 2 (that is all we need)."""
    if header_end >= end:
        return 0
    second = data.find(b"\n", header_end + 1, end)
    return 1 if second < 0 else 2


def _content_end(data: bytes) -> int:
    """Where the content ends once trailing blank (whitespace-only) lines are dropped."""
    end = len(data)
    while end > 0:
        nl = data.rfind(b"\n", 0, end)
        if data[nl + 1 : end].decode("utf-8", "replace").strip():
            return end
        end = max(nl, 0)
    return 0


def _layout_of(line: str, path: str | Path | None) -> Layout:
    """The layout whose exact header ``line`` is (spaces around names allowed), or an error."""
    cells = [c.strip() for c in line.split(",")]
    for layout in LAYOUTS:
        if tuple(cells) == layout.columns:
            return layout
    if cells and (_NUMBER.fullmatch(cells[0]) or _NONFINITE.fullmatch(cells[0])):
        raise TrajectoryFileError(
            path, "has no header: the first line holds numbers", line=1, hint=_HEADER_HINT
        )
    near = max(LAYOUTS, key=lambda lay: (len(set(cells) & set(lay.columns)), -len(lay.columns)))
    want = near.columns
    missing = [c for c in want if c not in cells]
    extra = [c for c in cells if c not in want]
    size = f"the header has {len(cells)} columns, layout {near.name} has {len(want)}"
    if len(cells) < len(want) and missing:
        problem = f"wrong header: column {missing[0]!r} is missing ({size})"
    elif len(cells) > len(want):
        problem = (
            f"wrong header: unexpected column {_show(extra[0] if extra else cells[len(want)])} "
            f"({size})"
        )
    else:
        i = next(i for i, (got, w) in enumerate(zip(cells, want, strict=True)) if got != w)
        problem = f"wrong header: column {i + 1} is {_show(cells[i])}, expected {want[i]!r}"
    found = _show(",".join(cells), 200)
    raise TrajectoryFileError(
        path,
        f"{problem}; the nearest accepted layout is {near.name}, {near.title}; found {found}",
        line=1,
        hint=_HEADER_HINT,
    )


# ------------------------------------------------------------------------------ the body
#: Bodies at least this large (bytes) go to the compiled parser even in a process that has
#: not loaded it yet: loading it costs about what loadtxt spends on this many bytes.
_JIT_MIN_BYTES = 64 * 2**20
#: Once the compiled parser is loaded, bodies from this size use it.
_JIT_WARM_BYTES = 2**20
#: Bodies at least this large are parsed in two halves on two threads.
_SPLIT_BYTES = 16 * 2**20
_HARD_ROWS = 4096  # rows' worth of numbers left for float() per call of the compiled parser
_jit_broken = False


def _parse_body(
    data: bytes,
    start: int,
    stop: int,
    layout: Layout,
    path: str | Path | None,
    limit_tolerance: float,
) -> np.ndarray:
    """``data[start:stop]`` as floats, shape ``(n_rows, n_cols)`` with the columns in
    ``layout.order``; raises the first problem."""
    size = stop - start
    warm = "baxter_tutor.robot._csv_jit" in sys.modules
    if not _jit_broken and (size >= _JIT_MIN_BYTES or (warm and size >= _JIT_WARM_BYTES)):
        table = _parse_compiled(data, start, stop, layout, path, limit_tolerance)
        if table is not None:
            return table
    lines = data[start:stop].decode("utf-8").split("\n")
    if not data[start:stop].translate(None, _PLAIN_BYTES):
        table = _loadtxt(lines, len(layout.columns))
        if table is not None:
            return table[:, layout.order]
    _scan_body(lines, layout, path, limit_tolerance)


def _cores() -> int:
    """The cores this process may run on."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def _parse_compiled(
    data: bytes,
    start: int,
    stop: int,
    layout: Layout,
    path: str | Path | None,
    limit_tolerance: float,
) -> np.ndarray | None:
    """The compiled parser's table, or None if numba cannot run here (then loadtxt reads).

    The table is allocated for the most rows the bytes could hold (a row takes at least two
    bytes per cell), which costs address space only: pages are touched as rows are written,
    so the file need not be counted first. A large body is cut in two at a line end and the
    halves parsed on two threads; the second half's rows are then moved up behind the first.
    """
    global _jit_broken
    try:
        from baxter_tutor.robot import _csv_jit
    except Exception:  # noqa: BLE001 - numba missing or broken: the numpy path reads the file
        _jit_broken = True
        return None
    n_cols = len(layout.columns)

    def most_rows(a: int, b: int) -> int:
        return (b - a + 1) // (2 * n_cols) + 1

    parts = [(start, stop, 0)]
    mid = data.find(b"\n", start + (stop - start) // 2, stop)
    if stop - start >= _SPLIT_BYTES and mid > 0 and _cores() > 1:
        parts = [(start, mid + 1, 0), (mid + 1, stop, most_rows(start, mid + 1))]
    try:
        table = np.empty((most_rows(start, stop) + len(parts), n_cols))
    except MemoryError:  # no overcommit here: read with the exact size
        return None

    def run(part: tuple[int, int, int]) -> tuple[int, TrajectoryFileError | None]:
        return _run_compiled(_csv_jit, data, part, stop, table, layout, path)

    try:
        if len(parts) == 1:
            results = [run(parts[0])]
        else:
            from concurrent.futures import ThreadPoolExecutor

            with ThreadPoolExecutor(len(parts)) as pool:
                results = list(pool.map(run, parts))
    except TrajectoryFileError:
        raise
    except Exception:  # noqa: BLE001 - numba failed to compile or load its cache
        _jit_broken = True
        return None
    filled = 0  # rows in place at the top of the table
    for (_, _, first), (end_row, problem) in zip(parts, results, strict=True):
        if first > filled:
            table[filled : filled + end_row - first] = table[first:end_row]
        filled += end_row - first
        if problem is not None:
            _check_values(table[:filled], layout, path, limit_tolerance)
            raise TrajectoryFileError(path, problem.problem, line=filled + 2, hint=problem.hint)
    return table[:filled]


def _run_compiled(
    jit: ModuleType,
    data: bytes,
    part: tuple[int, int, int],
    body_end: int,
    table: np.ndarray,
    layout: Layout,
    path: str | Path | None,
) -> tuple[int, TrajectoryFileError | None]:
    """Parse one part of the body into ``table`` from its row; the row after the last one
    filled, and the error of the first malformed line (whose line number is set by the
    caller, who knows how many rows came before this part)."""
    pos, stop, row = part
    n_cols = table.shape[1]
    buf = np.frombuffer(data, np.uint8)
    hard = np.empty((_HARD_ROWS * n_cols, 3), np.int64)
    flat = table.reshape(-1)
    dest = np.argsort(layout.order)  # file column -> held column
    while True:
        pos, row, n_hard, code = jit.parse_rows(buf, pos, stop, dest, table, row, hard)
        if n_hard:
            spans = hard[:n_hard].tolist()
            flat[hard[:n_hard, 0]] = [float(data[a:b]) for _, a, b in spans]
        if code == jit.DONE:
            return row, None
        if code == jit.HARD_FULL:
            continue
        line_end = data.find(b"\n", pos, stop)
        line_end = stop if line_end < 0 else line_end
        text = data[pos:line_end].decode("utf-8")
        values, problem = _line_problem(text, 0, line_end == body_end, path, layout)
        if problem is not None:
            return row, problem
        table[row] = np.asarray(values)[layout.order]  # a row with nan or inf: read here
        row += 1
        pos = line_end + 1
        if pos >= stop:
            return row, None


_CHUNK = 20_000  # lines per loadtxt call when locating a problem


def _loadtxt(lines: Sequence[str], n_cols: int) -> np.ndarray | None:
    """``lines`` as floats, shape ``(len(lines), n_cols)``, or None if any is not n_cols numbers."""
    if "" in lines:  # loadtxt would skip empty lines silently
        return None
    try:
        data = np.loadtxt(lines, delimiter=",", comments=None, ndmin=2, dtype=float)
    except Exception:  # noqa: BLE001 - any loadtxt failure is located by the scan
        return None
    return data if data.shape == (len(lines), n_cols) else None


def _cell_value(cell: str) -> float | None:
    c = cell.strip(" \t")
    if _NUMBER.fullmatch(c) or _NONFINITE.fullmatch(c):
        return float(c)
    return None


def _line_problem(
    text: str, line: int, last: bool, path: str | Path | None, layout: Layout
) -> tuple[list[float] | None, TrajectoryFileError | None]:
    """The values of one data line, or the problem that stops it being a row of ``layout``."""
    if not text.strip():
        return None, TrajectoryFileError(
            path,
            "empty line in the middle of the data",
            line=line,
            hint="delete the empty line; every line after the header is one sample",
        )
    cells = text.split(",")
    n_cols = len(layout.columns)
    if len(cells) != n_cols:
        cut = last and len(cells) < n_cols
        return None, TrajectoryFileError(
            path,
            f"wrong number of cells: {len(cells)}, expected {n_cols}"
            + (" (the last line is cut short)" if cut else ""),
            line=line,
            hint=(
                "the file was truncated while being written; delete the incomplete last line"
                if cut
                else f"every row of layout {layout.name} needs {layout.row_hint}, "
                "separated by commas"
            ),
        )
    values = [_cell_value(c) for c in cells]
    bad = next((k for k, v in enumerate(values) if v is None), None)
    if bad is not None:
        return None, TrajectoryFileError(
            path,
            f"non-numeric value {_show(cells[bad].strip())} in column {layout.columns[bad]!r}",
            line=line,
            hint="every cell after the header must be a number such as 0.413201 or -1.19",
        )
    return values, None  # type: ignore[return-value]


def _scan_body(
    body: list[str], layout: Layout, path: str | Path | None, limit_tolerance: float
) -> NoReturn:
    """Find and raise the first problem in ``body`` after the fast path failed.

    Chunks that loadtxt accepts are skipped; the first chunk it refuses is scanned line by
    line. Rows before the first malformed line are checked for value problems (NaN, time,
    limits) first, so the error reported is always the earliest one in the file.
    """
    n_cols = len(layout.columns)
    parsed: list[np.ndarray] = []
    problem: TrajectoryFileError | None = None
    for begin in range(0, len(body), _CHUNK):
        chunk = body[begin : begin + _CHUNK]
        plain = not "".join(chunk).encode().translate(None, _PLAIN_BYTES)
        arr = _loadtxt(chunk, n_cols) if plain else None
        if arr is None:
            rows: list[list[float]] = []
            for i, text in enumerate(chunk):
                k = begin + i
                values, problem = _line_problem(text, k + 2, k == len(body) - 1, path, layout)
                if problem is not None:
                    break
                rows.append(values)  # type: ignore[arg-type]
            arr = np.array(rows, dtype=float).reshape(-1, n_cols)
        parsed.append(arr)
        if problem is not None:
            break
    if parsed:
        _check_values(np.vstack(parsed)[:, layout.order], layout, path, limit_tolerance)
    if problem is None:  # loadtxt refused something the scan accepts
        problem = TrajectoryFileError(
            path, "cannot be parsed as numbers", hint="check the file in a text editor"
        )
    raise problem


# ------------------------------------------------------------------------------ checks
def _check_values(
    data: np.ndarray,
    layout: Layout,
    path: str | Path | None,
    limit_tolerance: float,
) -> None:
    """Raise for the first row with a NaN/inf, a time that does not increase or a bad angle.

    ``data`` shape ``(n_rows, n_cols)``, columns in ``layout.order``; row ``i`` is file line
    ``i + 2``. Within one row NaN/inf is reported before time, time before limits.
    ``limit_tolerance=inf`` skips the limits. Column minima and maxima clear a good table
    in a few passes; only a bad one is searched row by row.
    """
    if data.shape[0] == 0:
        return
    n_joints = len(layout.joint_names)
    lower = np.tile(LOWER, n_joints // 7) - limit_tolerance
    upper = np.tile(UPPER, n_joints // 7) + limit_tolerance
    low, high = data.min(axis=0), data.max(axis=0)
    t = data[:, 0]
    if (
        np.isfinite(low).all()
        and np.isfinite(high).all()
        and bool(np.all(t[1:] > t[:-1]))
        and (
            not np.isfinite(limit_tolerance)
            or (
                np.all(low[1 : 1 + n_joints] >= lower)
                and np.all(high[1 : 1 + n_joints] <= upper)
                and np.all(low[1 + n_joints :] >= -GRIPPER_TOLERANCE)
                and np.all(high[1 + n_joints :] <= 100.0 + GRIPPER_TOLERANCE)
            )
        )
    ):
        return
    _raise_first_value_problem(data, layout, path, limit_tolerance, lower, upper)


def _raise_first_value_problem(
    data: np.ndarray,
    layout: Layout,
    path: str | Path | None,
    limit_tolerance: float,
    lower: np.ndarray,
    upper: np.ndarray,
) -> None:
    n = data.shape[0]
    n_joints = len(layout.joint_names)
    names = layout.stored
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
        ang = data[:, 1 : 1 + n_joints]
        with np.errstate(invalid="ignore"):
            out = (ang < lower) | (ang > upper)
        if out.any():
            problems.append((int(np.argmax(out.any(axis=1))), 2, "limit"))
        grip = data[:, 1 + n_joints :]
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
        # the first bad cell in file order, as a reader of the line would find it
        col = min(np.flatnonzero(~np.isfinite(r)), key=lambda c: int(layout.order[c]))
        raise TrajectoryFileError(
            path,
            f"{'NaN' if np.isnan(r[col]) else 'infinite value'} in column {names[col]!r}",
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
        ang = r[1 : 1 + n_joints]
        k = int(np.argmax((ang < lower) | (ang > upper)))
        if ang[k] < lower[k]:
            where = f"below its lower limit {lower[k] + limit_tolerance:.4f}"
        else:
            where = f"above its upper limit {upper[k] - limit_tolerance:.4f}"
        raise TrajectoryFileError(
            path,
            f"angle outside the joint limits: {names[1 + k]} = {float(ang[k])!r} rad is {where} "
            f"rad (tolerance {limit_tolerance} rad)",
            line=line,
            hint="Baxter cannot reach this angle; is it in degrees, or from another robot?",
        )
    g = r[1 + n_joints :]
    k = int(np.argmax((g < -GRIPPER_TOLERANCE) | (g > 100.0 + GRIPPER_TOLERANCE)))
    raise TrajectoryFileError(
        path,
        f"gripper value {float(g[k])!r} in column {names[1 + n_joints + k]!r} is outside 0..100",
        line=line,
        hint="gripper positions are percent open, 0 to 100",
    )


def _seconds(s: float) -> str:
    return f"{s:.3g} s" if s < 120 else f"{s:.3g} s = {s / 3600:.3g} h"


def _check_times(t: np.ndarray, path: str | Path | None, limits: TimeLimits) -> None:
    """Raise if the (finite, strictly increasing) times ``(n_rows,)`` break ``limits``.

    The duration is checked first (a wrong unit shows there most plainly), then the longest
    pause, then the median step. Row ``i`` is file line ``i + 2``.
    """
    span = t - t[0]
    if span[-1] > limits.max_duration:
        k = int(np.argmax(span > limits.max_duration))
        raise TrajectoryFileError(
            path,
            f"the recording lasts {_seconds(float(span[-1]))}, from {float(t[0])!r} s on line 2 "
            f"to {float(t[-1])!r} s on line {t.size + 1}; a recording may last at most "
            f"{_seconds(limits.max_duration)}, a limit passed on this line",
            line=k + 2,
            hint="is the time column in milliseconds or nanoseconds instead of seconds, or "
            "were several recordings pasted together? Convert the times to seconds or split "
            "the file",
        )
    steps = np.diff(t)
    k = int(np.argmax(steps))
    if steps[k] > limits.max_gap:
        raise TrajectoryFileError(
            path,
            f"a pause of {_seconds(float(steps[k]))} between samples: {float(t[k + 1])!r} s "
            f"follows {float(t[k])!r} s on line {k + 2}; samples may be at most "
            f"{_seconds(limits.max_gap)} apart",
            line=k + 3,
            hint="the recorder stalled or rows were cut out; record the motion again, or "
            f"split the file into lines 2-{k + 2} and {k + 3}-{t.size + 1} (each with the header)",
        )
    step = float(np.median(steps))
    if not limits.min_step <= step <= limits.max_step:
        raise TrajectoryFileError(
            path,
            f"samples are {step:.3g} s apart (median; a rate of {1.0 / step:.4g} Hz); a "
            f"recording must run at {1.0 / limits.max_step:.3g} to {1.0 / limits.min_step:.4g} "
            "Hz (joint_recorder writes 100 Hz)",
            line=2,
            hint="is the time column in another unit than seconds? Convert it to seconds",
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
    joint_cols = {"left": range(1, 8), "right": range(9, 16)}
    table[:, 0] = traj.times
    for side in ARMS:
        side_t: Side = side
        for k, short in enumerate(SHORT_NAMES):
            name = f"{side}_{short}"
            col = joint_cols[side][k]
            if name in traj.joint_names:
                table[:, col] = traj.positions[:, traj.joint_names.index(name)]
            else:
                table[:, col] = POSES[fill_pose][side_t][k]
        table[:, LAYOUT_A.gripper_cols[side]] = traj.grippers.get(side, np.full(n, 100.0))
    return table


def sdk_csv_text(
    traj: Trajectory,
    *,
    fill_pose: str = "untuck",
    path: str | Path | None = None,
    limit_tolerance: float = LIMIT_TOLERANCE,
    time_limits: TimeLimits | None = TIME_LIMITS,
) -> str:
    """The ``joint_recorder`` CSV text of ``traj`` (header, one ``\\n``-terminated row per step).

    Joints the trajectory lacks (usually the whole other arm) are written at their
    ``POSES[fill_pose]`` angle and a missing gripper at 100 (open), as the recorder would show
    an arm held still. Angles are written with ``repr`` (shortest exact form, as the recorder's
    ``str(angle)``), times with ``%f`` unless 6 decimals would change the value, so reading the
    text back gives identical floats.

    Raises :class:`TrajectoryFileError` (naming ``path``) if the result would not load: fewer
    than two steps, NaN/inf, an angle beyond the limits, a gripper outside 0..100 or times
    outside ``time_limits``.
    """
    table = _full_table(traj, fill_pose)
    if table.shape[0] < 2:
        raise TrajectoryFileError(
            path,
            f"cannot write a trajectory of {table.shape[0]} step(s); a file needs two rows",
            hint="record or generate a longer motion",
        )
    try:
        _check_values(table[:, LAYOUT_A.order], LAYOUT_A, path, limit_tolerance)
        if time_limits is not None:
            _check_times(table[:, 0], path, time_limits)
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
    time_limits: TimeLimits | None = TIME_LIMITS,
) -> None:
    """Write ``traj`` as a ``joint_recorder`` CSV at ``path`` (see :func:`sdk_csv_text`).

    The file is written to a temporary file beside it and moved into place
    (:func:`~baxter_tutor.common.files.atomic_write_text`), so a crash or a power loss leaves
    either the old file or the complete new one, never half of either. A failed write raises
    the helper's error (:class:`~baxter_tutor.common.errors.NoSpaceError` for a full disk).
    """
    p = Path(path)
    text = sdk_csv_text(
        traj, fill_pose=fill_pose, path=p, limit_tolerance=limit_tolerance, time_limits=time_limits
    )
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
