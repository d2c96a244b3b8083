"""What a kitchen layout is made of: the object types and one small dataclass per kind of part.

Counters, floor units, counter appliances, small objects and the agent start, each frozen, each placed
on the grid of :mod:`scenes.kitchen_grid`. Split out of :mod:`scenes.kitchen_layout` so samplers and
the simulator can name the parts without the layout's validation and file format; the rules about how
the parts may be combined stay with :class:`scenes.kitchen_layout.KitchenLayout`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, Self

from scenes.errors import InvalidLayoutError
from scenes.kitchen_fields import _check_facing, _int, _rect, _str
from scenes.kitchen_grid import Rect

__all__ = [
    "COUNTER_APPLIANCE_TYPES",
    "PICKUPABLE_TYPES",
    "UNIT_TYPES",
    "AgentStart",
    "Counter",
    "CounterAppliance",
    "FloorUnit",
    "SmallObject",
]

#: Small objects of the dissertation's Table 4.2 that the agent can pick up.
PICKUPABLE_TYPES = ("Apple", "Bowl", "Bread", "Cup", "Egg", "Fork", "Mug", "Pan", "Plate", "Pot", "Spoon")
#: Floor-standing units (block movement).
UNIT_TYPES = ("Fridge", "Stove", "Sink")
#: Appliances standing on counters.
COUNTER_APPLIANCE_TYPES = ("Microwave", "Toaster")


@dataclass(frozen=True)
class Counter:
    """A rectangle of counter: one ``CounterTop`` instance."""

    rect: Rect
    island: bool = False


@dataclass(frozen=True)
class _Appliance:
    """An appliance of a known type on a block of cells, its front facing side ``facing`` (0..3).

    Floor units and counter appliances are stored, read and checked alike; they differ in their types and
    in where they may stand (:meth:`KitchenLayout.validate`).
    """

    TYPES: ClassVar[tuple[str, ...]] = ()

    type: str
    rect: Rect
    facing: int

    def to_dict(self) -> dict[str, Any]:
        return {"type": self.type, "rect": self.rect.to_list(), "facing": self.facing}

    @classmethod
    def from_entry(cls, entry: Mapping, what: str) -> Self:
        """One entry of a layout document, ``what`` naming it in messages (``units[2]``)."""
        return cls(
            _str(entry["type"], f"{what}.type"), _rect(entry, what), _int(entry["facing"], f"{what}.facing")
        )

    def checked(self, what: str) -> str:
        """Check the type and facing index; return how messages name the appliance (``units[2] (Sink)``)."""
        if self.type not in self.TYPES:
            raise InvalidLayoutError(f"{what}: unknown type {self.type!r} (known: {', '.join(self.TYPES)})")
        named = f"{what} ({self.type})"
        _check_facing(self.facing, named)
        return named


@dataclass(frozen=True)
class FloorUnit(_Appliance):
    """A floor-standing appliance (Fridge, Stove, Sink); ``facing`` is the side its front faces."""

    TYPES: ClassVar[tuple[str, ...]] = UNIT_TYPES


@dataclass(frozen=True)
class CounterAppliance(_Appliance):
    """An appliance standing on counter cells (Microwave, Toaster)."""

    TYPES: ClassVar[tuple[str, ...]] = COUNTER_APPLIANCE_TYPES


@dataclass(frozen=True)
class SmallObject:
    """A pickupable object resting on the counter cell ``cell``."""

    type: str
    cell: tuple[int, int]


@dataclass(frozen=True)
class AgentStart:
    """Grid cell and rotation index (0 north, 1 east, 2 south, 3 west)."""

    x: int
    y: int
    rotation: int
