"""Hand-made kitchens shared by the scenes and kitchen_sim tests, written as plain values.

:func:`kitchen` turns rectangles, units, objects and a start pose into a layout document — the format of
the stored layout files — and reads it with :meth:`KitchenLayout.from_dict`, so every hand-made kitchen
is checked by the same path a stored one is. The pieces several tests build their kitchens from are
named here once.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from scenes.kitchen_layout import CELL_SIZE, FORMAT, FORMAT_VERSION, GRID_SIZE, KitchenLayout

Box = tuple[int, int, int, int]
"""A rectangle of cells ``(x, y, w, h)``."""
Placed = tuple[str, Box, int]
"""A floor unit or counter appliance: ``(type, rectangle, facing)``."""

#: The counter along the north wall, two cells deep.
NORTH_COUNTER: Box = (0, 14, 16, 2)
#: A 2x2 stove against the east wall, its front facing west.
EAST_STOVE: Placed = ("Stove", (14, 6, 2, 2), 3)
#: Four counters walling in the floor cells (3..4, 3..4): an agent started at (3, 3) reaches nothing else.
BOX: tuple[Box, ...] = ((2, 2, 4, 1), (2, 5, 4, 1), (2, 3, 1, 2), (5, 3, 1, 2))

_HEADER = {"format": FORMAT, "version": FORMAT_VERSION, "grid_size": GRID_SIZE, "cell_size": CELL_SIZE}


def _counters(counters: Sequence[Box], islands: Sequence[Box]) -> list[tuple[Box, bool]]:
    return [(r, False) for r in counters] + [(r, True) for r in islands]


def _placed(entries: Sequence[Placed]) -> list[dict[str, Any]]:
    return [{"type": kind, "rect": list(rect), "facing": facing} for kind, rect, facing in entries]


def kitchen(
    counters: Sequence[Box],
    units: Sequence[Placed],
    objects: Sequence[tuple[str, tuple[int, int]]],
    agent: tuple[int, int, int],
    appliances: Sequence[Placed] = (),
    islands: Sequence[Box] = (),
    name: str = "",
) -> KitchenLayout:
    """A validated kitchen: ``counters`` then ``islands`` (in that order), floor ``units`` and counter
    ``appliances`` as ``(type, rect, facing)``, ``objects`` as ``(type, (x, y))``, the agent's start as
    ``(x, y, rotation)``."""
    document = {
        **_HEADER,
        "name": name,
        "counters": [{"rect": list(r), "island": island} for r, island in _counters(counters, islands)],
        "units": _placed(units),
        "counter_appliances": _placed(appliances),
        "objects": [{"type": kind, "cell": list(cell)} for kind, cell in objects],
        "agent": dict(zip(("x", "y", "rotation"), agent)),
    }
    return KitchenLayout.from_dict(document)
