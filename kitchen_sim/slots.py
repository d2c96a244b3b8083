"""Fixed-shape observations: one slot per possible object instance, by type, with a presence mask.

The named vector (:mod:`kitchen_sim.tasks.model`) has one entry per variable of the kitchen at hand, so
its length differs from layout to layout. For a vectorised deep-RL setup every kitchen must give the
same shape, so :class:`SlotEncoder` writes the named vector into a fixed table: the agent's three
variables, then :data:`SLOT_CAPACITY` slots per object type (in :data:`SLOT_TYPES` order), each with the
same :data:`SLOT_FEATURES`. Instances of a type fill its slots in name order (``Bowl_1`` slot 0,
``Bowl_2`` slot 1; a lone ``Pan`` slot 0); a slot with no object reads all zeros, ``present`` 0. A
feature the object does not have (``isPickedUp`` of a counter) reads 0.

================  ============================================================================
feature           value
================  ============================================================================
``present``       1 if this slot holds an object of this kitchen (0: every feature is 0)
``visible``       1 if in view, within 1.5 m and unoccluded
``distance``      camera to object centre, metres, rounded to 0.25
``bearing``       0 ahead, 1 right, 2 behind, 3 left of the agent
``isPickedUp``    1 while held (pickupable objects)
``parentReceptacle``  type code of what it rests on (0 CounterTop, 1 StoveBurner, 2 Sink, 3 Toaster,
                  4 Fridge), -1 while held (pickupable objects)
``receptacle``    1 if it is a receptacle in this task
``isOpen``        1 while open (openable objects)
================  ============================================================================

Column ``3 + (slot * 8) + feature``; :attr:`SlotEncoder.names` names every column
(``agent.x``, ..., ``Bowl[1].visible``). Capacities cover every stored layout with room to spare; a
kitchen with more instances of a type raises ``ValueError``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from kitchen_sim.dynamics import MAX_DISTANCE
from kitchen_sim.tasks.base import RECEPTACLE_TYPES
from scenes.kitchen_layout import GRID_SIZE, PICKUPABLE_TYPES

__all__ = ["SLOT_CAPACITY", "SLOT_FEATURES", "SLOT_TYPES", "SlotEncoder"]

SLOT_FEATURES = (
    "present",
    "visible",
    "distance",
    "bearing",
    "isPickedUp",
    "parentReceptacle",
    "receptacle",
    "isOpen",
)
#: Slots per object type (the stored layouts have at most 9 counters, 4 burners, 3 of a small type).
SLOT_CAPACITY: Mapping[str, int] = {
    **{kind: 1 if kind == "Pan" else 3 for kind in PICKUPABLE_TYPES},
    "CounterTop": 12,
    "StoveBurner": 4,
    "Fridge": 1,
    "Microwave": 1,
    "Sink": 1,
    "Toaster": 1,
}
SLOT_TYPES: tuple[str, ...] = tuple(SLOT_CAPACITY)
_AGENT = ("agent.x", "agent.y", "agent.rotation")
_FEATURE_RANGE = {
    "present": (0.0, 1.0),
    "visible": (0.0, 1.0),
    "distance": (0.0, MAX_DISTANCE),
    "bearing": (0.0, 3.0),
    "isPickedUp": (0.0, 1.0),
    "parentReceptacle": (-1.0, float(len(RECEPTACLE_TYPES) - 1)),
    "receptacle": (0.0, 1.0),
    "isOpen": (0.0, 1.0),
}


class SlotEncoder:
    """Maps one kitchen's named vector to the fixed slot table (module docstring).

    Args:
        variable_names: the named vector's variables (receptacles coded by type).
        object_types: object name -> type, for every object of the kitchen.
    """

    def __init__(self, variable_names: Sequence[str], object_types: Mapping[str, str]):
        by_type: dict[str, list[str]] = {}
        for name, kind in object_types.items():
            by_type.setdefault(kind, []).append(name)
        slot_of: dict[str, int] = {}
        base = 0
        for kind in SLOT_TYPES:
            members = sorted(by_type.pop(kind, []), key=_instance_number)
            if len(members) > SLOT_CAPACITY[kind]:
                raise ValueError(
                    f"{len(members)} objects of type {kind}: the fixed observation holds {SLOT_CAPACITY[kind]}"
                )
            for j, name in enumerate(members):
                slot_of[name] = base + j
            base += SLOT_CAPACITY[kind]
        if by_type:
            raise ValueError(f"no observation slots for object types {sorted(by_type)}")
        width = len(SLOT_FEATURES)
        position = {name: j for j, name in enumerate(variable_names)}
        source, target = [position[v] for v in _AGENT], [0, 1, 2]
        present = []
        for name, slot in slot_of.items():
            column = len(_AGENT) + slot * width
            present.append(column)
            for f, feature in enumerate(SLOT_FEATURES[1:], start=1):
                j = position.get(f"{name}.{feature}")
                if j is not None:
                    source.append(j)
                    target.append(column + f)
        self._source = np.array(source, dtype=np.int64)
        self._target = np.array(target, dtype=np.int64)
        self._present = np.array(sorted(present), dtype=np.int64)
        self.size = len(_AGENT) + base * width

    @staticmethod
    def names() -> tuple[str, ...]:
        """Name of every column: ``agent.x``, ``agent.y``, ``agent.rotation``, ``<Type>[<slot>].<feature>``."""
        return _AGENT + tuple(
            f"{kind}[{j}].{feature}"
            for kind in SLOT_TYPES
            for j in range(SLOT_CAPACITY[kind])
            for feature in SLOT_FEATURES
        )

    @staticmethod
    def bounds() -> tuple[np.ndarray, np.ndarray]:
        """``(low, high)`` of every column (float32), the same for every kitchen."""
        low = [0.0, 0.0, 0.0] + [_FEATURE_RANGE[f][0] for _ in range(_slots()) for f in SLOT_FEATURES]
        high = [GRID_SIZE - 1.0, GRID_SIZE - 1.0, 3.0]
        high += [_FEATURE_RANGE[f][1] for _ in range(_slots()) for f in SLOT_FEATURES]
        return np.array(low, dtype=np.float32), np.array(high, dtype=np.float32)

    def encode(self, named: np.ndarray) -> np.ndarray:
        """The slot table (float32, a fresh array) of one named vector."""
        out = np.zeros(self.size, dtype=np.float32)
        out[self._target] = named[self._source]
        out[self._present] = 1.0
        return out

    def presence(self) -> np.ndarray:
        """Bool mask over the object slots (``len(SLOT_TYPES)`` capacities summed): which hold an object."""
        mask = np.zeros(_slots(), dtype=bool)
        mask[(self._present - len(_AGENT)) // len(SLOT_FEATURES)] = True
        return mask


def _slots() -> int:
    return sum(SLOT_CAPACITY.values())


def _instance_number(name: str) -> int:
    _, _, number = name.rpartition("_")
    return int(number) if number.isdigit() else 0
