"""The semantic hierarchy the expert dialogue builds (the paper's Figure 1) as a networkx tree.

Node kinds and what Figure 1 draws for them:

- ``task`` (blue box): the primary task, e.g. "Hello, please"; the root.
- ``part`` (blue box): a secondary task, e.g. "Hello"; children of the task, in order.
- ``motion`` (red box): a subtask discovered at the change points and named by the expert;
  children of their part, in the order of the learned motion (``segment_index``).
- ``repeat`` (green box): a subtask whose label the robot already knew; it sits in the
  sequence like a motion and its ``repeats`` attribute names the motion node it repeats
  (that link is an attribute, not an edge, so the graph stays a tree).
- ``endpoint`` (red circle): the end of a part; every part has exactly one, after its last
  subtask, holding the pose the part ends in (``None`` while the part is empty).

Edges go parent -> child only. Trajectories are not stored here: motion and repeat nodes carry
``trajectory_file`` (the name the session layer writes the trajectory to) and their start and
end poses; the dialogue machine keeps the Trajectory objects and can rebuild them by replay.

Saved as node-link JSON with ``"schema_version": 1`` (see docs/dialogue.md); :meth:`from_json`
validates what it reads and raises :class:`~baxter_tutor.common.errors.SessionFileError`.
"""

from __future__ import annotations

import json
import math
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import networkx as nx

from baxter_tutor.common.errors import SessionFileError
from baxter_tutor.dialogue.answers import normalize_label

SCHEMA_VERSION = 1
NODE_KINDS: tuple[str, ...] = ("task", "part", "motion", "repeat", "endpoint")
SOURCES: tuple[str, ...] = ("learned", "demonstration")

#: Which kinds may hang under which parent kind.
_CHILD_KINDS: dict[str, tuple[str, ...]] = {
    "task": ("part",),
    "part": ("motion", "repeat", "endpoint"),
    "motion": (),
    "repeat": (),
    "endpoint": (),
}

_NUM = (int, float)
_SUBTASK_ATTRS: dict[str, Any] = {
    "label": str,
    "part": str,
    "segment_index": int,
    "source": str,
    "start": _NUM,
    "end": _NUM,
    "duration": _NUM,
    "description": str,
    "joints_moving": list,
    "trajectory_file": str,
    "start_pose": list,
    "end_pose": list,
}
#: Required attributes (and their types) of every node kind.
REQUIRED_ATTRS: dict[str, dict[str, Any]] = {
    "task": {"label": str},
    "part": {"label": str, "index": int},
    "endpoint": {"label": str, "part": str, "pose": (list, type(None))},
    "motion": dict(_SUBTASK_ATTRS),
    "repeat": {**_SUBTASK_ATTRS, "repeats": str},
}

#: Figure 1's colours.
COLORS: dict[str, str] = {
    "task": "#2f5fa7",
    "part": "#6f9ad8",
    "motion": "#d64541",
    "repeat": "#3a9d5d",
    "endpoint": "#d64541",
}

HINT_CORRUPT = (
    "the file was edited by hand or damaged; the session journal still holds every answer, "
    "so `baxter-tutor resume` can rebuild it"
)


def _subtask_key(data: Mapping[str, Any]) -> tuple[int, float]:
    if data["kind"] == "endpoint":
        return (1, math.inf)
    if data["kind"] == "part":
        return (0, float(data["index"]))
    return (0, float(data.get("segment_index", 0)))


class SemanticHierarchy:
    """The task tree: task -> parts -> (motions, repeats in order, then one endpoint).

    Build it with :meth:`add_motion` / :meth:`add_repeat`; read it with
    :meth:`motions_in_order`, :meth:`labels`, :meth:`find_label`, :meth:`node`,
    :meth:`children`; save it with :meth:`to_json`; export with :meth:`to_graphml`,
    :meth:`to_dot`, :meth:`draw_png`, :meth:`rich_tree`.
    """

    def __init__(self, task: str = "Hello, please", parts: Sequence[str] = ("Hello", "Please")):
        parts = tuple(parts)
        if not task.strip():
            raise ValueError("the task needs a name")
        if not parts:
            raise ValueError("the task needs at least one part")
        g: nx.DiGraph[str] = nx.DiGraph()
        g.graph.update(task=task, parts=list(parts), discarded=[], skipped=[])
        g.add_node("task", kind="task", label=task)
        for k, part in enumerate(parts):
            g.add_node(f"part:{k}", kind="part", label=part, index=k)
            g.add_edge("task", f"part:{k}")
            g.add_node(
                f"endpoint:{k}", kind="endpoint", label=f"end of {part}", part=part, pose=None
            )
            g.add_edge(f"part:{k}", f"endpoint:{k}")
        self._g = g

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

    def find_label(self, label: str) -> str | None:
        """Node id of the first ``motion`` with this label (normalised match), else ``None``.

        Labels are global to the task: a label first named in one part is known in every part.
        """
        key = normalize_label(label)
        for m in self.motions_in_order(include_repeats=False):
            if normalize_label(m["label"]) == key:
                return str(m["id"])
        return None

    def endpoint(self, part: str) -> dict[str, Any]:
        pid = self.part_id(part)
        return self.node(f"endpoint:{pid.split(':', 1)[1]}")

    # ------------------------------------------------------------------ building
    def _add_subtask(self, kind: str, attrs: dict[str, Any]) -> str:
        seg = int(attrs["segment_index"])
        node_id = f"{kind}:{seg}"
        if any(d.get("segment_index") == seg for _, d in self._g.nodes(data=True)):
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

        Raises :class:`SessionFileError` for an unknown schema version, a missing or mistyped
        attribute, an unknown node kind, an edge to an unknown node, a cycle, a graph that is
        not one tree rooted at the task, a child of the wrong kind, or a broken repeat link.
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
                hint="it was written by another version of baxter-tutor; use that version "
                "or re-run the session from its journal",
            )
        nodes, edges, gattrs = data.get("nodes"), data.get("edges"), data.get("graph")
        if not isinstance(nodes, list) or not isinstance(edges, list):
            raise bad("the hierarchy needs 'nodes' and 'edges' lists")
        if not isinstance(gattrs, Mapping):
            raise bad("the hierarchy needs a 'graph' object")
        for key, typ in (("task", str), ("parts", list), ("discarded", list), ("skipped", list)):
            if not isinstance(gattrs.get(key), typ):
                raise bad(f"graph attribute {key!r} is missing or not a {typ.__name__}")
        g: nx.DiGraph[str] = nx.DiGraph()
        g.graph.update(json.loads(json.dumps(dict(gattrs))))
        for i, nd in enumerate(nodes):
            if not isinstance(nd, Mapping) or not isinstance(nd.get("id"), str):
                raise bad(f"node #{i} has no string 'id'")
            nid, kind = nd["id"], nd.get("kind")
            if kind not in NODE_KINDS:
                raise bad(
                    f"node {nid!r} has unknown kind {kind!r} (known: {', '.join(NODE_KINDS)})"
                )
            if nid in g:
                raise bad(f"node {nid!r} appears twice")
            for attr, typ in REQUIRED_ATTRS[kind].items():
                if attr not in nd:
                    raise bad(f"{kind} node {nid!r} is missing attribute {attr!r}")
                value = nd[attr]
                if not isinstance(value, typ) or (typ is int and isinstance(value, bool)):
                    raise bad(f"{kind} node {nid!r}: attribute {attr!r} has the wrong type")
            if kind in ("motion", "repeat") and nd["source"] not in SOURCES:
                raise bad(f"node {nid!r}: source {nd['source']!r} is not one of {SOURCES}")
            g.add_node(nid, **{k: v for k, v in nd.items() if k != "id"})
        for i, ed in enumerate(edges):
            if not isinstance(ed, Mapping):
                raise bad(f"edge #{i} is not an object")
            s, t = ed.get("source"), ed.get("target")
            if s not in g or t not in g:
                raise bad(f"edge #{i} ({s!r} -> {t!r}) names an unknown node")
            g.add_edge(str(s), str(t))
        if not nx.is_directed_acyclic_graph(g):
            cycle = nx.find_cycle(g)
            raise bad(f"the hierarchy has a cycle: {' -> '.join(str(u) for u, _ in cycle)}")
        if g.number_of_nodes() == 0 or not nx.is_arborescence(g):
            raise bad("the hierarchy is not a single tree (a node has two parents or is detached)")
        roots = [n for n in g if g.in_degree(n) == 0]
        if g.nodes[roots[0]]["kind"] != "task":
            raise bad(f"the root {roots[0]!r} is not the task")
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
        obj = cls.__new__(cls)
        obj._g = g
        return obj

    # ------------------------------------------------------------------ exports
    def _scalar_copy(self) -> nx.DiGraph:
        """The tree with every attribute a GraphML scalar (lists as JSON text, None as "")."""

        def conv(v: Any) -> Any:
            if v is None:
                return ""
            if isinstance(v, list | tuple | dict):
                return json.dumps(v)
            return v

        g: nx.DiGraph[str] = nx.DiGraph()
        g.graph.update({k: conv(v) for k, v in self._g.graph.items()})
        g.graph["schema_version"] = SCHEMA_VERSION
        for n, d in self._g.nodes(data=True):
            g.add_node(n, **{k: conv(v) for k, v in d.items()})
        g.add_edges_from(self._g.edges)
        return g

    def to_graphml(self, path: str | Path) -> None:
        """Write GraphML (list attributes become JSON strings, ``None`` an empty string)."""
        nx.write_graphml(self._scalar_copy(), str(path))

    def to_dot(self) -> str:
        """Graphviz DOT text in Figure 1's colours; repeat links as dashed green edges."""

        def q(s: Any) -> str:
            text = str(s).replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
            return f'"{text}"'

        lines = [
            "digraph semantic_hierarchy {",
            "  rankdir=TB;",
            f"  label={q(self.task)}; labelloc=t;",
            '  node [fontname="Helvetica", fontsize=11];',
        ]
        for n in self._ordered_nodes():
            d = self._g.nodes[n]
            kind = d["kind"]
            color = COLORS[kind]
            if kind == "endpoint":
                lines.append(
                    f"  {q(n)} [label={q('')}, shape=circle, width=0.25, style=filled, "
                    f"fillcolor={q(color)}, color={q(color)}, tooltip={q(d['label'])}];"
                )
                continue
            lines.append(
                f"  {q(n)} [label={q(_box_text(d))}, shape=box, style={q('filled,rounded')}, "
                f"fillcolor={q(color)}, fontcolor=white];"
            )
        for u, v in self._ordered_edges():
            lines.append(f"  {q(u)} -> {q(v)};")
        for n in self._ordered_nodes():
            d = self._g.nodes[n]
            if d["kind"] == "repeat":
                lines.append(
                    f"  {q(n)} -> {q(d['repeats'])} [style=dashed, color={q(COLORS['repeat'])}, "
                    f"constraint=false, label={q('repeats')}];"
                )
        lines.append("}")
        return "\n".join(lines) + "\n"

    def _ordered_nodes(self) -> list[str]:
        out: list[str] = []

        def walk(n: str) -> None:
            out.append(n)
            for c in self.children(n):
                walk(c)

        walk("task" if "task" in self._g else next(iter(self._g)))
        return out

    def _ordered_edges(self) -> list[tuple[str, str]]:
        return [(p, c) for p in self._ordered_nodes() for c in self.children(p)]

    def layout(self) -> dict[str, tuple[float, float]]:
        """Top-down tree layout: node id -> (x, depth). Leaves sit at x = 0, 1, 2... in order;
        a parent is centred over its first and last child."""
        pos: dict[str, tuple[float, float]] = {}
        next_x = [0.0]

        def place(n: str, depth: int) -> float:
            kids = self.children(n)
            if not kids:
                x = next_x[0]
                next_x[0] += 1.0
            else:
                xs = [place(c, depth + 1) for c in kids]
                x = (xs[0] + xs[-1]) / 2.0
            pos[n] = (x, float(depth))
            return x

        place(self._ordered_nodes()[0], 0)
        return pos

    def draw_png(self, path: str | Path, *, dpi: int = 120) -> None:
        """Draw the tree as a PNG in the style of the paper's Figure 1 (matplotlib, Agg).

        Blue boxes: task and parts; red boxes: motions; green boxes: repeats (with a dashed
        green arc to the motion they repeat); red circles: endpoints.
        """
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.patches import FancyArrowPatch

        pos = self.layout()
        has_repeats = any(d["kind"] == "repeat" for _, d in self._g.nodes(data=True))
        n_leaves = max(1, sum(1 for n in pos if not self.children(n)))
        depth = max(d for _, d in pos.values())
        fig = Figure(figsize=(max(6.0, 1.5 * n_leaves), 1.6 * (depth + 1) + 0.6), dpi=dpi)
        FigureCanvasAgg(fig)
        ax = fig.add_subplot(1, 1, 1)
        ax.set_axis_off()
        ax.set_xlim(-0.8, n_leaves - 0.2)
        ax.set_ylim(-(depth + 0.5) - (0.4 if has_repeats else 0.0), 0.5)
        for u, v in self._ordered_edges():
            (x0, y0), (x1, y1) = pos[u], pos[v]
            ax.plot([x0, x1], [-y0 - 0.18, -y1 + 0.18], color="#555555", lw=1.0, zorder=1)
        for n, (x, y) in pos.items():
            d = self._g.nodes[n]
            color = COLORS[d["kind"]]
            if d["kind"] == "endpoint":
                ax.plot([x], [-y], marker="o", markersize=14, color=color, zorder=3)
                continue
            ax.text(
                x,
                -y,
                _box_text(d),
                ha="center",
                va="center",
                fontsize=8,
                color="white",
                zorder=3,
                bbox={"boxstyle": "round,pad=0.4", "facecolor": color, "edgecolor": "none"},
            )
        for n, d in self._g.nodes(data=True):
            if d["kind"] == "repeat" and d["repeats"] in pos:
                (x0, y0), (x1, y1) = pos[n], pos[d["repeats"]]
                rad = 0.3 if x1 > x0 else -0.3  # bend below the boxes, away from the edges
                ax.add_patch(
                    FancyArrowPatch(
                        (x0, -y0 - 0.2),
                        (x1, -y1 - 0.2),
                        connectionstyle=f"arc3,rad={rad}",
                        arrowstyle="-|>",
                        mutation_scale=10,
                        linestyle="--",
                        color=COLORS["repeat"],
                        zorder=2,
                    )
                )
        fig.tight_layout()
        fig.savefig(str(path), format="png")

    def rich_tree(self) -> Any:
        """A :class:`rich.tree.Tree` of the hierarchy for the terminal."""
        from rich.markup import escape
        from rich.tree import Tree

        from baxter_tutor.common.text import safe_line

        def text(n: str) -> str:
            d = self._g.nodes[n]
            kind, label = d["kind"], escape(safe_line(str(d["label"])))
            if kind == "task":
                return f"[bold blue]{label}[/]"
            if kind == "part":
                return f"[blue]{label}[/]"
            if kind == "endpoint":
                return "[red]●[/] [dim]end[/]"
            src = " [dim](demonstrated)[/]" if d["source"] == "demonstration" else ""
            span = f"[dim]segment {d['segment_index']}, {d['duration']:.2f} s[/]"
            if kind == "repeat":
                target = self._g.nodes[d["repeats"]]
                return (
                    f"[green]↻ {label}[/] {span}{src} [green]repeats segment "
                    f"{target['segment_index']}[/]"
                )
            return f"[red]■ {label}[/] {span}{src}"

        root = self._ordered_nodes()[0]
        tree = Tree(text(root))

        def grow(n: str, branch: Any) -> None:
            for c in self.children(n):
                grow(c, branch.add(text(c)))

        grow(root, tree)
        return tree


def _box_text(d: Mapping[str, Any]) -> str:
    kind = d["kind"]
    if kind in ("task", "part"):
        return str(d["label"])
    mark = " (demo)" if d.get("source") == "demonstration" else ""
    # Labels wrap at about 16 characters so that neighbouring boxes (1.5 inch apart) do not
    # run into each other.
    label = textwrap.fill(str(d["label"]), width=16, break_long_words=True)
    if kind == "repeat":
        return f"{label}\n#{d['segment_index']}{mark} repeat"
    return f"{label}\n#{d['segment_index']}{mark}"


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


__all__ = ["NODE_KINDS", "REQUIRED_ATTRS", "SCHEMA_VERSION", "SOURCES", "SemanticHierarchy"]
