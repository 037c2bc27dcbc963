"""Baxter SDK joint_recorder CSV: exact header, quirks of real files, the three layouts real
recordings use, exact round trips, acceptance by the SDK's two playback scripts, one clear
error per malformed case (times included), and the compiled parser agreeing with the
line-by-line reader. Reading speed is measured in benchmarks/bench_csv.py, not here."""

from __future__ import annotations

from contextlib import contextmanager
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
import real_recordings
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from baxter_tutor.common.errors import BaxterTutorError, ExitCode, TrajectoryFileError
from baxter_tutor.robot import sdk_csv
from baxter_tutor.robot.joints import LOWER, POSES, UPPER, joint_names
from baxter_tutor.robot.sdk_csv import (
    LAYOUTS,
    LIMIT_TOLERANCE,
    SDK_HEADER,
    TimeLimits,
    read_sdk_csv,
    read_sdk_csv_text,
    sdk_csv_text,
    write_sdk_csv,
)
from baxter_tutor.robot.trajectory import Trajectory

DATA = Path(__file__).parent / "data"
GOOD = DATA / "good" / "recorder_quirks.csv"
BAD = DATA / "bad"
ALL14 = tuple(joint_names("left") + joint_names("right"))


def _traj(n: int = 50, names: tuple[str, ...] = ALL14, seed: int = 0, t0: float = 0.5):
    rng = np.random.default_rng(seed)
    idx = [i % 7 for i in range(len(names))]
    lo, hi = LOWER[idx], UPPER[idx]
    pos = rng.uniform(lo, hi, size=(n, len(names)))
    times = t0 + np.cumsum(rng.uniform(0.001, 0.02, n))
    sides = {nm.split("_")[0] for nm in names}
    grippers = {s: rng.uniform(0, 100, n) for s in sides}
    return Trajectory(times, pos, names, grippers)


# ------------------------------------------------------------------ format
def test_header_is_the_recorders_exact_17_columns():
    assert SDK_HEADER == (
        "time,left_s0,left_s1,left_e0,left_e1,left_w0,left_w1,left_w2,left_gripper,"
        "right_s0,right_s1,right_e0,right_e1,right_w0,right_w1,right_w2,right_gripper"
    )
    assert len(SDK_HEADER.split(",")) == 17


def test_real_recording_quirks_load():
    traj = read_sdk_csv(GOOD)
    assert traj.joint_names == ALL14
    assert set(traj.grippers) == {"left", "right"}
    assert traj.positions.shape == (300, 14)
    # first time above zero, first two rows about 0.1 ms apart
    assert traj.times[0] == 0.413201
    assert traj.times[1] - traj.times[0] == pytest.approx(0.000104, abs=1e-9)
    # gripper runs the whole 0..100 range
    assert traj.grippers["left"].min() == 0.0 and traj.grippers["left"].max() == 100.0
    # a reading a hair past w1's upper limit is kept as recorded, not clipped
    w1 = traj.column("left_w1")
    assert w1.max() == 2.0947 and w1.max() > UPPER[5]


def test_recorder_file_rewrites_byte_identical(tmp_path):
    original = GOOD.read_text()
    traj = read_sdk_csv(GOOD)
    assert sdk_csv_text(traj) == original
    out = tmp_path / "again.csv"
    write_sdk_csv(out, traj)
    assert out.read_bytes() == GOOD.read_bytes()
    again = read_sdk_csv(out)
    assert np.array_equal(again.times, traj.times)
    assert np.array_equal(again.positions, traj.positions)
    for side in ("left", "right"):
        assert np.array_equal(again.grippers[side], traj.grippers[side])


def test_write_read_is_exact_for_full_precision_values(tmp_path):
    traj = _traj(200, seed=3)
    # times with far more than 6 decimals, and two 0.3 microseconds apart: %f would merge them
    times = np.array(traj.times)
    times[1] = times[0] + 3e-7
    traj = traj.with_times(times)
    path = tmp_path / "t.csv"
    write_sdk_csv(path, traj)
    back = read_sdk_csv(path)
    assert np.array_equal(back.times, traj.times)
    assert np.array_equal(back.positions, traj.positions)
    assert all(np.array_equal(back.grippers[s], traj.grippers[s]) for s in ("left", "right"))
    # and a second write is byte-identical to the first
    assert sdk_csv_text(back) == path.read_text()


def test_times_use_recorder_format_when_exact():
    traj = Trajectory([0.41, 0.42, 0.4300001234], np.zeros((3, 14)), ALL14)
    rows = sdk_csv_text(traj).splitlines()[1:]
    assert [r.split(",")[0] for r in rows] == ["0.410000", "0.420000", "0.4300001234"]


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(2, 30),
    seed=st.integers(0, 2**31),
    t0=st.floats(-1e4, 1e6, allow_nan=False),
    step=st.floats(1e-9, 10.0),
)
def test_round_trip_property(n, seed, t0, step):
    rng = np.random.default_rng(seed)
    times = t0 + np.cumsum(rng.uniform(step, 2 * step, n))
    if not np.all(np.diff(times) > 0):
        return  # floats too coarse at this magnitude for a strictly increasing series
    pos = rng.uniform(np.tile(LOWER, 2), np.tile(UPPER, 2), (n, 14))
    traj = Trajectory(times, pos, ALL14, {"left": rng.uniform(0, 100, n), "right": np.zeros(n)})
    # any spacing at all: the exactness of the text, not the recorder's rate, is under test
    back = read_sdk_csv_text(sdk_csv_text(traj, time_limits=None), time_limits=None)
    assert np.array_equal(back.times, traj.times)
    assert np.array_equal(back.positions, traj.positions)
    assert np.array_equal(back.grippers["left"], traj.grippers["left"])


@pytest.mark.parametrize("side", ["left", "right"])
@pytest.mark.parametrize("fill", ["untuck", "neutral"])
def test_one_arm_gets_the_other_arm_filled(side, fill):
    traj = _traj(20, names=tuple(joint_names(side)), seed=1)
    back = read_sdk_csv_text(sdk_csv_text(traj, fill_pose=fill))
    other = "right" if side == "left" else "left"
    assert np.array_equal(back.arm(side).positions, traj.positions)
    assert np.array_equal(back.grippers[side], traj.grippers[side])
    assert np.array_equal(back.arm(other).positions, np.tile(POSES[fill][other], (20, 1)))
    assert np.all(back.grippers[other] == 100.0)


def test_writer_refuses_what_the_reader_would_reject(tmp_path):
    with pytest.raises(TrajectoryFileError, match="1 step"):
        sdk_csv_text(Trajectory([0.0], np.zeros((1, 14)), ALL14))
    beyond = np.zeros((3, 14))
    beyond[1, 3] = 3.0  # left_e1 upper limit is 2.618
    with pytest.raises(TrajectoryFileError, match="left_e1"):
        sdk_csv_text(Trajectory([0.0, 0.1, 0.2], beyond, ALL14))
    nan = np.zeros((3, 14))
    nan[2, 0] = np.nan
    with pytest.raises(TrajectoryFileError, match="NaN"):
        sdk_csv_text(Trajectory([0.0, 0.1, 0.2], nan, ALL14))
    with pytest.raises(ValueError, match="not a Baxter arm joint"):
        sdk_csv_text(Trajectory([0.0, 0.1], np.zeros((2, 1)), ("head_pan",)))
    with pytest.raises(ValueError, match="fill pose"):
        sdk_csv_text(_traj(3, names=tuple(joint_names("left"))), fill_pose="home")


def test_failed_write_leaves_the_previous_file_intact(tmp_path):
    path = tmp_path / "keep.csv"
    write_sdk_csv(path, _traj(10))
    before = path.read_bytes()
    bad = np.zeros((3, 14))
    bad[0, 0] = 9.0
    with pytest.raises(TrajectoryFileError) as info:
        write_sdk_csv(path, Trajectory([0.0, 0.1, 0.2], bad, ALL14))
    assert str(path) in str(info.value)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.csv"]  # no temp file left


def test_write_into_missing_folder_is_a_clear_error(tmp_path):
    with pytest.raises(TrajectoryFileError, match="cannot be written"):
        write_sdk_csv(tmp_path / "nope" / "x.csv", _traj(5))


# ------------------------------------------------------------------ SDK playback parsing rules
def _sdk_position_playback_parse(text: str) -> list[tuple[float, dict, dict, float, float]]:
    """joint_position_file_playback.py's reading, re-implemented from the reference (2c).

    Keys come from the header; each row's fields after the time are paired with keys[1:]
    and only fields that parse as float are kept; the left command is the keys whose
    ``key[:-2] == 'left_'``, the right likewise; grippers are read by key.
    """

    def as_float(x):
        try:
            return float(x)
        except ValueError:
            return None

    lines = text.rstrip("\n").split("\n")
    keys = lines[0].rstrip().split(",")
    out = []
    for line in lines[1:]:
        values = [as_float(x) for x in line.rstrip().split(",")]
        cmd = {k: v for k, v in zip(keys[1:], values[1:], strict=False) if v is not None}
        left = {k: v for k, v in cmd.items() if k[:-2] == "left_"}
        right = {k: v for k, v in cmd.items() if k[:-2] == "right_"}
        out.append((values[0], left, right, cmd["left_gripper"], cmd["right_gripper"]))
    return out


def _sdk_trajectory_playback_parse(text: str) -> tuple[list[str], list[float], np.ndarray]:
    """joint_trajectory_file_playback.py's reading, re-implemented from the reference (2d).

    Joint names are the header names with ``name[:-3]`` equal to 'left' or 'right'; every row
    becomes a trajectory point at its time.
    """
    lines = text.rstrip("\n").split("\n")
    header = lines[0].rstrip().split(",")
    names = [n for n in header if n[:-3] in ("left", "right")]
    cols = [header.index(n) for n in names]
    times, points = [], []
    for line in lines[1:]:
        fields = line.rstrip().split(",")
        times.append(float(fields[0]))
        points.append([float(fields[c]) for c in cols])
    return names, times, np.array(points)


@pytest.mark.parametrize("names", [ALL14, tuple(joint_names("left")), tuple(joint_names("right"))])
def test_written_files_pass_the_sdk_playback_parsing_rules(names):
    traj = _traj(40, names=names, seed=5, t0=0.0)
    text = sdk_csv_text(traj)
    rows = _sdk_position_playback_parse(text)
    assert len(rows) == traj.n_steps
    for i, (t, left, right, gl, gr) in enumerate(rows):
        assert t == traj.times[i]
        assert sorted(left) == sorted(joint_names("left"))  # exactly the 7 joints, no gripper
        assert sorted(right) == sorted(joint_names("right"))
        assert 0.0 <= gl <= 100.0 and 0.0 <= gr <= 100.0
    names_t, times_t, points = _sdk_trajectory_playback_parse(text)
    assert names_t == list(ALL14)  # gripper columns excluded
    assert np.all(np.diff(times_t) > 0)  # the action server needs increasing point times
    for k, name in enumerate(traj.joint_names):
        assert np.array_equal(points[:, names_t.index(name)], traj.positions[:, k])


def test_recorder_file_passes_the_same_rules():
    rows = _sdk_position_playback_parse(GOOD.read_text())
    assert len(rows) == 300 and all(len(r[1]) == 7 and len(r[2]) == 7 for r in rows)


# ------------------------------------------------------------------ malformed files
BAD_CASES = {
    "empty.csv": (1, "the file is empty"),
    "header_only.csv": (1, "has 0 data rows"),
    "one_row.csv": (2, "has 1 data row; a trajectory needs at least two"),
    "truncated.csv": (6, "wrong number of cells: 9, expected 17 (the last line is cut short)"),
    "wrong_header.csv": (1, "column 5 is 'left_elbow', expected 'left_e1'"),
    "missing_column.csv": (1, "column 'left_w2' is missing"),
    "no_header.csv": (1, "has no header"),
    "non_numeric.csv": (4, "non-numeric value '-1.19O' in column 'left_e0'"),
    "nan.csv": (3, "NaN in column 'right_s1'"),
    "inf.csv": (4, "infinite value in column 'left_w0'"),
    "decreasing_time.csv": (5, "time does not increase: 0.42 s follows 0.422796 s on line 4"),
    "beyond_limits.csv": (3, "left_e1 = 111.2 rad is above its upper limit 2.6180"),
    "extra_cell.csv": (5, "wrong number of cells: 18, expected 17"),
    "blank_line.csv": (5, "empty line"),
    "gripper_out_of_range.csv": (4, "gripper value 255.0 in column 'left_gripper'"),
    "binary_garbage.csv": (2, "is a binary file"),
    "non_utf8.csv": (3, "is not UTF-8 text (byte 0xb0"),
}


@pytest.mark.parametrize("name", sorted(BAD_CASES))
def test_malformed_file_names_file_line_and_problem(name):
    line, problem = BAD_CASES[name]
    path = BAD / name
    with pytest.raises(TrajectoryFileError) as info:
        read_sdk_csv(path)
    err = info.value
    msg = str(err)
    assert msg.startswith(f"{path}, line {line}: "), msg
    assert problem in msg
    assert err.line == line and err.path == str(path)
    assert err.hint and "hint:" in msg
    assert err.exit_code == ExitCode.BAD_INPUT


def test_missing_file_is_not_found(tmp_path):
    path = tmp_path / "absent.csv"
    with pytest.raises(TrajectoryFileError) as info:
        read_sdk_csv(path)
    assert str(path) in str(info.value) and "no such file" in str(info.value)
    assert info.value.exit_code == ExitCode.NOT_FOUND


def test_directory_is_a_clear_error(tmp_path):
    with pytest.raises(TrajectoryFileError, match="is a directory"):
        read_sdk_csv(tmp_path)


def _rows(n: int = 5) -> list[str]:
    return sdk_csv_text(_traj(n, seed=9)).splitlines()[1:]


def test_equal_times_are_an_error():
    rows = _rows()
    cells = rows[2].split(",")
    cells[0] = rows[1].split(",")[0]
    rows[2] = ",".join(cells)
    with pytest.raises(TrajectoryFileError) as info:
        read_sdk_csv_text(SDK_HEADER + "\n" + "\n".join(rows), "eq.csv")
    assert info.value.line == 4 and "does not increase" in str(info.value)


def test_limit_tolerance_is_documented_and_applied():
    rows = _rows()
    head = SDK_HEADER + "\n"

    def with_e1(value: float) -> str:
        cells = rows[1].split(",")
        cells[4] = repr(float(value))
        return head + "\n".join([rows[0], ",".join(cells), *rows[2:]])

    just_past = UPPER[3] + LIMIT_TOLERANCE / 2
    traj = read_sdk_csv_text(with_e1(just_past))
    assert traj.column("left_e1")[1] == just_past  # kept as read
    with pytest.raises(TrajectoryFileError, match="left_e1"):
        read_sdk_csv_text(with_e1(UPPER[3] + 2 * LIMIT_TOLERANCE))
    with pytest.raises(TrajectoryFileError, match="tolerance 0"):
        read_sdk_csv_text(with_e1(just_past), limit_tolerance=0.0)


def test_earliest_problem_is_reported_first():
    rows = _rows(6)
    nan_row = rows[1].split(",")
    nan_row[3] = "nan"
    rows[1] = ",".join(nan_row)
    rows[4] = rows[4][:20]  # a malformed line later in the file
    with pytest.raises(TrajectoryFileError) as info:
        read_sdk_csv_text(SDK_HEADER + "\n" + "\n".join(rows), "two.csv")
    assert info.value.line == 3 and "NaN" in str(info.value)


def test_crlf_bom_and_spaced_header_load():
    text = sdk_csv_text(_traj(5))
    expected = read_sdk_csv_text(text)
    spaced = text.replace(",", ", ", 16)  # spaces after the header's commas
    for variant in ("\ufeff" + text, text.replace("\n", "\r\n"), spaced, text + "\n\n"):
        assert read_sdk_csv_text(variant).allclose(expected)


def test_bytes_are_decoded_like_a_file():
    text = sdk_csv_text(_traj(5))
    assert read_sdk_csv_text(text.encode()).allclose(read_sdk_csv_text(text))
    with pytest.raises(TrajectoryFileError, match="UTF-8"):
        read_sdk_csv_text(b"\xff\xfe" + text.encode(), "x.csv")


# ------------------------------------------------------------------ fuzzing
def _raise_only_ours(fn, arg) -> None:
    try:
        fn(arg, "fuzz.csv")
    except BaxterTutorError:
        pass


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.text(max_size=400))
def test_fuzz_text_raises_only_project_errors(text):
    _raise_only_ours(read_sdk_csv_text, text)


@settings(max_examples=150, deadline=None)
@given(st.binary(max_size=400))
def test_fuzz_bytes_raises_only_project_errors(data):
    _raise_only_ours(read_sdk_csv_text, data)


_CELL = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["", " ", "nan", "-inf", "1e999", "0x1", "1_0", "abc", "0.5\r", "+.5", "1."]),
    st.text(alphabet="0123456789.-+eE ,", max_size=8),
)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.lists(_CELL, min_size=15, max_size=19), min_size=0, max_size=6))
def test_fuzz_near_valid_rows_raise_only_project_errors(rows):
    text = SDK_HEADER + "\n" + "\n".join(",".join(r) for r in rows)
    try:
        traj = read_sdk_csv_text(text, "fuzz.csv")
    except BaxterTutorError as err:
        assert isinstance(err, TrajectoryFileError) and err.line is not None
    else:
        assert traj.n_steps >= 2 and np.all(np.isfinite(traj.positions))


# ------------------------------------------------------------------ a million rows
@pytest.fixture(scope="module")
def million_rows(tmp_path_factory) -> tuple[Path, list[str]]:
    """A 10^6-row recorder-style file (12 significant digits, like the recorder's str()).

    Its reading time is measured in benchmarks/bench_csv.py; here only what it reads."""
    rng = np.random.default_rng(0)
    q = rng.uniform(np.tile(LOWER, 2) + 0.01, np.tile(UPPER, 2) - 0.01, (97, 14))
    rests = [
        ",".join(f"{x:.12g}" for x in r[:7]) + ",100.0," + ",".join(f"{x:.12g}" for x in r[7:])
        for r in q
    ]
    n = 10**6
    times = (0.413201 + np.arange(n) * 0.01).tolist()
    body = [f"{t:f},{rests[i % 97]},0.0" for i, t in enumerate(times)]
    path = tmp_path_factory.mktemp("big") / "million.csv"
    path.write_text(SDK_HEADER + "\n" + "\n".join(body) + "\n")
    return path, body


def test_million_rows_read_exactly(million_rows):
    path, body = million_rows
    traj = read_sdk_csv(path)
    assert traj.positions.shape == (10**6, 14)
    assert traj.times[-1] == pytest.approx(0.413201 + 9999.99)
    for k in (0, 1, 96, 97, 500_001, 10**6 - 1):  # rows against float() of their own text
        cells = [float(c) for c in body[k].split(",")]
        assert traj.times[k] == cells[0]
        assert traj.positions[k].tolist() == cells[1:8] + cells[9:16]
        assert (traj.grippers["left"][k], traj.grippers["right"][k]) == (cells[8], cells[16])


def test_million_rows_error_near_the_end_is_located(million_rows):
    _, body = million_rows
    bad = list(body)
    bad[-3] = bad[-3].replace(",100.0,", ",1OO.0,")
    text = SDK_HEADER + "\n" + "\n".join(bad) + "\n"
    with pytest.raises(TrajectoryFileError) as info:
        read_sdk_csv_text(text, "bad_million.csv")
    assert info.value.line == 10**6 - 1  # 1-based: header is line 1, last row line 10^6 + 1
    assert "'1OO.0' in column 'left_gripper'" in str(info.value)


# ------------------------------------------------------------------ the compiled parser
@contextmanager
def compiled(split: bool = True):
    """Route every body, however small, through the compiled parser (split in two halves)."""
    with (
        mock.patch.object(sdk_csv, "_JIT_MIN_BYTES", 0),
        mock.patch.object(sdk_csv, "_SPLIT_BYTES", 0 if split else 2**62),
    ):
        yield


def _outcome(text: str) -> tuple[str, object]:
    try:
        traj = read_sdk_csv_text(text, "x.csv")
    except TrajectoryFileError as err:
        return "error", str(err)
    return "ok", (
        traj.times.tobytes(),
        traj.positions.tobytes(),
        {k: v.tobytes() for k, v in traj.grippers.items()},
    )


@settings(max_examples=150, deadline=None)
@given(
    st.lists(st.lists(_CELL, min_size=15, max_size=19), min_size=0, max_size=6),
    st.booleans(),
)
def test_compiled_parser_agrees_with_the_line_reader(rows, split):
    text = SDK_HEADER + "\n" + "\n".join(",".join(r) for r in rows)
    expected = _outcome(text)
    with compiled(split):
        assert _outcome(text) == expected


_GOOD_CELL = st.one_of(
    st.floats(-3.0, 3.0).map(repr),
    st.floats(-3.0, 3.0).map(lambda x: f"{x:.12g}"),
    st.floats(-3.0, 3.0).map(lambda x: f" {x:.3e}\t"),
    st.sampled_from(["0", "-0", "+.5", "1.", "0.000011", "2.0947", "1e-30", "-0.0E+00"]),
)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.lists(_GOOD_CELL, min_size=14, max_size=14), min_size=2, max_size=8))
def test_compiled_parser_gives_the_floats_float_gives(rows):
    body = [
        f"{0.41 + 0.01 * i:f},{','.join(r[:7])},100.0,{','.join(r[7:])},0.0"
        for i, r in enumerate(rows)
    ]
    text = SDK_HEADER + "\n" + "\n".join(body) + "\n"
    with compiled():
        traj = read_sdk_csv_text(text, "x.csv", limit_tolerance=float("inf"))
    want = np.array([[float(c) for c in line.split(",")] for line in body])
    assert np.array_equal(traj.times, want[:, 0])
    assert traj.positions.tobytes() == np.hstack([want[:, 1:8], want[:, 9:16]]).tobytes()


def test_compiled_parser_is_exact_on_many_doubles():
    """Clinger's fast path (15 digits) and the float() fallback (17 digits, big exponents)."""
    rng = np.random.default_rng(7)
    values = rng.uniform(-1.5, 1.5, (3000, 14)) * 10.0 ** rng.integers(-30, 3, (3000, 14))
    values = np.clip(values, -1.5, 1.5)
    formats = [repr, lambda x: f"{x:.15g}", lambda x: f"{x:.12g}", lambda x: f"{x:.16e}"]
    rows = [
        f"{0.5 + 0.01 * i:f},"
        + ",".join(formats[(i + k) % 4](x) for k, x in enumerate(v[:7]))
        + ",50.0,"
        + ",".join(formats[(i + k) % 4](x) for k, x in enumerate(v[7:]))
        + ",50.0"
        for i, v in enumerate(values.tolist())
    ]
    text = SDK_HEADER + "\n" + "\n".join(rows) + "\n"
    with compiled():
        traj = read_sdk_csv_text(text, limit_tolerance=float("inf"))
    want = np.array([[float(c) for c in r.split(",")] for r in rows])
    assert traj.positions.tobytes() == np.hstack([want[:, 1:8], want[:, 9:16]]).tobytes()


@pytest.mark.parametrize("split", [False, True])
def test_compiled_parser_reports_the_first_problem_with_its_line(split):
    rows = sdk_csv_text(_traj(400, seed=4)).splitlines()
    late = list(rows)
    late[300] = ",".join(["", *late[300].split(",")[1:]])  # line 301: an empty cell
    early = list(late)
    cells = early[120].split(",")
    cells[5] = "nan"  # line 121: a NaN before it
    early[120] = ",".join(cells)
    for text, line, problem in (
        (late, 301, "non-numeric value '' in column 'time'"),
        (early, 121, "NaN in column 'left_w0'"),
    ):
        with compiled(split), pytest.raises(TrajectoryFileError) as info:
            read_sdk_csv_text("\n".join(text), "x.csv")
        assert info.value.line == line and problem in str(info.value), str(info.value)


# ------------------------------------------------------------------ the three layouts
def _layout_text(columns: tuple[str, ...], n: int = 60, step: float = 0.01) -> str:
    rows = []
    for i in range(n):
        cells = [f"{0.6 + i * step:f}"]
        for c in columns[1:]:
            cells.append("95.9" if c.endswith("gripper") else repr(0.2 + 0.001 * i))
        rows.append(",".join(cells))
    return ",".join(columns) + "\n" + "\n".join(rows) + "\n"


@pytest.mark.parametrize("k", range(len(LAYOUTS)))
def test_each_layout_reads_with_only_its_joints_and_grippers(k):
    layout = LAYOUTS[k]
    traj = read_sdk_csv_text(_layout_text(layout.columns), "x.csv")
    assert traj.joint_names == tuple(c for c in layout.columns if c[-3:-2] == "_")
    assert set(traj.grippers) == {c.split("_")[0] for c in layout.columns if "gripper" in c}
    assert traj.positions.shape == (60, len(traj.joint_names))
    assert np.all(traj.positions[:, 0] == 0.2 + 0.001 * np.arange(60))
    for g in traj.grippers.values():
        assert np.all(g == 95.9)


def test_a_missing_arm_is_a_clear_error(tmp_path):
    path = tmp_path / "right_only.csv"
    path.write_text(_layout_text(LAYOUTS[2].columns))
    traj = read_sdk_csv(path)
    assert traj.sides == ("right",)
    with pytest.raises(KeyError, match="no left arm joints"):
        traj.arm("left")
    assert read_sdk_csv(path, arm="right").joint_names == tuple(joint_names("right"))
    with pytest.raises(TrajectoryFileError) as info:
        read_sdk_csv(path, arm="left")
    msg = str(info.value)
    assert msg.startswith(f"{path}, line 1: has no left arm: its header is layout C")
    assert "--arm right" in msg


@pytest.mark.parametrize(
    ("header", "problem"),
    [
        ("time," + ",".join(joint_names("right")), "column 'right_gripper' is missing"),
        ("t,a,b,c", "column 'time' is missing (the header has 4 columns, layout C has 9)"),
        (SDK_HEADER.replace("left_gripper,", ""), "column 'left_gripper' is missing"),
    ],
)
def test_an_unknown_layout_names_what_it_found_and_what_is_accepted(header, problem):
    n = len(header.split(","))
    text = header + "\n" + "\n".join(",".join(["0.5"] * n) for _ in range(3))
    with pytest.raises(TrajectoryFileError) as info:
        read_sdk_csv_text(text, "odd.csv")
    msg = str(info.value)
    assert info.value.line == 1 and problem in msg, msg
    assert f"found {header[:40]}" in msg.replace("'", "")
    for layout in LAYOUTS[:3]:
        assert layout.header in msg  # the hint spells out every accepted header


def test_layout_b_and_c_are_written_as_the_sdk_layout():
    for layout in LAYOUTS[1:3]:
        traj = read_sdk_csv_text(_layout_text(layout.columns))
        back = read_sdk_csv_text(sdk_csv_text(traj))
        for side in traj.sides:
            assert np.array_equal(back.arm(side).positions, traj.arm(side).positions)
        assert back.joint_names == ALL14


# ------------------------------------------------------------------ times the program cannot use
def _timed(times: np.ndarray) -> str:
    q = np.tile(POSES["neutral"]["left"], 2)
    row = (
        ",".join(repr(float(x)) for x in q[:7])
        + ",100.0,"
        + ",".join(repr(float(x)) for x in q[7:])
    )
    return SDK_HEADER + "\n" + "".join(f"{float(t)!r},{row},100.0\n" for t in times)


BAD_TIMES = {
    "spread_1e5.csv": (np.arange(51) * 1e5, 3, "the recording lasts 5e+06 s"),
    "huge_jump.csv": (np.array([0.0, 1e308]), 3, "the recording lasts 1e+308 s"),
    "nanoseconds.csv": (np.arange(51) * 1e-9, 2, "samples are 1e-09 s apart"),
    "milliseconds.csv": (np.arange(200) * 10.0, 3, "a pause of 10 s between samples"),
    "stalled.csv": (
        np.concatenate([np.arange(100) * 0.01, 4.0 + np.arange(100) * 0.01]),
        102,
        "a pause of 3.01 s between samples: 4.0 s follows 0.99 s on line 101",
    ),
}


@pytest.mark.parametrize("name", sorted(BAD_TIMES))
def test_times_that_cannot_be_used_are_refused_on_read(tmp_path, name):
    times, line, problem = BAD_TIMES[name]
    path = tmp_path / name
    path.write_text(_timed(times))
    with pytest.raises(TrajectoryFileError) as info:
        read_sdk_csv(path)
    msg = str(info.value)
    assert msg.startswith(f"{path}, line {line}: ") and problem in msg, msg
    assert info.value.hint and info.value.exit_code == ExitCode.BAD_INPUT
    assert read_sdk_csv(path, time_limits=None).n_steps == len(times)  # the values are fine


def test_recorder_time_quirks_still_read():
    # the first two rows 0.25 ms apart, a 0.64 s pause while still, 32 Hz with 40 ms steps
    t = np.concatenate([[0.705, 0.70525], 0.71 + np.arange(300) * 0.01])
    t[200:] += 0.636
    assert read_sdk_csv_text(_timed(t)).n_steps == 302
    buntyke = np.cumsum(np.where(np.arange(400) % 8 == 0, 0.04, 0.03))
    assert read_sdk_csv_text(_timed(buntyke)).n_steps == 400


def test_time_limits_are_configurable_and_the_writer_keeps_them():
    t = np.arange(20) * 2.0
    text = _timed(t)
    assert read_sdk_csv_text(text, time_limits=TimeLimits(max_gap=3.0, max_step=3.0)).n_steps == 20
    traj = read_sdk_csv_text(text, time_limits=None)
    with pytest.raises(TrajectoryFileError, match="refusing to write step 2: a pause of 2 s"):
        sdk_csv_text(traj)
    back = read_sdk_csv_text(sdk_csv_text(traj, time_limits=None), time_limits=None)
    assert back.allclose(traj)


# ------------------------------------------------------------------ real recordings
REAL = real_recordings.REAL_DIR  # ../shared/data/real-baxter, or $BAXTER_REAL_DATA
#: name -> (layout letter, sides, grippers, rows, first time, last time), from REAL/README.md
REAL_FILES = {
    "birlrobotics_open_drawer_s1_go_to_start_right.csv": ("A", 2, 2, 704, 0.599, 7.619),
    "birlrobotics_open_drawer_s3_go_back_right.csv": ("A", 2, 2, 648, 0.721, 7.181),
    "birlrobotics_open_drawer_s4_go_forward_right.csv": ("A", 2, 2, 1040, 0.628, 11.009),
    "birlrobotics_dmp_rl_reach_grasp_right.csv": ("A", 2, 2, 657, 0.705, 7.255),
    "shibatalab_calibration_motion1_left.csv": ("B", 2, 0, 2061, 0.000011, 20.719),
    "shibatalab_calibration_motion2_left.csv": ("B", 2, 0, 1755, 0.000011, 18.166),
    "buntyke_clothing_arm65_teach_both.csv": ("B", 2, 0, 400, 0.0, 12.487),
    "buntyke_clothing_arm65_play_both.csv": ("B", 2, 0, 400, 0.0, 12.490),
    "ysl208_pbd_teach_pick_right.csv": ("C", 1, 1, 853, 0.0, 4.260),
}
needs_real = pytest.mark.skipif(
    not REAL.is_dir(),
    reason=f"the real Baxter recordings are not here ({REAL} is absent; CI always has it)",
)


@needs_real
@pytest.mark.parametrize("name", sorted(REAL_FILES))
def test_real_recordings_read_in_their_layout(name):
    letter, n_sides, n_grippers, rows, first, last = REAL_FILES[name]
    path = REAL / name
    traj = read_sdk_csv(path)
    header = path.read_text().split("\n", 1)[0]
    layout = next(lay for lay in LAYOUTS if lay.header == header)
    assert layout.name == letter
    assert len(traj.sides) == n_sides and len(traj.grippers) == n_grippers
    assert traj.n_joints == 7 * n_sides and traj.n_steps == rows
    assert traj.times[0] == pytest.approx(first, abs=5e-4)
    assert traj.times[-1] == pytest.approx(last, abs=5e-4)
    with compiled():
        again = read_sdk_csv(path)
    assert again.positions.tobytes() == traj.positions.tobytes()
    assert again.times.tobytes() == traj.times.tobytes()


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.integers(0, 10**18 - 1), st.integers(0, 22)), min_size=14, max_size=14)
)
def test_long_mantissas_convert_exactly_or_fall_back_to_float(pairs):
    """Up to 18 digits before a decimal point moved left by up to 22 places: the compiled
    parser's corrected quotient (or float() where it cannot be sure) equals float()."""

    def text(m: int, k: int) -> str:
        digits = str(m).rjust(k + 1, "0")
        return f"{digits[: len(digits) - k]}.{digits[len(digits) - k :]}" if k else digits

    cells = [text(m, k) for m, k in pairs]
    row = ",".join(cells[:7]) + ",50.0," + ",".join(cells[7:]) + ",50.0"
    body = [f"{0.5 + 0.01 * i:f},{row}" for i in range(3)]
    with compiled():
        traj = read_sdk_csv_text(
            SDK_HEADER + "\n" + "\n".join(body) + "\n", limit_tolerance=float("inf")
        )
    assert traj.positions[0].tolist() == [float(c) for c in cells]
