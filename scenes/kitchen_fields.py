"""Checked readers for the fields of a kitchen layout document, each raising :class:`InvalidLayoutError`.

Split out of :mod:`scenes.kitchen_layout` so that the parts (:mod:`scenes.kitchen_parts`) and the
document as a whole (:mod:`scenes.kitchen_document`) read their fields with the same checks and the
same messages. ``what`` always names the field in the message (``units[2].facing``). These are the
kitchen modules' own helpers, not an API.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from scenes.errors import InvalidLayoutError
from scenes.kitchen_grid import Rect


def _check_facing(value: int, what: str) -> None:
    if value not in (0, 1, 2, 3):
        raise InvalidLayoutError(f"{what} must be 0 (north), 1 (east), 2 (south) or 3 (west), not {value!r}")


def _expect_keys(doc: Mapping, required: set[str], optional: set[str], what: str) -> None:
    missing = sorted(required - set(doc))
    if missing:
        raise InvalidLayoutError(f"{what}: missing field {missing[0]!r}")
    unknown = sorted(set(doc) - required - optional)
    if unknown:
        raise InvalidLayoutError(f"{what}: unknown field {unknown[0]!r}")


def _entries(doc: Mapping, key: str, required: set[str], optional: set[str]) -> Iterable[Mapping]:
    value = doc.get(key, [])
    if not isinstance(value, list):
        raise InvalidLayoutError(f"{key!r} must be a list")
    for i, entry in enumerate(value):
        if not isinstance(entry, Mapping):
            raise InvalidLayoutError(f"{key}[{i}] must be an object")
        _expect_keys(entry, required, optional, f"{key}[{i}]")
        yield entry


def _int(value: Any, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise InvalidLayoutError(f"{what} must be an integer, not {value!r}")
    return value


def _str(value: Any, what: str) -> str:
    if not isinstance(value, str):
        raise InvalidLayoutError(f"{what} must be a string, not {value!r}")
    return value


def _bool(value: Any, what: str) -> bool:
    if not isinstance(value, bool):
        raise InvalidLayoutError(f"{what} must be true or false, not {value!r}")
    return value


def _cell(value: Any, what: str) -> tuple[int, int]:
    if not isinstance(value, list) or len(value) != 2:
        raise InvalidLayoutError(f"{what} must be [x, y], not {value!r}")
    return (_int(value[0], f"{what}[0]"), _int(value[1], f"{what}[1]"))


def _rect(entry: Mapping, what: str) -> Rect:
    value = entry["rect"]
    if not isinstance(value, list) or len(value) != 4:
        raise InvalidLayoutError(f"{what}.rect must be [x, y, w, h], not {value!r}")
    x, y, w, h = (_int(v, f"{what}.rect") for v in value)
    if w < 1 or h < 1:
        raise InvalidLayoutError(f"{what}.rect has width/height {w}x{h}; both must be at least 1")
    return Rect(x, y, w, h)
