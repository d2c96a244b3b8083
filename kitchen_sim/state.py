"""The kitchen's discrete state and actions.

A :class:`KitchenState` is everything that can change in a kitchen, as small integers, so it can key a
Q-table, a graph node or a cache:

- ``x``, ``y``: the agent's grid cell; ``rotation``: 0 north, 1 east, 2 south, 3 west;
- ``held``: index of the held object in the world's ``pickupables`` (``-1`` when the hand is empty);
- ``placements``: for every pickupable object (same order), ``(receptacle index, slot index)`` of where
  it rests, ``(-1, -1)`` while it is held. Receptacles are numbered in the world's ``receptacles``
  order (``CounterTop_1, ..., StoveBurner_1, ...``; a task may add ``Fridge``, ``Sink`` or ``Toaster``);
  a receptacle's slots are its free counter cells (one slot per burner);
- ``opened``: for every openable object of the world's ``openables`` (a Fridge when a task makes it a
  receptacle), 1 if it is open, else 0; empty when the world has none.

Given the layout, the state fixes every pose (settled poses are cached per slot), hence every metadata
value and every frame.
"""

from __future__ import annotations

import operator
from enum import IntEnum
from typing import NamedTuple

__all__ = [
    "ACTION_NAMES",
    "APPLIANCE_RECEPTACLES",
    "BASE_ACTIONS",
    "EMPTY_HAND",
    "HELD",
    "Action",
    "KitchenState",
    "parse_action",
    "tie_break_order",
]

EMPTY_HAND = -1
HELD = (-1, -1)
#: Appliances a task may have built as receptacles (CounterTop and StoveBurner always are).
APPLIANCE_RECEPTACLES = ("Fridge", "Sink", "Toaster")


class Action(IntEnum):
    """The dissertation's five AI2-THOR actions, in this order, then the ones some tasks add.

    Names are AI2-THOR's action strings. Every task's action space starts with the first five, so an
    action index means the same in every task (options carry their primitive actions across tasks).
    The first three follow the suite-wide convention (``docs/conventions.md``), Minigrid's numbering:
    0 turn left, 1 turn right, 2 forward -- the same indices as the grid suite.
    """

    RotateLeft = 0
    RotateRight = 1
    MoveAhead = 2
    PickupObject = 3
    PutObject = 4
    OpenObject = 5
    CloseObject = 6


#: The dissertation's actions (every task has them, as its first five).
BASE_ACTIONS: tuple[Action, ...] = tuple(Action)[:5]
ACTION_NAMES: tuple[str, ...] = tuple(a.name for a in Action)


def tie_break_order(n_actions: int) -> tuple[int, ...]:
    """Action preference among equally short paths: ``RotateRight`` before ``RotateLeft``, then by index.

    The kitchen's actions were renumbered to the suites' shared convention (0 left, 1 right, 2 forward;
    ``docs/conventions.md``); before, ``RotateRight`` was 0 and won ties such as a half turn. Preferring
    it keeps every option policy and every shortest plan exactly what it was.
    """
    first = (int(Action.RotateRight), int(Action.RotateLeft))
    return first + tuple(a for a in range(n_actions) if a not in first)


def parse_action(action: object, actions: tuple[Action, ...]) -> int:
    """Index into ``actions`` of an action given as its index, an :class:`Action` or its THOR string.

    Raises ``ValueError`` naming the accepted values otherwise (booleans and non-integral numbers too).
    """
    if isinstance(action, str):
        for i, member in enumerate(actions):
            if member.name == action:
                return i
    elif isinstance(action, Action):
        if action in actions:
            return actions.index(action)
    elif not isinstance(action, bool):
        try:
            index = operator.index(action)  # ints and numpy integers; 2.7 and "2" are not action 2
        except TypeError:
            index = -1
        if 0 <= index < len(actions):
            return index
    names = ", ".join(f"{i} {a.name}" for i, a in enumerate(actions))
    raise ValueError(f"action must be an index, Action or THOR action string of ({names}), not {action!r}")


class KitchenState(NamedTuple):
    """Agent pose, held object, where every pickupable object rests, which openables are open (hashable)."""

    x: int
    y: int
    rotation: int
    held: int
    placements: tuple[tuple[int, int], ...]
    opened: tuple[int, ...] = ()
