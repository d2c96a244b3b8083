"""The versioned kitchen layout file format: its name and version, reading a document, writing the text.

Split out of :mod:`scenes.kitchen_layout` so the file format sits in one place apart from the layout's
geometry and validation: :func:`read_document` turns a parsed JSON document into the parts a
:class:`scenes.kitchen_layout.KitchenLayout` is built from (which then validates them), and
:func:`document_text` writes a document as stable, diff-friendly text.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

from scenes.errors import InvalidLayoutError
from scenes.kitchen_fields import _bool, _cell, _entries, _expect_keys, _int, _rect, _str
from scenes.kitchen_grid import CELL_SIZE, GRID_SIZE
from scenes.kitchen_parts import AgentStart, Counter, CounterAppliance, FloorUnit, SmallObject

__all__ = ["FORMAT", "FORMAT_VERSION", "LayoutParts", "document_text", "read_document"]

FORMAT = "factored-skills.kitchen-layout"
FORMAT_VERSION = 1

#: A layout's fields in constructor order: counters, units, counter appliances, objects, agent, name.
LayoutParts = tuple[
    tuple[Counter, ...],
    tuple[FloorUnit, ...],
    tuple[CounterAppliance, ...],
    tuple[SmallObject, ...],
    AgentStart,
    str,
]


def document_text(doc: dict[str, Any]) -> str:
    """Stable, diff-friendly JSON text (one line per entry, newline at the end)."""
    lines = ["{"]
    items = list(doc.items())
    for i, (key, value) in enumerate(items):
        comma = "," if i < len(items) - 1 else ""
        if isinstance(value, list) and value:
            lines.append(f"  {json.dumps(key)}: [")
            for j, entry in enumerate(value):
                lines.append(f"    {json.dumps(entry)}{',' if j < len(value) - 1 else ''}")
            lines.append(f"  ]{comma}")
        else:
            lines.append(f"  {json.dumps(key)}: {json.dumps(value)}{comma}")
    lines.append("}")
    return "\n".join(lines) + "\n"


def read_document(doc: Any) -> LayoutParts:
    """The parts a layout document holds; raise :class:`InvalidLayoutError` naming the problem.

    Only the document is checked here (fields, types, format and version); how the parts fit together is
    checked by :meth:`scenes.kitchen_layout.KitchenLayout.validate`.
    """
    if not isinstance(doc, Mapping):
        raise InvalidLayoutError(f"a kitchen layout must be a JSON object, not {type(doc).__name__}")
    _expect_keys(
        doc,
        {"format", "version", "grid_size", "cell_size", "counters", "units", "objects", "agent"},
        {"name", "counter_appliances"},
        "layout",
    )
    if doc["format"] != FORMAT:
        raise InvalidLayoutError(f"'format' is {doc['format']!r}, expected {FORMAT!r}")
    if type(doc["version"]) is not int or doc["version"] != FORMAT_VERSION:  # not true, not 1.0
        raise InvalidLayoutError(
            f"unsupported layout version {doc['version']!r} (this code reads {FORMAT_VERSION})"
        )
    if type(doc["grid_size"]) is not int or doc["grid_size"] != GRID_SIZE or doc["cell_size"] != CELL_SIZE:
        raise InvalidLayoutError(
            f"grid {doc['grid_size']!r} x {doc['cell_size']!r} m is not the supported "
            f"{GRID_SIZE} x {CELL_SIZE} m"
        )
    name = doc.get("name", "")
    if not isinstance(name, str):
        raise InvalidLayoutError("'name' must be a string")

    counters = tuple(
        Counter(_rect(e, f"counters[{i}]"), _bool(e.get("island", False), f"counters[{i}].island"))
        for i, e in enumerate(_entries(doc, "counters", {"rect"}, {"island"}))
    )
    units = tuple(
        FloorUnit.from_entry(e, f"units[{i}]")
        for i, e in enumerate(_entries(doc, "units", {"type", "rect", "facing"}, set()))
    )
    appliances = tuple(
        CounterAppliance.from_entry(e, f"counter_appliances[{i}]")
        for i, e in enumerate(_entries(doc, "counter_appliances", {"type", "rect", "facing"}, set()))
    )
    objects = tuple(
        SmallObject(_str(e["type"], f"objects[{i}].type"), _cell(e["cell"], f"objects[{i}].cell"))
        for i, e in enumerate(_entries(doc, "objects", {"type", "cell"}, set()))
    )
    agent_doc = doc["agent"]
    if not isinstance(agent_doc, Mapping):
        raise InvalidLayoutError("'agent' must be an object with x, y, rotation")
    _expect_keys(agent_doc, {"x", "y", "rotation"}, set(), "agent")
    agent = AgentStart(
        _int(agent_doc["x"], "agent.x"),
        _int(agent_doc["y"], "agent.y"),
        _int(agent_doc["rotation"], "agent.rotation"),
    )
    return counters, units, appliances, objects, agent, name
