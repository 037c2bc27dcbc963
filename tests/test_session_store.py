"""Atomic files, strict loaders, session names, session folders and the sessions listing."""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from baxter_tutor.common import files as atomic_module
from baxter_tutor.common.errors import (
    BaxterTutorError,
    ExitCode,
    SessionError,
    SessionFileError,
    SessionNotFound,
)
from baxter_tutor.session import (
    SESSIONS_ENV,
    Journal,
    SessionFolder,
    atomic_write_bytes,
    atomic_write_json,
    atomic_write_npz,
    atomic_write_text,
    clean_stale_temps,
    list_sessions,
    load_json,
    load_npz,
    save_recording,
    sessions_root,
    validate_meta,
    validate_session_name,
)

# -- atomic writes ---------------------------------------------------------------------------


def test_atomic_writes_replace_content(tmp_path: Path) -> None:
    target = tmp_path / "f.bin"
    assert atomic_write_bytes(target, b"one") == target
    atomic_write_bytes(target, bytearray(b"two"))
    assert target.read_bytes() == b"two"
    atomic_write_text(tmp_path / "t.txt", "a\r\nb é")
    assert (tmp_path / "t.txt").read_bytes() == "a\r\nb é".encode()
    atomic_write_json(tmp_path / "j.json", {"k": [1, 2], "s": "é"})
    assert json.loads((tmp_path / "j.json").read_text("utf-8")) == {"k": [1, 2], "s": "é"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.bin", "j.json", "t.txt"]


def test_atomic_json_refuses_nan_and_escapes_lone_surrogates(tmp_path: Path) -> None:
    target = tmp_path / "j.json"
    atomic_write_json(target, {"ok": 1})
    with pytest.raises(ValueError):
        atomic_write_json(target, {"bad": float("nan")})
    assert json.loads(target.read_text()) == {"ok": 1}
    atomic_write_json(target, {"odd": "x\udcff"})
    assert load_json(target) == {"odd": "x\udcff"}
    assert os.listdir(tmp_path) == ["j.json"]


def test_failed_write_keeps_previous_version_and_removes_temp(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "f.bin"
    atomic_write_bytes(target, b"previous")

    def broken_fsync(fd: int) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic_module.os, "fsync", broken_fsync)
    with pytest.raises(SessionError) as info:
        atomic_write_bytes(target, b"new" * 1000)
    assert "No space left on device" in info.value.message
    assert "the disk is full" in info.value.message
    assert info.value.exit_code == ExitCode.NO_SPACE  # not "bad input"
    assert "previous version of the file is intact" in (info.value.hint or "")
    assert target.read_bytes() == b"previous"
    assert os.listdir(tmp_path) == ["f.bin"]


def test_interrupted_write_keeps_previous_version(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "f.bin"
    atomic_write_bytes(target, b"previous")

    def interrupted(src: object, dst: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(atomic_module.os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        atomic_write_bytes(target, b"new")
    assert target.read_bytes() == b"previous"
    assert os.listdir(tmp_path) == ["f.bin"]


def test_write_into_missing_folder_is_a_session_error(tmp_path: Path) -> None:
    with pytest.raises(SessionError, match="cannot write"):
        atomic_write_bytes(tmp_path / "nope" / "f.bin", b"x")


KILLED_WRITER = r"""
import sys
from baxter_tutor.session import atomic_write_bytes
target, first = sys.argv[1], int(sys.argv[2])
size = 50 * 1024 * 1024
i = first
while True:
    payload = b"%08d\n" % i + bytes([i % 251]) * size
    print("begin", i, flush=True)
    atomic_write_bytes(target, payload)
    print("done", i, flush=True)
    i += 1
"""
BIG = 50 * 1024 * 1024


def check_version(target: Path) -> int:
    """The target must be one complete version: header + 50 MB of its byte."""
    data = target.read_bytes()
    assert len(data) == 9 + BIG, f"partial file: {len(data)} bytes"
    version = int(data[:8])
    body = np.frombuffer(data, dtype=np.uint8, offset=9)
    assert (body == version % 251).all(), "mixed content"
    return version


def test_sigkill_during_large_writes_never_leaves_a_partial_file(tmp_path: Path) -> None:
    rng = random.Random(20250101)
    target = tmp_path / "recording.bin"
    completed: list[int] = []
    begun: set[int] = set()
    seen = -1
    killed_mid_write = 0
    for kill in range(10):
        proc = subprocess.Popen(
            [sys.executable, "-c", KILLED_WRITER, str(target), str(kill * 1000)],
            stdout=subprocess.PIPE,
            text=True,
        )
        assert proc.stdout is not None
        lines: list[str] = []
        # let the writer begin its first or second write ...
        wanted = rng.choice([1, 1, 2])
        while sum(line.startswith("begin") for line in lines) < wanted:
            lines.append(proc.stdout.readline())
        # ... and kill it at a random moment inside it (one 50 MB write + fsync: ~0.1 s here)
        time.sleep(rng.uniform(0.0, 0.12))
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        lines += proc.stdout.read().splitlines()
        words = [line.split() for line in lines]
        begun |= {int(n) for w, n in words if w == "begin"}
        completed += [int(n) for w, n in words if w == "done"]
        temps = [p for p in tmp_path.iterdir() if p.name.startswith(".recording.bin.tmp-")]
        killed_mid_write += bool(temps)
        if not completed and not target.exists():
            continue  # absent before the first complete write: allowed
        version = check_version(target)
        # it is the last completed version, or the one whose rename landed just before the kill
        assert version in completed or version in begun
        assert version >= max(completed, default=-1) and version >= seen
        seen = version
        # the dead writer's temp file is cleaned up and the target is untouched by that
        removed = clean_stale_temps(tmp_path)
        assert sorted(removed) == sorted(temps)
        assert check_version(target) == version
    assert [p.name for p in tmp_path.iterdir()] in ([], ["recording.bin"])
    print(f"kills: 10, landed inside a write: {killed_mid_write}, partial files: 0")
    assert killed_mid_write >= 3, killed_mid_write  # the kills really landed inside writes


def test_clean_stale_temps_keeps_live_writers_and_other_files(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    dead = tmp_path / "sub" / ".x.csv.tmp-999999999-0a1b2c3d"
    live = tmp_path / f".x.csv.tmp-{os.getpid()}-0a1b2c3d"
    other = tmp_path / ".hidden-note"
    for p in (dead, live, other):
        p.write_bytes(b"t")
    assert clean_stale_temps(tmp_path) == [dead]
    assert live.exists() and other.exists()
    assert clean_stale_temps(tmp_path / "missing") == []


# -- strict loaders --------------------------------------------------------------------------


def test_npz_round_trip(tmp_path: Path) -> None:
    target = tmp_path / "a.npz"
    q = np.arange(12, dtype=float).reshape(4, 3)
    atomic_write_npz(target, q=q, t=np.array([0.0, 0.01]))
    loaded = load_npz(target)
    assert set(loaded) == {"q", "t"}
    np.testing.assert_array_equal(loaded["q"], q)


def test_npz_object_arrays_are_refused_both_ways(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="object dtype"):
        atomic_write_npz(tmp_path / "w.npz", a=np.array([1, None], dtype=object))
    assert not (tmp_path / "w.npz").exists()
    evil = tmp_path / "evil.npz"
    np.savez(evil, a=np.array([{"x": 1}, None], dtype=object))  # a foreign, pickling file
    with pytest.raises(SessionFileError) as info:
        load_npz(evil)
    assert info.value.path == str(evil)
    assert "pickle" in info.value.problem and "refused" in info.value.problem


@pytest.mark.parametrize(
    "content", [b"", b"PK\x03\x04 truncated", b"\x93NUMPY garbage", b"plain text"]
)
def test_npz_garbage_is_a_session_file_error(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / "bad.npz"
    path.write_bytes(content)
    with pytest.raises(SessionFileError):
        load_npz(path)


def test_npz_single_array_file_and_missing_file(tmp_path: Path) -> None:
    np.save(tmp_path / "one.npy", np.zeros(3))
    with pytest.raises(SessionFileError, match="single .npy"):
        load_npz(tmp_path / "one.npy")
    with pytest.raises(SessionFileError, match="missing"):
        load_npz(tmp_path / "none.npz")


def test_truncated_npz_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "a.npz"
    atomic_write_npz(path, q=np.zeros((100, 7)))
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(SessionFileError):
        load_npz(path)


@pytest.mark.parametrize(
    "content, problem, line",
    [
        (b'{"a": 1,\n "b": }', "not valid JSON", 2),
        (b"\xff\xfe{}", "not UTF-8", 1),
        (b'{"a": NaN}', "not valid JSON", None),
        (b"[" * 100000, "not valid JSON", None),
    ],
)
def test_load_json_errors(tmp_path: Path, content: bytes, problem: str, line: int | None) -> None:
    path = tmp_path / "x.json"
    path.write_bytes(content)
    with pytest.raises(SessionFileError) as info:
        load_json(path)
    assert problem in info.value.problem
    if line is not None:
        assert info.value.line == line


def test_load_json_size_limit_and_missing(tmp_path: Path) -> None:
    path = tmp_path / "x.json"
    path.write_text("[" + "1," * 100 + "1]")
    with pytest.raises(SessionFileError, match="larger than"):
        load_json(path, max_bytes=50)
    with pytest.raises(SessionFileError, match="missing"):
        load_json(tmp_path / "none.json")
    with pytest.raises(SessionFileError, match="directory"):
        load_json(tmp_path)


# -- names -----------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["a", "expert-01", "P3_novice.2", "0", "A" * 64, "x.y-z_w"])
def test_plain_names_are_accepted(name: str) -> None:
    assert validate_session_name(name) == name


@pytest.mark.parametrize(
    "name, reason",
    [
        ("", "empty"),
        ("../x", "path separator"),
        ("..", "'..'"),
        ("a..b", "'..'"),
        ("/abs", "absolute"),
        ("/etc/passwd", "absolute"),
        ("C:\\x", "absolute"),
        ("a/b", "path separator"),
        ("a\\b", "path separator"),
        (".hidden", "starts with '.'"),
        ("-x", "starts with '-'"),
        ("a" * 65, "65 characters"),
        ("x" * 5000, "5000 characters"),
        ("café", "'é'"),
        ("exp\u0435rt", "'\u0435'"),  # Cyrillic e that looks Latin
        ("a b", "' '"),
        ("a\x00b", "'\\x00'"),
        ("name\n", "'\\n'"),
        ("x\u202ey", "'\\u202e'"),  # right-to-left override
        ("ａｂｃ", "'ａ'"),  # fullwidth letters
        ("CON", "reserved"),
        ("nul.txt", "reserved"),
        ("com1", "reserved"),
    ],
)
def test_bad_names_are_refused_with_a_reason(name: str, reason: str) -> None:
    with pytest.raises(SessionError) as info:
        validate_session_name(name)
    assert reason in info.value.message
    assert "letters, digits" in (info.value.hint or "")
    assert len(info.value.message) < 200  # a very long name is not echoed in full


def test_non_string_name_is_refused() -> None:
    with pytest.raises(SessionError, match="must be text"):
        validate_session_name(None)  # type: ignore[arg-type]


def test_sessions_root_order(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.delenv(SESSIONS_ENV, raising=False)
    assert sessions_root() == Path("sessions")
    monkeypatch.setenv(SESSIONS_ENV, "")
    assert sessions_root() == Path("sessions")
    monkeypatch.setenv(SESSIONS_ENV, str(tmp_path / "env"))
    assert sessions_root() == tmp_path / "env"
    assert sessions_root(tmp_path / "flag") == tmp_path / "flag"
    monkeypatch.setenv("HOME", str(tmp_path))
    assert sessions_root("~/s") == tmp_path / "s"


# -- the session folder ----------------------------------------------------------------------


def make(root: Path, name: str = "s1", kind: str = "expert", **meta: object) -> SessionFolder:
    return SessionFolder(root, name).create(kind, {"task": "Hello, please", **meta})


def test_create_lays_out_the_folder(tmp_path: Path) -> None:
    root = tmp_path / "sessions"
    folder = SessionFolder(root, "s1").create(
        "expert",
        {"task": "Hello, please", "parts": ["Hello", "Please"]},
        files={"demos/demo_0001.csv": "time,left_s0\n", "learned.csv": b"time\n"},
    )
    assert folder.path == root / "s1"
    assert sorted(p.name for p in folder.path.iterdir()) == [
        "demos",
        "journal.jsonl",
        "learned.csv",
        "meta.json",
        "recordings",
    ]
    assert folder.journal_path.read_bytes() == b""
    assert (folder.demos_dir / "demo_0001.csv").read_text() == "time,left_s0\n"
    meta = folder.read_meta()
    assert meta["schema_version"] == 1 and meta["kind"] == "expert"
    assert meta["state"] == "created" and meta["task"] == "Hello, please"
    assert meta["parts"] == ["Hello", "Please"]
    assert meta["created"] == meta["updated"]
    assert [p.name for p in root.iterdir()] == ["s1"]  # no temp folder left
    paths = (folder.hierarchy_path, folder.semantic_path, folder.segments_path, folder.lock_path)
    assert [p.name for p in paths] == ["hierarchy.json", "semantic.csv", "segments.json", "lock"]


def test_create_refuses_an_existing_session(tmp_path: Path) -> None:
    make(tmp_path)
    before = (tmp_path / "s1" / "meta.json").read_bytes()
    with pytest.raises(SessionError) as info:
        make(tmp_path)
    assert "already exists" in info.value.message
    assert "baxter-tutor resume s1" in (info.value.hint or "")
    assert (tmp_path / "s1" / "meta.json").read_bytes() == before
    (tmp_path / "file").write_text("x")
    with pytest.raises(SessionError, match="already exists"):
        make(tmp_path, "file")


@pytest.mark.parametrize(
    "kind, meta, files",
    [
        ("teacher", {}, None),
        ("expert", {"schema_version": 2}, None),
        ("expert", {"created": "x"}, None),
        ("expert", {}, {"../escape.csv": "x"}),
        ("expert", {}, {"/abs.csv": "x"}),
        ("expert", {}, {"journal.jsonl": "x"}),
    ],
)
def test_create_refuses_bad_arguments_and_writes_nothing(tmp_path, kind, meta, files) -> None:
    with pytest.raises(ValueError):
        SessionFolder(tmp_path, "s1").create(kind, meta, files=files)
    assert list(tmp_path.iterdir()) == []


def test_create_cleans_half_built_folders_of_killed_creators(tmp_path: Path) -> None:
    stale = tmp_path / ".s0.tmp-999999999-0a1b2c3d"
    stale.mkdir()
    (stale / "meta.json").write_text("{}")
    make(tmp_path)
    assert not stale.exists()
    assert [i.name for i in list_sessions(tmp_path)] == ["s1"]


def test_open_unknown_session_lists_the_known_ones(tmp_path: Path) -> None:
    make(tmp_path, "alpha")
    make(tmp_path, "beta")
    with pytest.raises(SessionNotFound) as info:
        SessionFolder(tmp_path, "gamma").open()
    assert info.value.exit_code == ExitCode.NOT_FOUND
    assert "no session named 'gamma'" in info.value.message
    assert "alpha, beta" in (info.value.hint or "")
    with pytest.raises(SessionNotFound) as info:
        SessionFolder(tmp_path / "empty", "gamma").open()
    assert "no saved sessions" in (info.value.hint or "")


def test_open_cleans_stale_temps(tmp_path: Path) -> None:
    folder = make(tmp_path)
    stale = folder.recordings_dir / ".rec_0001.csv.tmp-999999999-0a1b2c3d"
    stale.write_text("partial")
    assert SessionFolder(tmp_path, "s1").open().removed_temps == [stale]
    assert not stale.exists()


def test_update_meta_is_atomic_and_guarded(tmp_path: Path) -> None:
    folder = make(tmp_path)
    created = folder.read_meta()["created"]
    meta = folder.update_meta(state="asking", current_index=3)
    assert meta["state"] == "asking" and meta["current_index"] == 3
    assert meta["created"] == created and meta["updated"] >= created
    assert folder.read_meta() == meta
    with pytest.raises(ValueError):
        folder.update_meta(kind="novice")
    with pytest.raises(SessionFileError):
        folder.update_meta(state="")  # validated before writing
    assert folder.read_meta() == meta
    assert sorted(p.name for p in folder.path.iterdir() if p.name.startswith(".")) == []


GOOD_META = {
    "schema_version": 1,
    "kind": "expert",
    "created": "2025-01-01T00:00:00.000Z",
    "updated": "2025-01-01T00:00:00.000Z",
    "state": "created",
}


@pytest.mark.parametrize(
    "change, problem",
    [
        ({"schema_version": 2}, "newer than this program"),
        ({"schema_version": 0}, "unknown schema version 0"),
        ({"schema_version": "1"}, "not a whole number"),
        ({"schema_version": True}, "not a whole number"),
        ({"schema_version": None}, "not a whole number"),
        ({"kind": "teacher"}, "kind 'teacher'"),
        ({"created": "yesterday"}, "'created'"),
        ({"updated": 5}, "'updated'"),
        ({"state": ""}, "'state'"),
        ({"state": ["x"]}, "'state'"),
        ({"task": 3}, "'task'"),
    ],
)
def test_hand_edited_meta_is_refused_naming_the_file(tmp_path: Path, change, problem) -> None:
    folder = make(tmp_path)
    folder.meta_path.write_text(json.dumps({**GOOD_META, **change}))
    with pytest.raises(SessionFileError) as info:
        folder.open()
    assert info.value.path == str(folder.meta_path)
    assert problem in info.value.problem


def test_meta_missing_key_and_not_object(tmp_path: Path) -> None:
    folder = make(tmp_path)
    folder.meta_path.write_text(json.dumps({k: v for k, v in GOOD_META.items() if k != "kind"}))
    with pytest.raises(SessionFileError, match="kind None"):
        folder.read_meta()
    folder.meta_path.write_text("[]")
    with pytest.raises(SessionFileError, match="expected an object"):
        folder.read_meta()
    folder.meta_path.unlink()
    with pytest.raises(SessionFileError, match="missing"):
        folder.open()


def test_list_sessions_reports_problems_instead_of_raising(tmp_path: Path) -> None:
    assert list_sessions(tmp_path / "none") == []
    make(tmp_path, "good", task="Hello, please")
    make(tmp_path, "novice1", kind="novice")
    bad = make(tmp_path, "corrupt")
    bad.meta_path.write_bytes(b'{"schema_version": 1,\n "kind": ')
    newer = make(tmp_path, "newer")
    newer.meta_path.write_text(json.dumps({**GOOD_META, "schema_version": 9}))
    (tmp_path / "empty").mkdir()
    (tmp_path / "bad name").mkdir()
    (tmp_path / ".tmp-hidden").mkdir()
    (tmp_path / "README.md").write_text("not a session")
    infos = {i.name: i for i in list_sessions(tmp_path)}
    assert sorted(infos) == ["bad name", "corrupt", "empty", "good", "newer", "novice1"]
    good = infos["good"]
    assert (good.kind, good.state, good.task, good.problem) == (
        "expert",
        "created",
        "Hello, please",
        None,
    )
    assert good.updated and good.in_use is None
    assert infos["novice1"].kind == "novice"
    assert infos["corrupt"].problem.startswith("meta.json, line 2: is not valid JSON")
    assert "schema version 9" in infos["newer"].problem
    assert "missing" in infos["empty"].problem
    assert "not allowed" in infos["bad name"].problem
    assert infos["corrupt"].kind is None


def test_list_sessions_shows_a_session_in_use(tmp_path: Path) -> None:
    folder = make(tmp_path)
    with folder.lock() as lock:
        (info,) = list_sessions(tmp_path)
        assert info.in_use == lock.info
    assert list_sessions(tmp_path)[0].in_use is None


def test_sessions_root_that_is_a_file_is_an_error(tmp_path: Path) -> None:
    (tmp_path / "f").write_text("x")
    with pytest.raises(SessionError, match="not a folder"):
        list_sessions(tmp_path / "f")


def test_recordings_are_numbered_and_written_before_the_journal(tmp_path: Path) -> None:
    folder = make(tmp_path)
    journal = folder.journal({"answer", "demonstration"})
    first = save_recording(folder, "time,left_s0\n0.0,0.1\n")
    assert first == "recordings/rec_0001.csv"
    journal.append({"type": "demonstration", "file": first, "question_id": "q1"})
    # killed between writing the CSV and journalling it: an orphan file, nothing else
    orphan = folder.save_recording("time,left_s0\n0.0,0.2\n")
    assert orphan == "recordings/rec_0002.csv"
    reopened = SessionFolder(tmp_path, "s1").open()
    records = Journal.read(reopened.journal_path).records
    referenced = {r["file"] for r in records if r["type"] == "demonstration"}
    assert referenced == {first}  # the orphan is not part of the session's history
    assert reopened.file(first).read_text() == "time,left_s0\n0.0,0.1\n"
    # the next recording never overwrites the orphan
    assert reopened.save_recording("x") == "recordings/rec_0003.csv"
    assert (reopened.recordings_dir / "rec_0002.csv").read_text().endswith("0.2\n")
    assert folder.save_demo("d") == "demos/demo_0001.csv"


@pytest.mark.parametrize("rel", ["../s2/meta.json", "/etc/passwd", "a/../../x", "", ".", "a\\b"])
def test_file_refuses_names_leading_outside(tmp_path: Path, rel: str) -> None:
    folder = make(tmp_path)
    journal = folder.journal_path
    with pytest.raises(SessionFileError) as info:
        folder.file(rel, source=journal, line=7)
    assert info.value.path == str(journal) and info.value.line == 7


def test_file_refuses_symlinks_leading_outside(tmp_path: Path) -> None:
    folder = make(tmp_path)
    outside = tmp_path / "outside"
    outside.mkdir()
    (folder.recordings_dir / "link").symlink_to(outside)
    with pytest.raises(SessionFileError, match="leads outside"):
        folder.file("recordings/link/rec.csv")
    assert folder.file("recordings/rec_0001.csv") == folder.recordings_dir / "rec_0001.csv"


def test_folder_write_helpers(tmp_path: Path) -> None:
    folder = make(tmp_path)
    folder.write_json("hierarchy.json", {"schema_version": 1})
    folder.write_text("semantic.csv", "time\n")
    folder.write_bytes("segments.json", b"[]")
    assert load_json(folder.hierarchy_path) == {"schema_version": 1}
    assert folder.semantic_path.read_text() == "time\n"
    with pytest.raises(SessionFileError):
        folder.write_text("../other.csv", "x")
    assert not (tmp_path / "other.csv").exists()


def test_session_folder_validates_its_name(tmp_path: Path) -> None:
    with pytest.raises(SessionError):
        SessionFolder(tmp_path, "../x")
    assert not (tmp_path.parent / "x").exists()


# -- fuzz ------------------------------------------------------------------------------------


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=300))
def test_fuzz_meta_loader_on_arbitrary_bytes(data: bytes) -> None:
    with tempfile.TemporaryDirectory() as d:
        folder = SessionFolder(d, "s")
        folder.path.mkdir()
        folder.meta_path.write_bytes(data)
        try:
            folder.open()
        except BaxterTutorError as err:
            assert isinstance(err, SessionFileError)
        infos = list_sessions(d)
        assert [i.name for i in infos] == ["s"]


_json = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(max_size=8),
    lambda kids: (
        st.lists(kids, max_size=3) | st.dictionaries(st.text(max_size=8), kids, max_size=3)
    ),
    max_leaves=10,
)


@settings(max_examples=200, deadline=None)
@given(st.dictionaries(st.sampled_from(sorted(GOOD_META) + ["task", "x"]), _json, max_size=7))
def test_fuzz_meta_shapes(changes: dict) -> None:
    doc = {**GOOD_META, **changes}
    try:
        out = validate_meta(doc, "meta.json")
    except SessionFileError:
        return
    assert out["schema_version"] == 1 and out["kind"] in ("expert", "novice")


# ------------------------------------------------------------------ issue 15: the safe opener
def test_safe_opener_reads_regular_files_only_within_a_size(tmp_path: Path) -> None:
    from baxter_tutor.common.errors import InputFileError
    from baxter_tutor.common.files import read_user_file

    good = tmp_path / "a.csv"
    good.write_bytes(b"x" * 100)
    assert read_user_file(good, InputFileError, what="a CSV file") == b"x" * 100
    with pytest.raises(InputFileError, match=r"is 100 bytes, larger than the 99 bytes accepted"):
        read_user_file(good, InputFileError, what="a CSV file", max_bytes=99)
    fifo = tmp_path / "fifo.csv"
    os.mkfifo(fifo)  # no writer: a blocking open would hang here
    with pytest.raises(InputFileError, match=r"is a FIFO \(named pipe\), not a CSV file"):
        read_user_file(fifo, InputFileError, what="a CSV file")
    with pytest.raises(InputFileError, match="is a character device"):
        read_user_file("/dev/zero", InputFileError, what="a CSV file")
    link = tmp_path / "link.csv"
    link.symlink_to(good)
    assert read_user_file(link, InputFileError, what="a CSV file") == b"x" * 100
    with pytest.raises(InputFileError, match="is a symbolic link"):
        read_user_file(link, InputFileError, what="a CSV file", follow_symlinks=False)
    with pytest.raises(InputFileError, match="no such file") as info:
        read_user_file(tmp_path / "nope", InputFileError, what="a CSV file")
    assert info.value.exit_code == ExitCode.NOT_FOUND


def test_outputs_never_replace_inputs_session_files_or_read_only_files(tmp_path: Path) -> None:
    from baxter_tutor.common.errors import InputFileError
    from baxter_tutor.common.files import prepare_output

    root = tmp_path / "sessions"
    folder = SessionFolder(root, "s").create("expert")
    inp = tmp_path / "in.csv"
    inp.write_text("x")
    with pytest.raises(InputFileError, match="is also an input of this command"):
        prepare_output(inp, inputs=[inp], force=True)
    with pytest.raises(InputFileError, match="is also an input"):  # through a link, too
        (tmp_path / "alias.csv").symlink_to(inp)
        prepare_output(tmp_path / "alias.csv", inputs=[inp], force=True)
    with pytest.raises(InputFileError, match="is inside the session folder"):
        prepare_output(folder.journal_path, protected=[root], force=True)
    with pytest.raises(InputFileError, match="is inside the session folder"):
        prepare_output(folder.path / "new.json", protected=[root], force=True)
    # beside the sessions (not in a session) is fine
    assert prepare_output(root / "README.md", protected=[root]).path == root / "README.md"
    ro = tmp_path / "ro.json"
    ro.write_text("{}")
    ro.chmod(0o444)
    with pytest.raises(InputFileError, match="is read-only"):
        prepare_output(ro, force=True)
    out = tmp_path / "out.json"
    out.write_text("old")
    with pytest.raises(InputFileError, match="exists already") as info:
        prepare_output(out)
    assert "--force" in (info.value.hint or "")
    stale = tmp_path / ".out.json.tmp-999999999-0123abcd"
    stale.write_text("half")
    target = prepare_output(out, force=True)
    assert target.replaces and "--force" in target.note and not stale.exists()
    with pytest.raises(InputFileError, match="the folder .* does not exist"):
        prepare_output(tmp_path / "nodir" / "x.png")
    with pytest.raises(InputFileError, match="is a folder"):
        prepare_output(tmp_path)
    fifo = tmp_path / "f"
    os.mkfifo(fifo)
    with pytest.raises(InputFileError, match="is a FIFO"):
        prepare_output(fifo, force=True)


@pytest.mark.parametrize("what", ["file link", "folder link", "fifo", "session link"])
def test_a_session_folder_holding_a_link_or_a_fifo_is_refused(tmp_path: Path, what: str) -> None:
    root = tmp_path / "sessions"
    folder = SessionFolder(root, "s").create("expert")
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "segment_000.csv").write_text("kept")
    if what == "file link":
        (outside / "journal.jsonl").write_bytes(folder.journal_path.read_bytes())
        folder.journal_path.unlink()
        folder.journal_path.symlink_to(outside / "journal.jsonl")
        where = "journal.jsonl: is a symbolic link"
    elif what == "folder link":
        (folder.path / "motions").symlink_to(outside, target_is_directory=True)
        where = "motions: is a symbolic link"
    elif what == "fifo":
        os.mkfifo(folder.path / "semantic.csv")
        where = "semantic.csv: is not a regular file"
    else:
        shutil_move = __import__("shutil").move
        shutil_move(folder.path, outside / "s")
        folder.path.symlink_to(outside / "s", target_is_directory=True)
        where = "s: is a symbolic link"
    with pytest.raises(SessionFileError, match=where):
        SessionFolder(root, "s").open()
    assert (outside / "segment_000.csv").read_text() == "kept"
    if what == "session link":  # listed with its problem, nothing read through it
        [info] = list_sessions(root)
        assert info.kind is None and "is a symbolic link" in (info.problem or "")


def test_journal_is_never_written_or_read_through_a_link(tmp_path: Path) -> None:
    target = tmp_path / "elsewhere.jsonl"
    target.write_bytes(b"precious\n")
    link = tmp_path / "journal.jsonl"
    link.symlink_to(target)
    with pytest.raises(SessionFileError, match="symbolic link"):
        Journal.read(link)
    with pytest.raises(BaxterTutorError):
        Journal(link).append({"type": "answer", "text": "yes"})
    assert target.read_bytes() == b"precious\n"


def test_a_journal_with_a_byte_order_mark_reads_with_a_note(tmp_path: Path) -> None:
    path = tmp_path / "journal.jsonl"
    j = Journal(path)
    j.append({"type": "answer", "text": "yes"})
    path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes())
    result = Journal.read(path)
    assert [r["text"] for r in result.records] == ["yes"] and not result.torn_tail
    assert result.problems == [
        "line 1: starts with a UTF-8 byte-order mark (the file was saved by an editor); ignored"
    ]
    Journal(path).append({"type": "answer", "text": "wave"})  # appends after it
    assert [r["seq"] for r in Journal.read(path).records] == [1, 2]


def test_update_meta_without_a_change_rewrites_nothing(tmp_path: Path) -> None:
    folder = SessionFolder(tmp_path, "s").create("novice", {"state": "finished"})
    before = folder.meta_path.read_bytes()
    stat0 = folder.meta_path.stat()
    folder.update_meta(state="finished")
    assert folder.meta_path.read_bytes() == before
    assert folder.meta_path.stat().st_ino == stat0.st_ino  # not even replaced
    doc = folder.update_meta(state="asking")
    assert doc["state"] == "asking" and folder.meta_path.read_bytes() != before


def test_an_existing_session_names_the_command_of_its_kind(tmp_path: Path) -> None:
    SessionFolder(tmp_path, "novice-P02").create("novice", {"phase": "day1", "participant": "P02"})
    SessionFolder(tmp_path, "r").create("novice", {"phase": "retention", "participant": "P02"})
    SessionFolder(tmp_path, "e").create("expert")
    for name, command in [
        ("novice-P02", "baxter-tutor novice --session novice-P02"),
        ("r", "baxter-tutor novice --retention P02"),
        ("e", "baxter-tutor resume e"),
    ]:
        with pytest.raises(SessionError) as info:
            SessionFolder(tmp_path, name).create("novice")
        assert f"`{command}`" in (info.value.hint or "")


# ------------------------------------------------------------------ issue 15: replay never bricks
@pytest.fixture(scope="module")
def small_demos() -> list:
    from baxter_tutor.learning.synthetic import random_script, simulate

    rng = np.random.default_rng(3)
    script = random_script(rng, 5)
    return [simulate(script, seed=s)[0] for s in range(4)]


def _to_demonstration(session) -> None:
    while session.pending.awaiting != "demonstration":
        session.feed_answer("no" if session.pending.awaiting == "judgement" else "wave")


def test_a_recording_the_session_cannot_replay_is_never_journalled(
    tmp_path: Path, small_demos: list
) -> None:
    from baxter_tutor.dialogue import DialogueError
    from baxter_tutor.robot.trajectory import Trajectory
    from baxter_tutor.session.expert import ExpertSession

    with ExpertSession.create("s", small_demos, root=tmp_path) as s:
        _to_demonstration(s)
        n = s.n_inputs
        good = s.dialogue.learned_trajectory.slice(0.0, 1.0)
        spread = Trajectory(
            np.arange(good.n_steps) * 1e5, good.positions, good.joint_names, good.grippers
        )
        with pytest.raises(DialogueError, match=r"the demonstration lasts .* longer than"):
            s.feed_demonstration(spread)
        assert s.n_inputs == n and len(Journal.read(s.folder.journal_path).records) == n
        assert not list(s.folder.recordings_dir.iterdir())


def test_a_journalled_recording_that_cannot_be_replayed_is_skipped_not_fatal(
    tmp_path: Path, small_demos: list
) -> None:
    """A recording journalled by an older version that this one cannot replay: the session
    opens, says so, skips it with the answers given about it and asks for it again; a new
    demonstration then continues it, and the next open replays the same way."""
    from baxter_tutor.session.expert import ExpertSession

    with ExpertSession.create("s", small_demos, root=tmp_path) as s:
        _to_demonstration(s)
        asked = s.pending.question_id
        piece = s.dialogue.learned_trajectory.slice(0.0, 1.0)
        s.feed_demonstration(piece)
        s.feed_answer("circle")
        rec = s.folder.path / Journal.read(s.folder.journal_path).records[-2]["file"]
    rec.write_text("time,left_s0\n0.0,nan\n")  # no reader takes it any more
    with ExpertSession.open("s", root=tmp_path) as s:
        [warning] = [w for w in s.warnings if "cannot replay" in w]
        assert "skipped, with the 1 input given about it" in warning
        assert s.pending.question_id == asked
        s.feed_demonstration(piece)
        label_q = s.pending.question_id
    with ExpertSession.open("s", root=tmp_path) as s:
        assert s.pending.question_id == label_q  # the new demonstration was replayed


# ------------------------------------------------------------------ the one novice opener
@pytest.mark.parametrize(
    ("pid", "problem"),
    [
        ("", "the participant id is empty"),
        ("   ", "the participant id is empty"),
        ("P\x1b[2J\nX", r"holds control characters \(\\x1b, \\x0a\)"),
        ("P\u202e01", r"holds control characters \(\\u202e\)"),
        ("P" * 41, "41 characters long"),
    ],
)
def test_participant_ids_are_checked_in_one_place(pid: str, problem: str) -> None:
    from baxter_tutor.session.opener import plan_novice, validate_participant

    with pytest.raises(SessionError, match=problem):
        validate_participant(pid)
    with pytest.raises(SessionError, match=problem):
        plan_novice(participant=pid, expert="e", condition="semantic")


def test_novice_names_and_plans(tmp_path: Path) -> None:
    from baxter_tutor.session.opener import NovicePlan, novice_session_name, plan_novice

    assert novice_session_name(" P01 ") == "novice-P01"  # the app's field and the CLI agree
    with pytest.raises(SessionError, match="does not make a plain session name"):
        novice_session_name("P 01")
    with pytest.raises(SessionError, match="--from cannot be given with --retention"):
        plan_novice(retention="P01", expert="e", root=tmp_path)
    with pytest.raises(SessionError, match="--min-gap-days nan is not a number of days"):
        plan_novice(retention="P01", min_gap=float("nan"), root=tmp_path)
    with pytest.raises(SessionError, match="needs --from, --condition"):
        plan_novice(participant="P01", root=tmp_path)
    assert plan_novice(retention=" P01", root=tmp_path) == NovicePlan(
        "retention", None, participant="P01"
    )
    plan = plan_novice(participant="P01", expert="e", condition="control", root=tmp_path)
    assert (plan.action, plan.name) == ("create", "novice-P01")
    assert plan.start() == ("novice", "novice-P01")
    SessionFolder(tmp_path, "novice-P01").create(
        "novice", {"phase": "day1", "participant": "P01", "condition": "control"}
    )
    plan = plan_novice(participant="P01", root=tmp_path)
    assert (plan.action, plan.start()) == ("resume", ("resume", "novice-P01"))
    with pytest.raises(SessionError, match="already has a day-1 session: novice-P01"):
        plan_novice(participant="P01", expert="e", condition="control", name="other", root=tmp_path)
