"""The session journal: numbering, durability under kills, the torn-tail rule, corruption."""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import tempfile
from pathlib import Path
from unittest import mock

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from baxter_tutor.common.errors import BaxterTutorError, SessionFileError
from baxter_tutor.session import Journal

TYPES = {"answer", "demonstration"}


def fixed_clock() -> str:
    return "2025-01-01T00:00:00.000Z"


def write_three(path: Path) -> list[dict]:
    j = Journal(path, types=TYPES, clock=fixed_clock)
    return [
        j.append({"type": "answer", "text": "yes", "question_id": "q1"}),
        j.append({"type": "answer", "text": "wave", "question_id": "q2"}),
        j.append({"type": "demonstration", "file": "recordings/rec_0001.csv"}),
    ]


def test_append_numbers_from_one_and_reads_back(tmp_path: Path) -> None:
    path = tmp_path / "journal.jsonl"
    written = write_three(path)
    assert [r["seq"] for r in written] == [1, 2, 3]
    assert written[0] == {
        "seq": 1,
        "type": "answer",
        "text": "yes",
        "question_id": "q1",
        "time": "2025-01-01T00:00:00.000Z",
    }
    result = Journal.read(path, types=TYPES)
    assert result.records == written
    assert not result.torn_tail and result.problems == []
    assert result.valid_bytes == path.stat().st_size
    assert path.read_bytes().count(b"\n") == 3


def test_a_new_journal_object_continues_the_numbering(tmp_path: Path) -> None:
    path = tmp_path / "journal.jsonl"
    write_three(path)
    again = Journal(path, types=TYPES)
    assert again.next_seq == 4
    rec = again.append({"type": "answer", "text": "no"})
    assert rec["seq"] == 4
    assert Journal.read(path).last_seq == 4


def test_default_clock_is_iso_utc(tmp_path: Path) -> None:
    rec = Journal(tmp_path / "j.jsonl").append({"type": "x"})
    assert rec["time"].endswith("Z") and "T" in rec["time"]


def test_missing_journal_is_empty(tmp_path: Path) -> None:
    result = Journal.read(tmp_path / "nope.jsonl")
    assert result.records == [] and not result.torn_tail and result.last_seq == 0


def test_non_ascii_and_undecodable_text_round_trip(tmp_path: Path) -> None:
    path = tmp_path / "j.jsonl"
    odd = "Grüß dich \u2028 line\nbreak \udcff"  # lone surrogate, as surrogateescape gives
    Journal(path).append({"type": "answer", "text": odd})
    assert path.read_bytes().isascii()
    assert Journal.read(path).records[0]["text"] == odd


@pytest.mark.parametrize(
    "record, error",
    [
        ({"type": "nonsense"}, ValueError),
        ({"text": "no type"}, ValueError),
        ({"type": "answer", "seq": 9}, ValueError),
        ({"type": "answer", "time": "now"}, ValueError),
        ({"type": "answer", "value": float("nan")}, ValueError),
        ({"type": "answer", "value": object()}, TypeError),
        (["type", "answer"], TypeError),
    ],
)
def test_bad_records_are_refused_before_writing(tmp_path: Path, record, error) -> None:
    path = tmp_path / "j.jsonl"
    j = Journal(path, types=TYPES)
    with pytest.raises(error):
        j.append(record)
    assert not path.exists() or path.read_bytes() == b""
    assert j.append({"type": "answer"})["seq"] == 1


# -- the torn-tail rule ----------------------------------------------------------------------


@pytest.mark.parametrize(
    "tail",
    [
        b'{"seq": 4, "type": "answer", "te',  # cut mid-record, no newline
        b'{"seq": 4, "type": "answer", "text": "x", "time": "2025-01-01T00:00:00Z"}',  # no \n
        b"\x00\x00\x00\x00\x00\x00",  # power loss: the file grew but the data never came
        b'{"seq": 4, "ty\n',  # garbage last line with a newline
        b"\n",  # a blank last line
    ],
)
def test_torn_tail_is_reported_ignored_and_repaired(tmp_path: Path, tail: bytes) -> None:
    path = tmp_path / "journal.jsonl"
    good = write_three(path)
    good_bytes = path.read_bytes()
    with open(path, "ab") as fh:
        fh.write(tail)

    result = Journal.read(path, types=TYPES)
    assert result.records == good
    assert result.torn_tail
    assert len(result.problems) == 1 and "line 4" in result.problems[0]
    assert result.valid_bytes == len(good_bytes)

    j = Journal(path, types=TYPES, clock=fixed_clock)
    rec = j.append({"type": "answer", "text": "after the kill"})
    assert rec["seq"] == 4
    after = Journal.read(path, types=TYPES)
    assert not after.torn_tail
    assert [r["seq"] for r in after.records] == [1, 2, 3, 4]
    assert path.read_bytes().startswith(good_bytes)
    # the cut-off bytes are kept aside, never read again
    assert (tmp_path / "journal.jsonl.torn-4").read_bytes() == tail
    # torn again at the same place (killed while re-appending): both tails are kept
    path.write_bytes(good_bytes + b'{"seq": 4, "type"')
    assert Journal(path).repair() is True
    assert (tmp_path / "journal.jsonl.torn-4.2").read_bytes() == b'{"seq": 4, "type"'
    assert path.read_bytes() == good_bytes


def test_repair_without_torn_tail_changes_nothing(tmp_path: Path) -> None:
    path = tmp_path / "journal.jsonl"
    write_three(path)
    before = path.read_bytes()
    assert Journal(path).repair() is False
    assert path.read_bytes() == before
    assert not list(tmp_path.glob("*.torn-*"))


def test_any_truncation_of_a_good_journal_reads_as_a_prefix(tmp_path: Path) -> None:
    """Every byte offset a kill could cut the file at gives the complete records before it."""
    path = tmp_path / "journal.jsonl"
    good = write_three(path)
    data = path.read_bytes()
    ends = [i + 1 for i, b in enumerate(data) if b == ord("\n")]
    cut = tmp_path / "cut.jsonl"
    for n in range(len(data) + 1):
        cut.write_bytes(data[:n])
        result = Journal.read(cut, types=TYPES)
        complete = sum(1 for e in ends if e <= n)
        assert result.records == good[:complete]
        assert result.torn_tail == (n not in ends and n != 0)


# -- corruption before the last line --------------------------------------------------------


def lines_of(path: Path) -> list[bytes]:
    return path.read_bytes().splitlines(keepends=True)


def test_invalid_json_in_the_middle_names_the_line(tmp_path: Path) -> None:
    path = tmp_path / "journal.jsonl"
    write_three(path)
    lines = lines_of(path)
    lines[1] = b'{"seq": 2, "type": "answer", "text": "wa\n'
    path.write_bytes(b"".join(lines))
    with pytest.raises(SessionFileError) as info:
        Journal.read(path, types=TYPES)
    err = info.value
    assert err.line == 2 and err.path == str(path)
    assert "not valid JSON" in err.problem
    assert "line 2" in str(err) and "hint" in str(err)


def test_a_seq_gap_names_the_line(tmp_path: Path) -> None:
    path = tmp_path / "journal.jsonl"
    write_three(path)
    lines = lines_of(path)
    del lines[1]  # records 1, 3: seq 2 missing
    path.write_bytes(b"".join(lines))
    with pytest.raises(SessionFileError) as info:
        Journal.read(path)
    assert info.value.line == 2
    assert "seq 3 follows seq 1" in info.value.problem


def test_a_repeated_record_is_an_error(tmp_path: Path) -> None:
    path = tmp_path / "journal.jsonl"
    write_three(path)
    lines = lines_of(path)
    path.write_bytes(b"".join([lines[0], lines[1], lines[1], lines[2]]))
    with pytest.raises(SessionFileError) as info:
        Journal.read(path)
    assert info.value.line == 3


def test_a_journal_not_starting_at_one_is_an_error(tmp_path: Path) -> None:
    path = tmp_path / "journal.jsonl"
    write_three(path)
    path.write_bytes(b"".join(lines_of(path)[1:]))
    with pytest.raises(SessionFileError) as info:
        Journal.read(path)
    assert info.value.line == 1 and "expected 1" in info.value.problem


@pytest.mark.parametrize(
    "line, problem",
    [
        (b"[1, 2]\n", "expected an object"),
        (b'{"type": "answer", "time": "2025-01-01T00:00:00Z"}\n', "no integer 'seq'"),
        (b'{"seq": true, "type": "answer", "time": "2025-01-01T00:00:00Z"}\n', "'seq'"),
        (b'{"seq": 2, "type": "wat", "time": "2025-01-01T00:00:00Z"}\n', "unknown record type"),
        (b'{"seq": 2, "type": 5, "time": "2025-01-01T00:00:00Z"}\n', "no 'type' string"),
        (b'{"seq": 2, "type": "answer"}\n', "no 'time'"),
        (b'{"seq": 2, "type": "answer", "time": "yesterday"}\n', "not an ISO 8601"),
        (b'{"seq": 2, "type": "answer", "time": "2025-01-01T00:00:00Z", "v": NaN}\n', "JSON"),
    ],
)
def test_bad_record_shapes_are_errors_even_on_the_last_line(
    tmp_path: Path, line: bytes, problem: str
) -> None:
    path = tmp_path / "journal.jsonl"
    Journal(path, types=TYPES).append({"type": "answer"})
    with open(path, "ab") as fh:
        fh.write(line)
        fh.write(b'{"seq": 3, "type": "answer", "time": "2025-01-01T00:00:00Z"}\n')
    with pytest.raises(SessionFileError) as info:
        Journal.read(path, types=TYPES)
    assert info.value.line == 2
    assert problem in info.value.problem


def test_append_refuses_to_continue_a_corrupt_journal(tmp_path: Path) -> None:
    path = tmp_path / "journal.jsonl"
    write_three(path)
    lines = lines_of(path)
    lines[0] = b"garbage\n"
    path.write_bytes(b"".join(lines))
    before = path.read_bytes()
    with pytest.raises(SessionFileError):
        Journal(path).append({"type": "answer"})
    assert path.read_bytes() == before  # a bad file is never "fixed" by truncation


# -- kill a real writer ---------------------------------------------------------------------

WRITER = r"""
import sys
from baxter_tutor.session import Journal
j = Journal(sys.argv[1])
print("ready", flush=True)
i = 0
while True:
    i += 1
    j.append({"type": "answer", "text": "x" * (i % 5000), "n": i})
"""


def test_killing_an_appending_process_never_breaks_the_journal(tmp_path: Path) -> None:
    rng = random.Random(7)
    path = tmp_path / "journal.jsonl"
    total_torn = 0
    last = 0
    for _ in range(5):
        proc = subprocess.Popen(
            [sys.executable, "-c", WRITER, str(path)], stdout=subprocess.PIPE, text=True
        )
        assert proc.stdout is not None and proc.stdout.readline() == "ready\n"
        # let it append a random number of records, then SIGKILL it wherever it is
        target = last + rng.randint(5, 60)
        while Journal.read(path).last_seq < target:
            pass
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        result = Journal.read(path)
        total_torn += result.torn_tail
        assert [r["seq"] for r in result.records] == list(range(1, result.last_seq + 1))
        assert [r["n"] for r in result.records[last:]] == list(range(1, result.last_seq - last + 1))
        assert result.last_seq >= target
        last = result.last_seq
    # the next writer continues the chain
    assert Journal(path).append({"type": "answer", "n": 0})["seq"] == last + 1


# -- fuzz -----------------------------------------------------------------------------------


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.binary(max_size=400))
def test_fuzz_reader_on_arbitrary_bytes(data: bytes) -> None:
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "journal.jsonl"
        path.write_bytes(data)
        try:
            result = Journal.read(path, types=TYPES)
        except SessionFileError:
            return
        assert all(isinstance(r, dict) for r in result.records)


_record = st.fixed_dictionaries(
    {"type": st.sampled_from(sorted(TYPES)), "text": st.text(max_size=30)}
)


@settings(max_examples=150, deadline=None)
@given(
    st.lists(_record, min_size=1, max_size=6),
    st.integers(min_value=0),
    st.binary(min_size=1, max_size=8),
)
def test_fuzz_reader_on_damaged_journals(records, where: int, junk: bytes) -> None:
    """Overwrite bytes of a real journal: only SessionFileError escapes, and a record
    before the damage is never lost."""
    with tempfile.TemporaryDirectory() as d, mock.patch("os.fsync"):  # the reader is fuzzed
        path = Path(d) / "journal.jsonl"
        j = Journal(path, types=TYPES, clock=fixed_clock)
        written = [j.append(r) for r in records]
        data = bytearray(path.read_bytes())
        pos = where % len(data)
        data[pos : pos + len(junk)] = junk
        path.write_bytes(bytes(data))
        try:
            result = Journal.read(path, types=TYPES)
        except BaxterTutorError as err:
            assert isinstance(err, SessionFileError)
            return
        intact_lines = bytes(data[:pos]).count(b"\n")
        assert result.records[:intact_lines] == written[:intact_lines]
        for rec in result.records:
            json.dumps(rec)
