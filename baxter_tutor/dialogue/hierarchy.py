"""The semantic hierarchy the expert dialogue builds (the paper's Figure 1) as a networkx tree.

Node kinds and what Figure 1 draws for them:

- ``task`` (blue box): the primary task, e.g. "Hello, please"; the root.
- ``part`` (blue box): a secondary task, e.g. "Hello"; children of the task, in order. Parts
  are declared when the session is created and may be added during the dialogue.
- ``motion`` (red box): a subtask discovered at the change points and named by the expert;
  children of their part, in the order of the learned motion (``segment_index``). Segments
  the expert joined to it with ``continue`` are listed in its ``joined`` attribute.
- ``repeat`` (green box): a subtask the robot recognised as a motion it already knew (same
  label, same motion); it sits in the sequence like a motion and its ``repeats`` attribute
  names the motion node it repeats (an attribute, not an edge, so the graph stays a tree).
- ``endpoint`` (red circle): the end of a part; every part has exactly one, after its last
  subtask, holding the pose the part ends in (``None`` while the part is empty).

Edges go parent -> child only. Trajectories are not stored here: motion and repeat nodes carry
``trajectory_file`` (the name the session layer writes the trajectory to) and their start and
end poses; the dialogue machine keeps the Trajectory objects and can rebuild them by replay.

Saved as node-link JSON with ``"schema_version": 1`` (see docs/dialogue.md); :meth:`from_json`
checks it against :data:`~baxter_tutor.dialogue.hierarchy_schema.HIERARCHY_SCHEMA` and the
tree rules, and raises :class:`~baxter_tutor.common.errors.SessionFileError`. Drawing and
exporting the tree is :mod:`baxter_tutor.dialogue.hierarchy_views`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import networkx as nx

from baxter_tutor.common.errors import SessionFileError
from baxter_tutor.dialogue.answers import normalize_label
from baxter_tutor.dialogue.hierarchy_schema import (
    NODE_KINDS,
    REQUIRED_ATTRS,
    SCHEMA_VERSION,
    SOURCES,
    first_error,
)

#: Which kinds may hang under which parent kind.
_CHILD_KINDS: dict[str, tuple[str, ...]] = {
    "task": ("part",),
    "part": ("motion", "repeat", "endpoint"),
    "motion": (),
    "repeat": (),
    "endpoint": (),
}

HINT_CORRUPT = (
    "the file was edited by hand or damaged; the session journal still holds every answer, "
    "so `baxter-tutor resume` can rebuild it"
)
HINT_VERSION = (
    "it was written by another version of baxter-tutor; use that version or re-run the "
    "session from its journal"
)


def _subtask_key(data: Mapping[str, Any]) -> tuple[int, float]:
    if data["kind"] == "endpoint":
        return (1, math.inf)
    if data["kind"] == "part":
        return (0, float(data["index"]))
    return (0, float(data.get("segment_index", 0)))


class SemanticHierarchy:
    """The task tree: task -> parts -> (motions, repeats in order, then one endpoint).

    Build it with :meth:`add_part`, :meth:`add_motion`, :meth:`add_repeat` and
    :meth:`extend` (and :meth:`make_motion`); read it with :meth:`motions_in_order`, :meth:`labels`,
    :meth:`find_label`, :meth:`motions_named`, :meth:`node`, :meth:`children`; save it with
    :meth:`to_json`.
    """

    def __init__(self, task: str = "Hello, please", parts: Sequence[str] = ("Hello", "Please")):
        parts = tuple(parts)
        if not task.strip():
            raise ValueError("the task needs a name")
        if not parts:
            raise ValueError("the task needs at least one part")
        g: nx.DiGraph[str] = nx.DiGraph()
        g.graph.update(task=task, parts=[], discarded=[], skipped=[])
        g.add_node("task", kind="task", label=task)
        self._g = g
        for part in parts:
            self.add_part(part)

    # ------------------------------------------------------------------ facts
    @property
    def graph(self) -> nx.DiGraph:
        """A frozen copy of the underlying tree (edit through the methods, not the graph)."""
        return nx.freeze(self._g.copy())

    @property
    def task(self) -> str:
        return str(self._g.graph["task"])

    @property
    def parts(self) -> tuple[str, ...]:
        return tuple(self._g.graph["parts"])

    @property
    def discarded(self) -> tuple[int, ...]:
        """Segment indices the expert called unimportant."""
        return tuple(self._g.graph["discarded"])

    @property
    def skipped(self) -> tuple[int, ...]:
        """Segment indices not asked about (still and short)."""
        return tuple(self._g.graph["skipped"])

    @property
    def joined(self) -> tuple[int, ...]:
        """Segment indices joined to the subtask before them (``continue``), in order."""
        out = [j for _, d in self._g.nodes(data=True) for j in d.get("joined", ())]
        return tuple(sorted(out))

    def __len__(self) -> int:
        return self._g.number_of_nodes()

    def node(self, node_id: str) -> dict[str, Any]:
        """A copy of one node's attributes, with ``"id"`` added."""
        return {"id": node_id, **dict(self._g.nodes[node_id])}

    def children(self, node_id: str) -> list[str]:
        """Child node ids in order (parts by index; subtasks by segment; endpoint last)."""
        kids = list(self._g.successors(node_id))
        return sorted(kids, key=lambda n: _subtask_key(self._g.nodes[n]))

    def part_id(self, part: str) -> str:
        """Node id of a part, matched like labels (case and spaces do not matter)."""
        key = normalize_label(part)
        for k, name in enumerate(self.parts):
            if normalize_label(name) == key:
                return f"part:{k}"
        raise KeyError(f"no part {part!r} in {list(self.parts)}")

    def motions_in_order(self, include_repeats: bool = True) -> list[dict[str, Any]]:
        """Subtask nodes (motions, and repeats unless ``include_repeats=False``) in the order of
        the learned motion (by ``segment_index``), each as :meth:`node` returns it."""
        kinds = ("motion", "repeat") if include_repeats else ("motion",)
        ids = [n for n, d in self._g.nodes(data=True) if d["kind"] in kinds]
        ids.sort(key=lambda n: self._g.nodes[n]["segment_index"])
        return [self.node(n) for n in ids]

    def labels(self) -> list[str]:
        """Distinct labels of the motions, in order of first appearance (display spelling)."""
        seen: dict[str, str] = {}
        for m in self.motions_in_order():
            seen.setdefault(normalize_label(m["label"]), m["label"])
        return list(seen.values())

    def motions_named(self, label: str) -> list[str]:
        """Node ids of every ``motion`` with this label (normalised match), in order.

        More than one when the expert confirmed that a different motion has the same name.
        Labels are global to the task: a label first named in one part is known in every part.
        """
        key = normalize_label(label)
        return [
            str(m["id"])
            for m in self.motions_in_order(include_repeats=False)
            if normalize_label(m["label"]) == key
        ]

    def find_label(self, label: str) -> str | None:
        """Node id of the first ``motion`` with this label (normalised match), else ``None``."""
        named = self.motions_named(label)
        return named[0] if named else None

    def holds_segment(self, segment_index: int) -> str | None:
        """The subtask node that holds this segment (as its own or joined), else ``None``."""
        for n, d in self._g.nodes(data=True):
            if d.get("segment_index") == segment_index or segment_index in d.get("joined", ()):
                return str(n)
        return None

    # ------------------------------------------------------------------ building
    def add_part(self, part: str) -> str:
        """Add a part (secondary task) after the others, with its endpoint; returns its id."""
        name = part.strip()
        if not name:
            raise ValueError("a part needs a name")
        if normalize_label(name) in {normalize_label(p) for p in self.parts}:
            raise ValueError(f"the task already has a part {name!r}")
        k = len(self._g.graph["parts"])
        self._g.graph["parts"].append(name)
        self._g.add_node(f"part:{k}", kind="part", label=name, index=k)
        self._g.add_edge("task", f"part:{k}")
        self._g.add_node(
            f"endpoint:{k}", kind="endpoint", label=f"end of {name}", part=name, pose=None
        )
        self._g.add_edge(f"part:{k}", f"endpoint:{k}")
        return f"part:{k}"

    def _add_subtask(self, kind: str, attrs: dict[str, Any]) -> str:
        seg = int(attrs["segment_index"])
        node_id = f"{kind}:{seg}"
        if self.holds_segment(seg) is not None:
            raise ValueError(f"segment {seg} is already in the hierarchy")
        if attrs["source"] not in SOURCES:
            raise ValueError(f"source must be one of {SOURCES}, not {attrs['source']!r}")
        pid = self.part_id(attrs["part"])
        attrs["part"] = self._g.nodes[pid]["label"]
        self._g.add_node(node_id, kind=kind, **attrs)
        self._g.add_edge(pid, node_id)
        self._refresh_endpoint(pid)
        return node_id

    def _refresh_endpoint(self, pid: str) -> None:
        subtasks = [n for n in self.children(pid) if self._g.nodes[n]["kind"] != "endpoint"]
        ep = f"endpoint:{pid.split(':', 1)[1]}"
        pose = self._g.nodes[subtasks[-1]]["end_pose"] if subtasks else None
        self._g.nodes[ep]["pose"] = None if pose is None else list(pose)

    def add_motion(
        self,
        *,
        label: str,
        part: str,
        segment_index: int,
        source: str,
        start: float,
        end: float,
        duration: float,
        description: str,
        joints_moving: Sequence[str],
        trajectory_file: str,
        start_pose: Sequence[float],
        end_pose: Sequence[float],
        recording: str | None = None,
    ) -> str:
        """Add a newly named motion (red box) under ``part``; returns its node id.

        ``start``/``end`` (s) are the segment's span in the learned motion, ``duration`` the
        length of the stored trajectory (a demonstration's own length when ``source`` is
        ``"demonstration"``); poses are 7 joint angles. ``recording`` is the file the session
        layer stored a demonstration in, if any.
        """
        attrs = _subtask_attrs(locals())
        return self._add_subtask("motion", attrs)

    def add_repeat(
        self,
        *,
        repeats: str,
        label: str,
        part: str,
        segment_index: int,
        source: str,
        start: float,
        end: float,
        duration: float,
        description: str,
        joints_moving: Sequence[str],
        trajectory_file: str,
        start_pose: Sequence[float],
        end_pose: Sequence[float],
        recording: str | None = None,
    ) -> str:
        """Add a repetition (green box) of motion node ``repeats`` under ``part``."""
        if repeats not in self._g or self._g.nodes[repeats]["kind"] != "motion":
            raise ValueError(f"{repeats!r} is not a motion node")
        attrs = _subtask_attrs(locals())
        attrs["repeats"] = repeats
        return self._add_subtask("repeat", attrs)

    def extend(
        self,
        node_id: str,
        *,
        segment_index: int,
        end: float,
        duration: float,
        end_pose: Sequence[float],
        description: str,
        joints_moving: Sequence[str],
        demonstrated: bool = False,
        recording: str | None = None,
    ) -> None:
        """Join segment ``segment_index`` to subtask ``node_id`` (the expert's ``continue``).

        The node now ends where that segment ends (``end``, s in the learned motion),
        ``duration`` and ``end_pose`` are those of its joined trajectory, ``description`` and
        ``joints_moving`` cover both; with ``demonstrated`` the joined piece was a
        demonstration (``recording`` its file), which makes the node's source
        ``"demonstration"``.
        """
        d = self._g.nodes[node_id]
        if d["kind"] not in ("motion", "repeat"):
            raise ValueError(f"{node_id!r} is not a subtask")
        if self.holds_segment(segment_index) is not None:
            raise ValueError(f"segment {segment_index} is already in the hierarchy")
        d["joined"] = [*d.get("joined", []), int(segment_index)]
        d["end"] = float(end)
        d["duration"] = float(duration)
        d["end_pose"] = [float(x) for x in end_pose]
        d["description"] = str(description)
        d["joints_moving"] = [str(j) for j in joints_moving]
        if demonstrated:
            d["source"] = "demonstration"
            if d.get("recording") is None and recording is not None:
                d["recording"] = str(recording)
        self._refresh_endpoint(self.part_id(d["part"]))

    def make_motion(self, node_id: str) -> str:
        """Turn repeat ``node_id`` into a motion (red box) with the same attributes and
        label, in the same place; returns its id (``motion:<segment index>``). For a repeat
        that ``continue`` extends: it no longer is the motion it repeated."""
        d = self._g.nodes[node_id]
        if d["kind"] != "repeat":
            raise ValueError(f"{node_id!r} is not a repeat")
        new_id = f"motion:{d['segment_index']}"
        nx.relabel_nodes(self._g, {node_id: new_id}, copy=False)
        d = self._g.nodes[new_id]
        d["kind"] = "motion"
        del d["repeats"]
        return new_id

    def mark_discarded(self, segment_index: int) -> None:
        self._g.graph["discarded"].append(int(segment_index))

    def mark_skipped(self, segment_index: int) -> None:
        self._g.graph["skipped"].append(int(segment_index))

    # ------------------------------------------------------------------ JSON
    def to_json(self) -> dict[str, Any]:
        """Node-link JSON (``nodes``, ``edges``, ``graph``) plus ``schema_version``."""
        data = nx.node_link_data(self._g, edges="edges")
        data = json.loads(json.dumps(data))  # plain lists/dicts, a deep copy
        return {"schema_version": SCHEMA_VERSION, **data}

    @classmethod
    def from_json(cls, data: Any, path: str | Path | None = None) -> SemanticHierarchy:
        """Rebuild from :meth:`to_json` output, checking it (``path`` names the file in errors).

        Raises :class:`SessionFileError` for an unknown schema version, anything the schema
        refuses (a missing or mistyped attribute, an unknown node kind), an edge to an
        unknown node, a node given twice, a cycle, a graph that is not one tree rooted at
        the task, a child of the wrong kind, a part without exactly one endpoint, or a
        repeat linked to something that is not a motion.
        """

        def bad(problem: str, hint: str = HINT_CORRUPT) -> SessionFileError:
            return SessionFileError(path, problem, hint=hint)

        if not isinstance(data, Mapping):
            raise bad("the hierarchy is not a JSON object")
        version = data.get("schema_version")
        if version != SCHEMA_VERSION:
            raise bad(
                f"unknown hierarchy schema version {version!r} (this program reads "
                f"{SCHEMA_VERSION})",
                hint=HINT_VERSION,
            )
        problem = first_error(data)
        if problem is not None:
            raise bad(problem)
        g = _graph_of(data, bad)
        _check_tree(g, bad)
        obj = cls.__new__(cls)
        obj._g = g
        return obj


def _graph_of(data: Mapping[str, Any], bad: Callable[[str], SessionFileError]) -> nx.DiGraph:
    """The graph of schema-valid node-link ``data``; refuses duplicate nodes, unknown ends."""
    g: nx.DiGraph[str] = nx.DiGraph()
    g.graph.update(json.loads(json.dumps(dict(data["graph"]))))
    for nd in data["nodes"]:
        if nd["id"] in g:
            raise bad(f"node {nd['id']!r} appears twice")
        g.add_node(nd["id"], **{k: v for k, v in nd.items() if k != "id"})
    for i, ed in enumerate(data["edges"]):
        s, t = ed["source"], ed["target"]
        if not isinstance(s, str) or not isinstance(t, str) or s not in g or t not in g:
            raise bad(f"edge #{i} ({s!r} -> {t!r}) names an unknown node")
        g.add_edge(s, t)
    return g


def _check_tree(g: nx.DiGraph, bad: Callable[[str], SessionFileError]) -> None:
    """What a JSON Schema cannot say: one tree rooted at the task, kinds under the right
    parents, one endpoint per part, repeats linked to motions."""
    if not nx.is_directed_acyclic_graph(g):
        cycle = nx.find_cycle(g)
        raise bad(f"the hierarchy has a cycle: {' -> '.join(str(u) for u, _ in cycle)}")
    if g.number_of_nodes() == 0 or not nx.is_arborescence(g):
        raise bad("the hierarchy is not a single tree (a node has two parents or is detached)")
    root = next(n for n in g if g.in_degree(n) == 0)
    if g.nodes[root]["kind"] != "task":
        raise bad(f"the root {root!r} is not the task")
    for u, v in g.edges:
        ku, kv = g.nodes[u]["kind"], g.nodes[v]["kind"]
        if kv not in _CHILD_KINDS[ku]:
            raise bad(f"a {kv} ({v!r}) cannot hang under a {ku} ({u!r})")
    for n, d in g.nodes(data=True):
        if d["kind"] == "part":
            eps = [c for c in g.successors(n) if g.nodes[c]["kind"] == "endpoint"]
            if len(eps) != 1:
                raise bad(f"part {n!r} has {len(eps)} endpoints, expected 1")
        if d["kind"] == "repeat":
            target = d["repeats"]
            if target not in g or g.nodes[target]["kind"] != "motion":
                raise bad(f"repeat {n!r} links to {target!r}, which is not a motion")


def _subtask_attrs(args: Mapping[str, Any]) -> dict[str, Any]:
    return {
        "label": str(args["label"]),
        "part": str(args["part"]),
        "segment_index": int(args["segment_index"]),
        "source": str(args["source"]),
        "start": float(args["start"]),
        "end": float(args["end"]),
        "duration": float(args["duration"]),
        "description": str(args["description"]),
        "joints_moving": [str(j) for j in args["joints_moving"]],
        "trajectory_file": str(args["trajectory_file"]),
        "start_pose": [float(x) for x in args["start_pose"]],
        "end_pose": [float(x) for x in args["end_pose"]],
        "recording": None if args["recording"] is None else str(args["recording"]),
    }


__all__ = [
    "HINT_CORRUPT",
    "NODE_KINDS",
    "REQUIRED_ATTRS",
    "SCHEMA_VERSION",
    "SOURCES",
    "SemanticHierarchy",
]
