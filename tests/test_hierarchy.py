"""The semantic hierarchy: tree structure, parts and joined segments, JSON round trip and its
schema check, and the presentations (GraphML, DOT, PNG, Rich)."""

from __future__ import annotations

import copy
import json
import re

import networkx as nx
import numpy as np
import pytest
from PIL import Image
from rich.console import Console

from baxter_tutor.common.errors import SessionFileError
from baxter_tutor.dialogue import SCHEMA_VERSION, SemanticHierarchy
from baxter_tutor.dialogue.hierarchy_schema import HIERARCHY_SCHEMA, REQUIRED_ATTRS
from baxter_tutor.dialogue.hierarchy_views import (
    COLORS,
    draw_png,
    drawing,
    layout,
    rich_tree,
    to_dot,
    to_graphml,
)

POSE = [0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]


def subtask(seg: int, label: str, part: str, **kw) -> dict:
    end_pose = list(POSE)
    end_pose[1] += 0.1 * seg
    base = {
        "label": label,
        "part": part,
        "segment_index": seg,
        "source": "learned",
        "start": float(seg),
        "end": float(seg) + 1.0,
        "duration": 1.0,
        "description": "s1 up",
        "joints_moving": ["s1"],
        "trajectory_file": f"motions/segment_{seg:03d}.csv",
        "start_pose": POSE,
        "end_pose": end_pose,
    }
    base.update(kw)
    return base


def sample() -> SemanticHierarchy:
    """Hello: wave(0), lift(2, demonstrated); Please: circle(3), wave again(5) -> repeat."""
    h = SemanticHierarchy("Hello, please", ("Hello", "Please"))
    h.add_motion(**subtask(0, "wave", "Hello"))
    h.add_motion(**subtask(2, "lift", "hello", source="demonstration", recording="rec.csv"))
    h.add_motion(**subtask(3, "circle", "Please"))
    h.add_repeat(repeats="motion:0", **subtask(5, "wave", "Please"))
    h.mark_discarded(1)
    h.mark_skipped(4)
    return h


def test_structure_is_a_tree_in_order():
    h = sample()
    g = h.graph
    assert nx.is_arborescence(g)
    assert [g.nodes[n]["kind"] for n in h.children("task")] == ["part", "part"]
    assert h.children("part:0") == ["motion:0", "motion:2", "endpoint:0"]
    assert h.children("part:1") == ["motion:3", "repeat:5", "endpoint:1"]
    assert h.node("motion:2")["part"] == "Hello"  # part matched like a label
    # each part's endpoint holds the pose its last subtask ends in
    assert h.node("endpoint:0")["pose"] == h.node("motion:2")["end_pose"]
    assert h.node("endpoint:1")["pose"] == h.node("repeat:5")["end_pose"]
    assert [m["id"] for m in h.motions_in_order()] == [
        "motion:0",
        "motion:2",
        "motion:3",
        "repeat:5",
    ]
    assert [m["id"] for m in h.motions_in_order(include_repeats=False)][-1] == "motion:3"
    assert h.labels() == ["wave", "lift", "circle"]
    assert h.find_label(" Wave ") == "motion:0" and h.find_label("jump") is None
    assert h.discarded == (1,) and h.skipped == (4,)
    empty = SemanticHierarchy()
    assert empty.node("endpoint:1")["pose"] is None and empty.motions_in_order() == []
    with pytest.raises(ValueError):
        h.add_motion(**subtask(3, "again", "Hello"))  # segment 3 is already placed
    with pytest.raises(KeyError):
        h.add_motion(**subtask(7, "x", "Goodbye"))


def test_json_round_trip():
    h = sample()
    data = h.to_json()
    assert data["schema_version"] == SCHEMA_VERSION == 1
    text = json.dumps(data)
    back = SemanticHierarchy.from_json(json.loads(text), path="hierarchy.json")
    assert back.to_json() == data
    assert back.children("part:1") == h.children("part:1")
    assert back.find_label("wave") == "motion:0" and back.node("repeat:5")["repeats"] == "motion:0"
    assert len(text) < 10_000  # no trajectories embedded


def _broken(mutate) -> dict:
    data = copy.deepcopy(sample().to_json())
    mutate(data)
    return data


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: d.update(schema_version=2), "unknown hierarchy schema version 2"),
        (lambda d: d.pop("schema_version"), "unknown hierarchy schema version None"),
        (
            lambda d: d["edges"].append({"source": "motion:0", "target": "task"}),
            "cycle",
        ),
        (
            lambda d: d["edges"].append({"source": "part:1", "target": "motion:0"}),
            "not a single tree",
        ),
        (lambda d: d["nodes"][1].update(kind="widget"), "unknown kind 'widget'"),
        (lambda d: d["nodes"][-1].pop("label"), "missing attribute 'label'"),
        (lambda d: d["nodes"][-1].update(segment_index="3"), "wrong type"),
        (
            lambda d: d["edges"].append({"source": "task", "target": "ghost"}),
            "unknown node",
        ),
        (
            lambda d: [n.update(repeats="motion:3x") for n in d["nodes"] if n["kind"] == "repeat"],
            "which is not a motion",
        ),
        (lambda d: d.update(nodes="x"), "'nodes' and 'edges' lists"),
    ],
)
def test_validation_errors(mutate, message):
    with pytest.raises(SessionFileError) as err:
        SemanticHierarchy.from_json(_broken(mutate), path="sessions/a/hierarchy.json")
    assert message in str(err.value)
    assert "sessions/a/hierarchy.json" in str(err.value) and err.value.hint


_EVERY_REQUIRED = [(kind, attr) for kind, attrs in REQUIRED_ATTRS.items() for attr in attrs]


@pytest.mark.parametrize(
    "kind, attr", _EVERY_REQUIRED, ids=[f"{k}-{a}" for k, a in _EVERY_REQUIRED]
)
def test_every_required_attribute_is_checked(kind, attr):
    """The schema refuses a node of each kind without each of its required attributes, and
    says which node lacks which attribute."""
    data = copy.deepcopy(sample().to_json())
    node = next(n for n in data["nodes"] if n["kind"] == kind)
    del node[attr]
    with pytest.raises(SessionFileError) as err:
        SemanticHierarchy.from_json(data, path="sessions/a/hierarchy.json")
    assert err.value.problem == f"{kind} node {node['id']!r} is missing attribute {attr!r}"
    assert err.value.path == "sessions/a/hierarchy.json" and err.value.hint


def test_wrong_child_kind_is_refused():
    def mutate(d):
        for e in d["edges"]:
            if e["target"] == "motion:0":
                e["source"] = "task"

    with pytest.raises(SessionFileError, match="cannot hang under a task"):
        SemanticHierarchy.from_json(_broken(mutate))
    with pytest.raises(SessionFileError, match="not a JSON object"):
        SemanticHierarchy.from_json([1, 2])


def test_graphml_reads_back(tmp_path):
    h = sample()
    path = tmp_path / "h.graphml"
    to_graphml(h, path)
    g = nx.read_graphml(path)
    assert set(g.nodes) == set(h.graph.nodes) and set(g.edges) == set(h.graph.edges)
    assert g.nodes["repeat:5"]["kind"] == "repeat" and g.nodes["repeat:5"]["repeats"] == "motion:0"
    assert g.nodes["motion:2"]["segment_index"] == 2
    assert json.loads(g.nodes["motion:0"]["joints_moving"]) == ["s1"]
    assert g.nodes["motion:0"]["recording"] == ""  # None becomes empty
    assert g.graph["task"] == "Hello, please" and json.loads(g.graph["parts"]) == [
        "Hello",
        "Please",
    ]


def test_dot_text():
    h = SemanticHierarchy('Say "hi"', ("A", "B"))
    h.add_motion(**subtask(0, "wave", "A"))
    h.add_repeat(repeats="motion:0", **subtask(1, "wave", "B"))
    dot = to_dot(h)
    assert dot.startswith("digraph semantic_hierarchy {") and dot.rstrip().endswith("}")
    assert dot.count("{") == dot.count("}")
    assert 'label="Say \\"hi\\""' in dot  # quotes escaped
    declared = set(re.findall(r'^  "([^"]+)" \[', dot, flags=re.M))
    assert declared == set(h.graph.nodes)
    edges = re.findall(r'^  "([^"]+)" -> "([^"]+)"', dot, flags=re.M)
    assert set(h.graph.edges) < set(edges)
    assert ("repeat:1", "motion:0") in edges and "style=dashed" in dot
    assert "shape=circle" in dot and COLORS["repeat"] in dot and COLORS["part"] in dot


def test_png_in_figure_1_colours(tmp_path):
    path = tmp_path / "tree.png"
    draw_png(sample(), path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = np.asarray(Image.open(path).convert("RGB")).reshape(-1, 3).astype(int)
    assert img.shape[0] > 100_000
    for kind in ("task", "motion", "repeat"):
        rgb = np.array([int(COLORS[kind][i : i + 2], 16) for i in (1, 3, 5)])
        close = np.all(np.abs(img - rgb) <= 6, axis=1)
        assert close.sum() > 200, kind  # boxes of that colour were drawn


def test_layout_is_top_down_and_ordered():
    h = sample()
    pos = layout(h)
    assert pos["task"][1] == 0 and pos["part:0"][1] == 1 and pos["motion:0"][1] == 2
    leaves = ["motion:0", "motion:2", "endpoint:0", "motion:3", "repeat:5", "endpoint:1"]
    assert [pos[n][0] for n in leaves] == [0, 1, 2, 3, 4, 5]
    assert pos["part:0"][0] == 1.0 and pos["task"][0] == 2.5


def test_rich_tree_shows_labels():
    console = Console(record=True, width=100, color_system=None)
    console.print(rich_tree(sample()))
    out = console.export_text()
    for word in ("Hello, please", "Hello", "Please", "wave", "lift", "circle", "repeats segment 0"):
        assert word in out
    assert "(demonstrated)" in out and out.count("end") >= 2


def _green_mask(path) -> np.ndarray:
    img = np.asarray(Image.open(path).convert("RGB")).astype(int)
    rgb = np.array([int(COLORS["repeat"][i : i + 2], 16) for i in (1, 3, 5)])
    return np.all(np.abs(img - rgb) <= 40, axis=2)


@pytest.mark.parametrize("far", [False, True])
def test_png_draws_the_repeat_arc_whole(tmp_path, far):
    """`tree --png` cut the repeat arc at the bottom (issue 14 item 9): every arc now lies
    inside the plot, however many leaves it spans."""
    h = sample()
    if far:  # a repeat many leaves away from its motion: the deepest arc
        for k in range(6, 16):
            h.add_motion(**subtask(k, f"m{k}", "Please"))
        h.add_repeat(repeats="motion:0", **subtask(20, "wave", "Please"))
    geo = drawing(h)
    assert geo.arcs and geo.lowest_arc_point() > geo.ylim[0]
    path = tmp_path / "tree.png"
    draw_png(h, path)
    assert_arcs_whole(path, geo.ylim[0])


def assert_arcs_whole(path, bottom: float) -> None:
    """The dashed arcs below the leaves cover every column between their ends (a cut arc
    leaves a wide gap) and stay off the picture's bottom edge."""
    green = _green_mask(path)
    leaf_row = int(green.shape[0] * (0.5 + 2) / (0.5 - bottom))  # the leaves' level
    below = green[leaf_row + 30 :]
    cols = np.flatnonzero(below.any(axis=0))
    assert cols.size, "no arc below the boxes"
    assert np.diff(cols).max() < 40, "an arc is cut"
    assert not green[-4:].any()


def _node(data: dict, node_id: str) -> dict:
    return next(n for n in data["nodes"] if n["id"] == node_id)


def test_schema_accepts_what_to_json_writes_and_names_what_is_wrong():
    import jsonschema

    h = sample()
    h.add_part("Goodbye")
    h.extend(
        "motion:3",
        segment_index=4,
        end=5.0,
        duration=2.0,
        end_pose=POSE,
        description="s1 up; then s1 up",
        joints_moving=["s1"],
    )
    jsonschema.validate(h.to_json(), HIERARCHY_SCHEMA)
    cases = [
        (lambda d: d["graph"].pop("parts"), "graph attribute 'parts' is missing"),
        (lambda d: d["graph"].update(discarded=["1"]), "graph attribute 'discarded'"),
        (lambda d: _node(d, "motion:3").update(end_pose=["x"]), "'end_pose' has the wrong type"),
        (lambda d: _node(d, "repeat:5").update(source="dreamt"), "'learned', 'demonstration'"),
        (lambda d: _node(d, "endpoint:2").update(pose=3), "'pose' has the wrong type"),
        (lambda d: d["nodes"][0].pop("id"), "node #0 has no string 'id'"),
        (lambda d: d["nodes"].append(dict(d["nodes"][1])), "appears twice"),
        (lambda d: d.pop("edges"), "'nodes' and 'edges' lists"),
        (lambda d: d["edges"].append(7), "edge #"),
    ]
    for mutate, message in cases:
        data = copy.deepcopy(h.to_json())
        mutate(data)
        with pytest.raises(SessionFileError) as err:
            SemanticHierarchy.from_json(data, path="s/hierarchy.json")
        assert message in str(err.value), (message, str(err.value))
        assert "s/hierarchy.json" in str(err.value) and "resume" in (err.value.hint or "")
    joined = copy.deepcopy(h.to_json())
    _node(joined, "motion:3")["joined"] = "4"
    with pytest.raises(SessionFileError, match="'joined' has the wrong type"):
        SemanticHierarchy.from_json(joined)


def test_parts_added_and_segments_joined():
    h = sample()
    assert h.add_part("Goodbye") == "part:2" and h.parts == ("Hello", "Please", "Goodbye")
    assert h.children("part:2") == ["endpoint:2"] and h.node("endpoint:2")["pose"] is None
    with pytest.raises(ValueError, match="already has a part"):
        h.add_part(" goodbye ")
    h.add_motion(**subtask(8, "bye", "Goodbye"))
    end = [0.5] * 7
    h.extend(
        "motion:8",
        segment_index=9,
        end=10.0,
        duration=2.5,
        end_pose=end,
        description="s1 up; then w0 turns",
        joints_moving=["s1", "w0"],
        demonstrated=True,
        recording="recordings/rec_0002.csv",
    )
    m = h.node("motion:8")
    assert m["joined"] == [9] and m["end"] == 10.0 and m["duration"] == 2.5
    assert m["source"] == "demonstration" and m["recording"] == "recordings/rec_0002.csv"
    assert h.node("endpoint:2")["pose"] == end  # the part now ends where the join ends
    assert h.joined == (9,) and h.holds_segment(9) == "motion:8"
    with pytest.raises(ValueError, match="already in the hierarchy"):
        h.add_motion(**subtask(9, "again", "Goodbye"))  # segment 9 is inside motion:8
    back = SemanticHierarchy.from_json(json.loads(json.dumps(h.to_json())))
    assert back.to_json() == h.to_json() and back.joined == (9,)


def test_a_label_can_name_several_motions():
    h = sample()
    h.add_motion(**subtask(7, "Wave", "Please"))
    assert h.motions_named("wave") == ["motion:0", "motion:7"]
    assert h.find_label("WAVE") == "motion:0" and h.labels() == ["wave", "lift", "circle"]


def test_a_repeat_made_a_motion_keeps_its_place_and_attributes():
    h = sample()
    before = {k: v for k, v in h.node("repeat:5").items() if k not in ("id", "kind", "repeats")}
    assert h.make_motion("repeat:5") == "motion:5"
    assert h.node("motion:5") == {**before, "id": "motion:5", "kind": "motion"}
    assert h.children("part:1") == ["motion:3", "motion:5", "endpoint:1"]
    assert h.motions_named("wave") == ["motion:0", "motion:5"]
    assert SemanticHierarchy.from_json(h.to_json()).to_json() == h.to_json()
    with pytest.raises(ValueError, match="not a repeat"):
        h.make_motion("motion:0")
