"""Editing JSON documents by path, for the layout-file property tests of both samplers."""

from __future__ import annotations

import copy
from typing import Any

Path = tuple[Any, ...]
DROP = object()
"""Pass as ``value`` to :func:`put` to remove the node instead of replacing it."""


def nodes(doc: Any, path: Path = ()) -> list[Path]:
    """Every path below the root of a JSON document (dict keys and list indices)."""
    found = []
    children = doc.items() if isinstance(doc, dict) else enumerate(doc) if isinstance(doc, list) else ()
    for key, value in children:
        found.append((*path, key))
        found += nodes(value, (*path, key))
    return found


def get(doc: Any, path: Path) -> Any:
    for key in path:
        doc = doc[key]
    return doc


def put(doc: Any, path: Path, value: Any) -> Any:
    """A deep copy of ``doc`` with the node at ``path`` replaced (``value=DROP`` removes it)."""
    doc = copy.deepcopy(doc)
    parent = get(doc, path[:-1])
    if value is DROP:
        del parent[path[-1]]
    else:
        parent[path[-1]] = value
    return doc


def apply_edits(doc: Any, edits: list[tuple[int, bool, Any]]) -> Any:
    """Apply ``(pick, remove, value)`` edits in turn: the node ``pick`` (modulo the node count) of the
    document so far is removed or replaced by ``value``."""
    for pick, remove, value in edits:
        paths = nodes(doc)
        if not paths:
            break
        doc = put(doc, paths[pick % len(paths)], DROP if remove else value)
    return doc
