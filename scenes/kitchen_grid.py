"""The kitchen grid itself: its size, the metres per cell, the four directions and :class:`Rect`.

Split out of :mod:`scenes.kitchen_layout` because everything about a kitchen is placed on this grid:
the layout's parts, the document readers and the simulator's geometry all need it, and none of them
needs the layout. Coordinates and rotation indices are as the :mod:`scenes.kitchen_layout` docstring
describes (cell ``(x, y)`` is 0.25 m square, ``x`` grows east, ``y`` north; 0 north, 1 east, 2 south,
3 west).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CELL_SIZE", "DIRECTIONS", "GRID_SIZE", "Rect"]

GRID_SIZE = 16
CELL_SIZE = 0.25

#: Unit step (dx, dy) of each rotation / facing index: 0 north, 1 east, 2 south, 3 west.
DIRECTIONS: tuple[tuple[int, int], ...] = ((0, 1), (1, 0), (0, -1), (-1, 0))


@dataclass(frozen=True)
class Rect:
    """An axis-aligned block of cells: columns ``x..x+w-1``, rows ``y..y+h-1``."""

    x: int
    y: int
    w: int
    h: int

    def cells(self) -> tuple[tuple[int, int], ...]:
        """The covered cells, sorted by ``(y, x)`` (row-major, south to north)."""
        return tuple(
            (cx, cy) for cy in range(self.y, self.y + self.h) for cx in range(self.x, self.x + self.w)
        )

    def contains(self, cell: tuple[int, int]) -> bool:
        return self.x <= cell[0] < self.x + self.w and self.y <= cell[1] < self.y + self.h

    def inside_grid(self, size: int = GRID_SIZE) -> bool:
        return (
            self.w >= 1
            and self.h >= 1
            and self.x >= 0
            and self.y >= 0
            and self.x + self.w <= size
            and (self.y + self.h <= size)
        )

    def centre(self) -> tuple[float, float]:
        """Centre in metres."""
        return ((self.x + self.w / 2) * CELL_SIZE, (self.y + self.h / 2) * CELL_SIZE)

    def to_list(self) -> list[int]:
        return [self.x, self.y, self.w, self.h]
