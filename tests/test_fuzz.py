"""Fuzzing with hypothesis: readers of user data raise nothing but the project's own errors.

What the other test files already fuzz is not repeated here (docs/reliability.md lists them):
the SDK CSV reader (tests/test_sdk_csv.py: text, bytes, near-valid rows), the control-script
parser (tests/test_control_script.py: text, grammar-like lines), the journal reader
(tests/test_journal.py: bytes, damaged journals) and meta.json (tests/test_session_store.py:
bytes, shapes). This file adds:

- the transcript reader (:func:`baxter_tutor.transcript.runner.read_items` over
  :func:`~baxter_tutor.transcript.runner.iter_lines`) on arbitrary bytes and on grammar-like lines;
- the hierarchy loader (:meth:`SemanticHierarchy.from_json`) on arbitrary JSON and on
  mutations of a real hierarchy;
- the session loader (:meth:`ExpertSession.open`) on a real session (learned from the bundled
  demonstrations, 4 inputs answered, one of them a demonstration) whose journal, meta.json,
  segments.json, learned.csv or recording is replaced by random bytes or by a mutated version
  of the good file. Besides "only BaxterTutorError", a refused open must leave every file
  byte for byte as it was and must not leave the session locked;
- session names (:func:`validate_session_name`): whatever is accepted is one plain path
  component under the root;
- the gamepad mapping file (:func:`load_mapping`).
"""

from __future__ import annotations

import io
import json
import re
import shutil
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from baxter_tutor.common.errors import BaxterTutorError, SessionFileError, TranscriptError
from baxter_tutor.dialogue.hierarchy import SemanticHierarchy
from baxter_tutor.robot.gamepad.mapping import load_mapping
from baxter_tutor.session.expert import ExpertSession
from baxter_tutor.session.names import validate_session_name
from baxter_tutor.transcript.runner import MAX_LINE_CHARS, iter_lines, read_items

WAVE = Path(__file__).resolve().parent / "golden" / "wave.csv"
FAST = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
SLOW = settings(
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)

_json_scalar = (
    st.none()
    | st.booleans()
    | st.integers(-(2**40), 2**40)
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(max_size=12)
)
_json = st.recursive(
    _json_scalar,
    lambda kids: (
        st.lists(kids, max_size=4) | st.dictionaries(st.text(max_size=8), kids, max_size=4)
    ),
    max_leaves=12,
)


# ------------------------------------------------------------------------------ transcripts
def _items(data: bytes) -> list[Any]:
    return list(read_items(iter_lines(io.BytesIO(data)), "fuzz.in"))


@FAST
@given(st.binary(max_size=600))
def test_transcript_reader_on_arbitrary_bytes(data: bytes) -> None:
    try:
        items = _items(data)
    except TranscriptError as exc:
        assert exc.path == "fuzz.in" and exc.line is not None and exc.line >= 1
        return
    n_lines = len(re.split(rb"\r\n|\r|\n", data))  # CR LF, a lone CR and LF each end a line
    for it in items:
        assert it.kind in ("answer", "demo", "script")
        assert 1 <= it.line <= it.end_line <= n_lines
        if it.kind == "answer":
            assert it.text and it.text == it.text.strip() and not it.text.startswith("#")
        if it.kind == "demo":
            assert it.text.strip() == it.text and it.text


_WORDS = st.sampled_from(
    [
        "yes",
        "no",
        "unimportant",
        "demo",
        "demo x.csv",
        "script",
        "end",
        "#",
        "# c",
        "",
        " ",
        "Please:",
        "Please: wave",
        "s1- 1s",
        "start untuck",
        "\t",
        "\r",
        "\ufeff",
        "é",
        "\x00",
    ]
)


@FAST
@given(st.lists(st.lists(_WORDS, max_size=3).map(" ".join), max_size=12))
def test_transcript_reader_on_grammar_like_lines(lines: list[str]) -> None:
    data = "\n".join(lines).encode("utf-8")
    # a CR (alone or before LF) ends a line too: number the lines as the reader does
    physical = re.split(r"\r\n|\r|\n", "\n".join(lines))
    n_lines = len(physical)
    try:
        items = _items(data)
    except TranscriptError as exc:
        assert exc.line is not None and 1 <= exc.line <= n_lines + 1
        return
    # Reading is lazy but complete: each script block is closed by an 'end' line.
    assert sum(it.kind == "script" for it in items) <= sum(ln.strip() == "end" for ln in physical)


def test_transcript_reader_caps_a_huge_line_without_holding_it() -> None:
    data = b"yes\n" + b"y" * (50 * MAX_LINE_CHARS)  # 500 000 characters, no newline
    with pytest.raises(TranscriptError, match="longer than") as info:
        _items(data)
    assert info.value.line == 2


# ------------------------------------------------------------------------------ hierarchy
@pytest.fixture(scope="module")
def session_root(tmp_path_factory) -> Path:
    """A pristine real session ``s``: learned from the bundled demos, 4 inputs answered."""
    from baxter_tutor.robot.sdk_csv import read_sdk_csv

    root = tmp_path_factory.mktemp("fuzz") / "pristine"
    with ExpertSession.create("s", None, root=root) as s:
        s.feed_answer("no")
        s.feed_demonstration(read_sdk_csv(WAVE))
        s.feed_answer("wave")
        s.feed_answer("unimportant")
    return root


@pytest.fixture(scope="module")
def good_hierarchy(session_root) -> dict:
    return json.loads((session_root / "s" / "hierarchy.json").read_text())


@FAST
@given(_json)
def test_hierarchy_loader_on_arbitrary_json(doc: Any) -> None:
    try:
        SemanticHierarchy.from_json(doc, "h.json")
    except SessionFileError as exc:
        assert exc.path == "h.json"


def _paths(obj: Any, prefix: tuple = ()) -> list[tuple]:
    """Every path into a JSON value (the value itself is ())."""
    out = [prefix]
    if isinstance(obj, dict):
        for k, v in obj.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out += _paths(v, (*prefix, i))
    return out


def _mutate(doc: Any, data: st.DataObject, n: int) -> Any:
    """``doc`` with ``n`` random edits: a value replaced, a key or item deleted, an item
    duplicated, a list reversed."""
    doc = json.loads(json.dumps(doc))
    for _ in range(n):
        paths = _paths(doc)
        path = data.draw(st.sampled_from(paths))
        if not path:
            return data.draw(_json)
        parent = doc
        for key in path[:-1]:
            parent = parent[key]
        key = path[-1]
        op = data.draw(st.sampled_from(["replace", "delete", "duplicate", "reverse"]))
        if op == "replace":
            parent[key] = data.draw(_json)
        elif op == "delete":
            del parent[key]
        elif op == "duplicate" and isinstance(parent, list):
            parent.insert(key, json.loads(json.dumps(parent[key])))
        elif op == "reverse" and isinstance(parent[key], list):
            parent[key].reverse()
    return doc


@FAST
@given(st.data())
def test_hierarchy_loader_on_mutated_real_hierarchies(good_hierarchy, data) -> None:
    doc = _mutate(good_hierarchy, data, data.draw(st.integers(1, 3)))
    try:
        h = SemanticHierarchy.from_json(doc, "h.json")
    except SessionFileError:
        return
    # Whatever loads is a sound tree that writes back and loads again.
    again = SemanticHierarchy.from_json(json.loads(json.dumps(h.to_json())), "h.json")
    assert again.to_json() == h.to_json()


# ------------------------------------------------------------------------------ session loader
def _snapshot(folder: Path) -> dict[str, bytes]:
    return {
        p.relative_to(folder).as_posix(): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def _try_open(root: Path, work: Path, target: str, payload: bytes) -> None:
    """Copy the pristine session, replace ``target`` with ``payload``, open it."""
    if work.exists():
        shutil.rmtree(work)
    shutil.copytree(root, work)
    (work / "s" / target).write_bytes(payload)
    before = _snapshot(work / "s")
    try:
        s = ExpertSession.open("s", root=work)
    except BaxterTutorError as exc:
        event(f"refused: {type(exc).__name__}")
        assert _snapshot(work / "s") == before, "a refused open changed a file"
        assert not (work / "s" / "lock").exists(), "a refused open left the session locked"
        return
    event("opened")
    try:
        s.start()  # the reopened session can carry on
        assert s.n_inputs <= 5
    finally:
        s.close()


_TARGETS = ["journal.jsonl", "meta.json", "segments.json", "learned.csv", "recordings/rec_0001.csv"]


@SLOW
@given(st.sampled_from(_TARGETS), st.binary(max_size=300))
def test_session_open_on_random_bytes(session_root, tmp_path, target, payload) -> None:
    _try_open(session_root, tmp_path / "w", target, payload)


@SLOW
@given(st.data())
def test_session_open_on_mutated_journals(session_root, tmp_path, data) -> None:
    lines = (session_root / "s" / "journal.jsonl").read_bytes().splitlines()
    records = [json.loads(x) for x in lines]
    records = _mutate(records, data, data.draw(st.integers(1, 3)))
    if isinstance(records, list):
        text = "".join(json.dumps(r) + "\n" for r in records)
    else:
        text = json.dumps(records) + "\n"
    if data.draw(st.booleans()):  # and maybe a torn or garbled tail
        text += data.draw(st.sampled_from(['{"seq": 5, "ty', "\x00\x00\x00\n", "[1,\n", ""]))
    _try_open(session_root, tmp_path / "w", "journal.jsonl", text.encode("utf-8", "replace"))


@SLOW
@given(st.sampled_from(["meta.json", "segments.json"]), st.data())
def test_session_open_on_mutated_json_files(session_root, tmp_path, target, data) -> None:
    doc = json.loads((session_root / "s" / target).read_text())
    doc = _mutate(doc, data, data.draw(st.integers(1, 3)))
    _try_open(session_root, tmp_path / "w", target, json.dumps(doc).encode())


@SLOW
@given(
    st.sampled_from(["learned.csv", "recordings/rec_0001.csv"]),
    st.lists(st.tuples(st.integers(0, 10**6), st.binary(min_size=1, max_size=4)), max_size=4),
    st.none() | st.integers(0, 10**6),
)
def test_session_open_on_damaged_csv_files(session_root, tmp_path, target, edits, cut) -> None:
    data = bytearray((session_root / "s" / target).read_bytes())
    for pos, junk in edits:
        p = pos % len(data)
        data[p : p + len(junk)] = junk
    if cut is not None:
        del data[cut % len(data) :]
    _try_open(session_root, tmp_path / "w", target, bytes(data))


# ------------------------------------------------------------------------------ names, mapping
@FAST
@given(st.text(max_size=80))
def test_an_accepted_session_name_is_one_plain_path_component(name: str) -> None:
    try:
        ok = validate_session_name(name)
    except BaxterTutorError:
        return
    root = Path("/sessions")
    assert ok == name and (root / name).parent == root and (root / name).name == name
    assert name not in (".", "..") and "/" not in name and "\\" not in name
    assert name.isascii() and name.isprintable()


@FAST
@given(st.one_of(st.binary(max_size=200), _json.map(lambda d: json.dumps(d).encode())))
def test_gamepad_mapping_file_on_fuzz(tmp_path_factory, data: bytes) -> None:
    p = tmp_path_factory.getbasetemp() / "mapping.json"
    p.write_bytes(data)
    try:
        load_mapping(p)
    except BaxterTutorError:
        pass


# ----------------------------------------------------------------- terminal output and line ends
@settings(max_examples=300, deadline=None)
@given(st.text(max_size=60))
def test_sanitised_text_holds_nothing_a_terminal_obeys(text: str) -> None:
    """What reaches a terminal from people or disk: no control character, no direction or
    invisible format character survives :func:`safe_line`; :func:`safe_block` keeps only
    newlines and tabs; both are reversible enough to show what was there."""
    import unicodedata

    from baxter_tutor.common.text import json_safe, safe_block, safe_line

    for out, allowed in ((safe_line(text), ""), (safe_block(text), "\n\t")):
        bad = [
            ch
            for ch in out
            if ch not in allowed and unicodedata.category(ch) in ("Cc", "Cf", "Cs", "Zl", "Zp")
        ]
        assert bad == [], (text, out)
    assert safe_line(text) == text or "\\" in safe_line(text)
    doc = json.dumps({"label": text}, ensure_ascii=False)
    assert json.loads(json_safe(doc)) == {"label": text}


@settings(max_examples=150, deadline=None)
@given(st.lists(st.sampled_from(["yes", "no", "wave", "# c", ""]), max_size=8), st.data())
def test_every_line_end_ends_a_line(answers: list[str], data: Any) -> None:
    """LF, CR LF and a lone CR all end a line: the same answers whichever a file uses."""
    ends = [data.draw(st.sampled_from(["\n", "\r\n", "\r"])) for _ in answers]
    raw = "".join(a + e for a, e in zip(answers, ends, strict=True)).encode()
    got = [i.text for i in read_items(iter_lines(io.BytesIO(raw)))]
    assert got == [a for a in answers if a and not a.startswith("#")]
