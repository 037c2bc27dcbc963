"""The JSON Schema of ``hierarchy.json`` and the sentences its violations are reported in.

Why a schema: the file is read back by ``resume``, ``tree``, ``export`` and the novice
sessions, and may have been edited by hand. Which fields each node kind needs, and of which
type, is data; :mod:`jsonschema` checks it, and :func:`describe` turns its first error into the
same plain sentence a person can act on ("motion node 'motion:3' is missing attribute
'label'"). What a schema cannot say (edges between known nodes, one tree rooted at the task,
which kind hangs under which, repeat links) is checked on the graph in
:meth:`SemanticHierarchy.from_json <baxter_tutor.dialogue.hierarchy.SemanticHierarchy.from_json>`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import jsonschema

SCHEMA_VERSION = 1
NODE_KINDS: tuple[str, ...] = ("task", "part", "motion", "repeat", "endpoint")
SOURCES: tuple[str, ...] = ("learned", "demonstration")

_STR = {"type": "string"}
_INT = {"type": "integer"}
_NUM = {"type": "number"}
_POSE = {"type": "array", "items": _NUM}
_SUBTASK: dict[str, Any] = {
    "label": _STR,
    "part": _STR,
    "segment_index": _INT,
    "source": {"enum": list(SOURCES)},
    "start": _NUM,
    "end": _NUM,
    "duration": _NUM,
    "description": _STR,
    "joints_moving": {"type": "array", "items": _STR},
    "trajectory_file": _STR,
    "start_pose": _POSE,
    "end_pose": _POSE,
}
#: Optional attributes of motion and repeat nodes.
_SUBTASK_OPTIONAL: dict[str, Any] = {
    "recording": {"type": ["string", "null"]},
    "joined": {"type": "array", "items": _INT},
}
#: Required attributes (and their JSON Schema) of every node kind.
REQUIRED_ATTRS: dict[str, dict[str, Any]] = {
    "task": {"label": _STR},
    "part": {"label": _STR, "index": _INT},
    "endpoint": {"label": _STR, "part": _STR, "pose": {"type": ["array", "null"], "items": _NUM}},
    "motion": dict(_SUBTASK),
    "repeat": {**_SUBTASK, "repeats": _STR},
}


def _kind_rule(kind: str) -> dict[str, Any]:
    props = dict(REQUIRED_ATTRS[kind])
    if kind in ("motion", "repeat"):
        props.update(_SUBTASK_OPTIONAL)
    return {
        "if": {"properties": {"kind": {"const": kind}}, "required": ["kind"]},
        "then": {"required": list(REQUIRED_ATTRS[kind]), "properties": props},
    }


#: ``hierarchy.json`` (node-link JSON as networkx writes it, plus ``schema_version``).
HIERARCHY_SCHEMA: dict[str, Any] = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "type": "object",
    "required": ["schema_version", "nodes", "edges", "graph"],
    "properties": {
        "schema_version": {"const": SCHEMA_VERSION},
        "graph": {
            "type": "object",
            "required": ["task", "parts", "discarded", "skipped"],
            "properties": {
                "task": _STR,
                "parts": {"type": "array", "items": _STR},
                "discarded": {"type": "array", "items": _INT},
                "skipped": {"type": "array", "items": _INT},
            },
        },
        "nodes": {
            "type": "array",
            "items": {
                "type": "object",
                "required": ["id", "kind"],
                "properties": {"id": _STR, "kind": {"enum": list(NODE_KINDS)}},
                "allOf": [_kind_rule(k) for k in NODE_KINDS],
            },
        },
        "edges": {
            "type": "array",
            "items": {"type": "object", "required": ["source", "target"]},
        },
    },
}

_VALIDATOR = jsonschema.Draft202012Validator(HIERARCHY_SCHEMA)
_TYPE_NAMES = {"string": "text", "integer": "an integer", "number": "a number", "array": "a list"}


def _expected(schema: Any) -> str:
    if not isinstance(schema, Mapping):
        return "something else"
    if "enum" in schema:
        return "one of " + ", ".join(repr(v) for v in schema["enum"])
    types = schema.get("type")
    names = [types] if isinstance(types, str) else list(types or [])
    return " or ".join(_TYPE_NAMES.get(t, t) for t in names)


def _node_label(data: Mapping[str, Any], i: int) -> tuple[str, Any]:
    node = data["nodes"][i]
    nid = node.get("id") if isinstance(node, Mapping) else None
    kind = node.get("kind") if isinstance(node, Mapping) else None
    return (f"node #{i}" if not isinstance(nid, str) else f"{kind} node {nid!r}"), kind


def describe(error: jsonschema.ValidationError, data: Mapping[str, Any]) -> str:
    """One plain sentence for a schema violation of ``data``: what is wrong, and where."""
    path = list(error.absolute_path)
    if not path:
        if error.validator == "required":
            return "the hierarchy needs 'nodes' and 'edges' lists and a 'graph' object"
        return "the hierarchy is not a JSON object"
    top = path[0]
    if top in ("nodes", "edges") and len(path) == 1:
        return "the hierarchy needs 'nodes' and 'edges' lists"
    if top == "graph":
        if len(path) == 1:
            if error.validator == "required":
                missing = error.message.split("'")[1]
                return f"graph attribute {missing!r} is missing"
            return "the hierarchy needs a 'graph' object"
        return f"graph attribute {path[1]!r} should be {_expected(error.schema)}"
    if top == "edges":
        return f"edge #{path[1]} needs a 'source' and a 'target'"
    what, kind = _node_label(data, int(path[1]))
    if len(path) == 2:
        if error.validator == "required":
            attr = error.message.split("'")[1]
            if attr == "id":
                return f"node #{path[1]} has no string 'id'"
            return f"{what} is missing attribute {attr!r}"
        return f"node #{path[1]} is not an object"
    attr = str(path[2])
    if attr == "kind":
        return f"{what} has unknown kind {kind!r} (known: {', '.join(NODE_KINDS)})"
    if attr == "id":
        return f"node #{path[1]} has no string 'id'"
    return f"{what}: attribute {attr!r} has the wrong type (it should be {_expected(error.schema)})"


def _order(error: jsonschema.ValidationError) -> list[tuple[int, int, str]]:
    return [(0, p, "") if isinstance(p, int) else (1, 0, str(p)) for p in error.absolute_path]


def first_error(data: Any) -> str | None:
    """The sentence for the first schema violation of ``data`` (in document order), or None."""
    errors = sorted(
        _VALIDATOR.iter_errors(data), key=lambda e: (len(e.absolute_path) > 0, _order(e))
    )
    return describe(errors[0], data) if errors else None


__all__ = [
    "HIERARCHY_SCHEMA",
    "NODE_KINDS",
    "REQUIRED_ATTRS",
    "SCHEMA_VERSION",
    "SOURCES",
    "describe",
    "first_error",
]
