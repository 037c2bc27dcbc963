"""The semantic hierarchy as a Textual ``Tree`` that grows while the expert answers.

The tree is rebuilt from the hierarchy's graph after every change (it has tens of nodes, so
this is instant) and the node of the motion being discussed is highlighted: the cursor is
moved onto it and it is drawn in reverse video.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from rich.text import Text
from textual.widgets import Tree

#: Colours after the paper's Figure 1: tasks and parts blue, motions red, repeats green.
KIND_STYLE = {
    "task": "bold blue",
    "part": "blue",
    "motion": "red",
    "endpoint": "dim red",
    "repeat": "green",
    "pending": "bold yellow",
}
KIND_MARK = {
    "task": "■",
    "part": "■",
    "motion": "▣",
    "endpoint": "●",
    "repeat": "▣",
    "pending": "…",
}


@dataclass
class TreeItem:
    """A plain node of the picture: what the widget needs from any hierarchy."""

    key: str
    kind: str
    text: str
    segment_index: int | None = None
    label: str | None = None
    children: list[TreeItem] = field(default_factory=list)


def _node_text(d: dict[str, Any]) -> str:
    kind, label = d.get("kind", ""), str(d.get("label", ""))
    if kind in ("task", "part"):
        return label
    if kind == "endpoint":
        return "end" if d.get("pose") is not None else "end (not reached yet)"
    demo = ", demo" if d.get("source") == "demonstration" else ""
    span = f"seg {d.get('segment_index')}, {float(d.get('duration', 0.0)):.1f} s{demo}"
    if kind == "repeat":
        return f"↻ {label}  ({span}, repeat)"
    return f"{label}  ({span})"


def items_from_hierarchy(hierarchy: Any, pending_segment: int | None = None) -> TreeItem | None:
    """Walk a :class:`baxter_tutor.dialogue.hierarchy.SemanticHierarchy` (``node``/``children``)
    into :class:`TreeItem` nodes, children in the hierarchy's order. With ``pending_segment``,
    a placeholder for the segment under discussion is added to the part being filled (the
    last part with a subtask), so the tree shows where the next answer will go."""
    if hierarchy is None:
        return None

    def build(node_id: str) -> TreeItem:
        d = hierarchy.node(node_id)
        seg = d.get("segment_index")
        item = TreeItem(
            key=node_id,
            kind=str(d.get("kind")),
            text=_node_text(d),
            segment_index=None if seg is None else int(seg),
            label=d.get("label"),
        )
        item.children = [build(c) for c in hierarchy.children(node_id)]
        return item

    root = build("task")
    if pending_segment is not None and root.children:
        if any(c.segment_index == pending_segment for p in root.children for c in p.children):
            return root
        target = root.children[0]
        for part in root.children:
            if any(c.kind in ("motion", "repeat") for c in part.children):
                target = part
        placeholder = TreeItem(
            key=f"pending:{pending_segment}",
            kind="pending",
            text=f"? seg {pending_segment} (asking)",
            segment_index=pending_segment,
        )
        at = len(target.children)
        if target.children and target.children[-1].kind == "endpoint":
            at -= 1
        target.children.insert(at, placeholder)
    return root


class SemanticTree(Tree[str]):
    """The hierarchy, live. ``current`` is the key of the highlighted node (or None)."""

    DEFAULT_CSS = """
    SemanticTree { border: round $accent; padding: 0 1; }
    """

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__("(no task yet)", id=id)
        self.border_title = "semantic tree"
        self.show_root = True
        self.current: str | None = None
        self._signature: object = None
        self._items: TreeItem | None = None

    def show_items(self, root: TreeItem | None, current_segment: int | None = None) -> None:
        """Rebuild from ``root`` and highlight the node of ``current_segment`` (UI thread)."""
        self._items = root
        if root is None:
            self.clear()
            return
        target = _find_segment(root, current_segment)
        self.current = target.key if target is not None else None
        self.clear()
        self.root.set_label(self._label(root))
        self.root.data = root.key
        self._add(self.root, root)
        self.root.expand_all()
        if self.current is not None:
            for node in _walk(self.root):
                if node.data == self.current:
                    self.move_cursor(node)
                    break

    def show_hierarchy(
        self, hierarchy: Any, current_segment: int | None = None, *, pending: bool = False
    ) -> None:
        """:func:`items_from_hierarchy` then :meth:`show_items`; ``pending`` adds the
        placeholder of ``current_segment`` (the segment being asked about)."""
        items = items_from_hierarchy(hierarchy, current_segment if pending else None)
        self.show_items(items, current_segment)

    def _label(self, item: TreeItem) -> Text:
        style = KIND_STYLE.get(item.kind, "")
        if item.key == self.current:
            style = f"{style} reverse"
        mark = KIND_MARK.get(item.kind, "·")
        return Text(f"{mark} {item.text}", style=style)

    def _add(self, parent: Any, item: TreeItem) -> None:
        for child in item.children:
            if child.children:
                node = parent.add(self._label(child), data=child.key, expand=True)
                self._add(node, child)
            else:
                parent.add_leaf(self._label(child), data=child.key)

    def labels(self) -> list[str]:
        """Plain text of every node, depth first (tests read it)."""
        out: list[str] = []

        def rec(item: TreeItem | None) -> None:
            if item is None:
                return
            out.append(item.text)
            for c in item.children:
                rec(c)

        rec(self._items)
        return out


def _walk(node: Any):
    yield node
    for child in node.children:
        yield from _walk(child)


def _find_segment(root: TreeItem, segment: int | None) -> TreeItem | None:
    if segment is None:
        return None
    stack = [root]
    found = None
    while stack:
        item = stack.pop(0)
        if item.segment_index == segment and item.kind in ("motion", "repeat", "pending"):
            found = item
        stack[0:0] = item.children
    return found
