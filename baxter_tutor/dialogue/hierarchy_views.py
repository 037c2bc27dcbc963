"""Presentations of a :class:`~baxter_tutor.dialogue.hierarchy.SemanticHierarchy`: GraphML,
Graphviz DOT, a PNG in the style of the paper's Figure 1, and a Rich tree for the terminal.

Why apart from the tree: the tree is the dialogue's state, read and written by the session
layer; how it is drawn changes for other reasons (colours, layout, file formats) and pulls in
matplotlib and rich, which the core does not need. Every function only reads the hierarchy.
"""

from __future__ import annotations

import json
import textwrap
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import networkx as nx

from baxter_tutor.dialogue.hierarchy import SemanticHierarchy
from baxter_tutor.dialogue.hierarchy_schema import SCHEMA_VERSION

#: Figure 1's colours.
COLORS: dict[str, str] = {
    "task": "#2f5fa7",
    "part": "#6f9ad8",
    "motion": "#d64541",
    "repeat": "#3a9d5d",
    "endpoint": "#d64541",
}
#: Height (inches) of one tree level in the PNG, and the depth of a repeat arc per leaf it
#: spans (tree units), at most :data:`ARC_MAX_SAG`.
LEVEL_INCHES = 1.6
ARC_SAG_PER_LEAF = 0.15
ARC_MAX_SAG = 0.9


def ordered_nodes(h: SemanticHierarchy) -> list[str]:
    """Node ids depth first from the task, children in order."""
    out: list[str] = []

    def walk(n: str) -> None:
        out.append(n)
        for c in h.children(n):
            walk(c)

    walk("task")
    return out


def _ordered_edges(h: SemanticHierarchy) -> list[tuple[str, str]]:
    return [(p, c) for p in ordered_nodes(h) for c in h.children(p)]


# ---------------------------------------------------------------------- GraphML and DOT
def _scalar_copy(h: SemanticHierarchy) -> nx.DiGraph:
    """The tree with every attribute a GraphML scalar (lists as JSON text, None as "")."""

    def conv(v: Any) -> Any:
        if v is None:
            return ""
        if isinstance(v, list | tuple | dict):
            return json.dumps(v)
        return v

    src = h.graph
    g: nx.DiGraph[str] = nx.DiGraph()
    g.graph.update({k: conv(v) for k, v in src.graph.items()})
    g.graph["schema_version"] = SCHEMA_VERSION
    for n, d in src.nodes(data=True):
        g.add_node(n, **{k: conv(v) for k, v in d.items()})
    g.add_edges_from(src.edges)
    return g


def to_graphml(h: SemanticHierarchy, path: str | Path) -> None:
    """Write GraphML (list attributes become JSON strings, ``None`` an empty string)."""
    nx.write_graphml(_scalar_copy(h), str(path))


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


def to_dot(h: SemanticHierarchy) -> str:
    """Graphviz DOT text in Figure 1's colours; repeat links as dashed green edges."""

    def q(s: Any) -> str:
        text = str(s).replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
        return f'"{text}"'

    lines = [
        "digraph semantic_hierarchy {",
        "  rankdir=TB;",
        f"  label={q(h.task)}; labelloc=t;",
        '  node [fontname="Helvetica", fontsize=11];',
    ]
    nodes = ordered_nodes(h)
    for n in nodes:
        d = h.node(n)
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
    for u, v in _ordered_edges(h):
        lines.append(f"  {q(u)} -> {q(v)};")
    for n in nodes:
        d = h.node(n)
        if d["kind"] == "repeat":
            lines.append(
                f"  {q(n)} -> {q(d['repeats'])} [style=dashed, color={q(COLORS['repeat'])}, "
                f"constraint=false, label={q('repeats')}];"
            )
    lines.append("}")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------- PNG
def layout(h: SemanticHierarchy) -> dict[str, tuple[float, float]]:
    """Top-down tree layout: node id -> (x, depth). Leaves sit at x = 0, 1, 2... in order;
    a parent is centred over its first and last child."""
    pos: dict[str, tuple[float, float]] = {}
    next_x = [0.0]

    def place(n: str, depth: int) -> float:
        kids = h.children(n)
        if not kids:
            x = next_x[0]
            next_x[0] += 1.0
        else:
            xs = [place(c, depth + 1) for c in kids]
            x = (xs[0] + xs[-1]) / 2.0
        pos[n] = (x, float(depth))
        return x

    place("task", 0)
    return pos


@dataclass(frozen=True)
class Drawing:
    """Where everything of the PNG goes, in plot units (y grows upwards, depth downwards).

    ``pos``: node id -> (x, y); ``arcs``: for each repeat, the three control points of the
    quadratic Bézier curve from the repeat to the motion it repeats (bending below the
    boxes); ``xlim``/``ylim``: the plot's limits, which hold every box and every arc whole.
    """

    pos: dict[str, tuple[float, float]]
    arcs: list[tuple[tuple[float, float], tuple[float, float], tuple[float, float]]]
    xlim: tuple[float, float]
    ylim: tuple[float, float]

    def lowest_arc_point(self) -> float:
        """The lowest y any arc reaches (a quadratic Bézier's extreme is at t = 1/2 here)."""
        lows = [0.25 * a[1] + 0.5 * c[1] + 0.25 * b[1] for a, c, b in self.arcs]
        return min(lows, default=self.ylim[1])


def drawing(h: SemanticHierarchy) -> Drawing:
    """The geometry :func:`draw_png` draws: positions, repeat arcs and limits."""
    tree = layout(h)
    pos = {n: (x, -depth) for n, (x, depth) in tree.items()}
    n_leaves = max(1, sum(1 for n in pos if not h.children(n)))
    depth = max(d for _, d in tree.values())
    arcs = []
    for m in h.motions_in_order():
        if m["kind"] != "repeat" or m["repeats"] not in pos:
            continue
        (x0, y0), (x1, y1) = pos[m["id"]], pos[m["repeats"]]
        a, b = (x0, y0 - 0.2), (x1, y1 - 0.2)
        sag = min(ARC_MAX_SAG, ARC_SAG_PER_LEAF * abs(x1 - x0) + 0.2)
        ctrl = ((a[0] + b[0]) / 2.0, min(a[1], b[1]) - 2.0 * sag)
        arcs.append((a, ctrl, b))
    bottom = -(depth + 0.5)
    d = Drawing(pos, arcs, (-0.8, n_leaves - 0.2), (bottom, 0.5))
    low = d.lowest_arc_point() - 0.15  # room for the arrow head and the dash width
    return Drawing(pos, arcs, d.xlim, (min(bottom, low), 0.5))


def draw_png(h: SemanticHierarchy, path: str | Path, *, dpi: int = 120) -> None:
    """Draw the tree as a PNG in the style of the paper's Figure 1 (matplotlib, Agg).

    Blue boxes: task and parts; red boxes: motions; green boxes: repeats (with a dashed
    green arc to the motion they repeat, drawn whole below the boxes); red circles: endpoints.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import FancyArrowPatch
    from matplotlib.path import Path as MplPath

    geo = drawing(h)
    pos = geo.pos
    width = max(6.0, 1.5 * (geo.xlim[1] - geo.xlim[0] - 0.6))
    height = LEVEL_INCHES * (geo.ylim[1] - geo.ylim[0]) + 0.6
    fig = Figure(figsize=(width, height), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ax.set_axis_off()
    ax.set_xlim(*geo.xlim)
    ax.set_ylim(*geo.ylim)
    for u, v in _ordered_edges(h):
        (x0, y0), (x1, y1) = pos[u], pos[v]
        ax.plot([x0, x1], [y0 - 0.18, y1 + 0.18], color="#555555", lw=1.0, zorder=1)
    for n, (x, y) in pos.items():
        d = h.node(n)
        color = COLORS[d["kind"]]
        if d["kind"] == "endpoint":
            ax.plot([x], [y], marker="o", markersize=14, color=color, zorder=3)
            continue
        ax.text(
            x,
            y,
            _box_text(d),
            ha="center",
            va="center",
            fontsize=8,
            color="white",
            zorder=3,
            bbox={"boxstyle": "round,pad=0.4", "facecolor": color, "edgecolor": "none"},
        )
    for a, c, b in geo.arcs:
        curve = MplPath([a, c, b], [MplPath.MOVETO, MplPath.CURVE3, MplPath.CURVE3])
        ax.add_patch(
            FancyArrowPatch(
                path=curve,
                arrowstyle="-|>",
                mutation_scale=10,
                linestyle="--",
                color=COLORS["repeat"],
                zorder=2,
            )
        )
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.02, top=0.98)
    from baxter_tutor.common.files import atomic_write_figure

    atomic_write_figure(path, fig)


# ---------------------------------------------------------------------- terminal
def rich_tree(h: SemanticHierarchy) -> Any:
    """A :class:`rich.tree.Tree` of the hierarchy for the terminal."""
    from rich.markup import escape
    from rich.tree import Tree

    from baxter_tutor.common.text import safe_line

    def text(n: str) -> str:
        d = h.node(n)
        # a label is what someone typed: control and direction characters shown escaped
        kind, label = d["kind"], escape(safe_line(str(d["label"])))
        if kind == "task":
            return f"[bold blue]{label}[/]"
        if kind == "part":
            return f"[blue]{label}[/]"
        if kind == "endpoint":
            return "[red]●[/] [dim]end[/]"
        src = " [dim](demonstrated)[/]" if d["source"] == "demonstration" else ""
        joined = d.get("joined") or []
        more = f" [dim]+ segments {', '.join(map(str, joined))} (continued)[/]" if joined else ""
        span = f"[dim]segment {d['segment_index']}, {d['duration']:.2f} s[/]{more}"
        if kind == "repeat":
            target = h.node(d["repeats"])
            return (
                f"[green]↻ {label}[/] {span}{src} [green]repeats segment "
                f"{target['segment_index']}[/]"
            )
        return f"[red]■ {label}[/] {span}{src}"

    tree = Tree(text("task"))

    def grow(n: str, branch: Any) -> None:
        for c in h.children(n):
            grow(c, branch.add(text(c)))

    grow("task", tree)
    return tree


__all__ = [
    "COLORS",
    "Drawing",
    "draw_png",
    "drawing",
    "layout",
    "ordered_nodes",
    "rich_tree",
    "to_dot",
    "to_graphml",
]
