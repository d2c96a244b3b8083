"""Physical constants of the kitchen and the grid <-> metre conventions shared by world and camera.

The grid conventions (16x16 cells of 0.25 m, rotation index 0 north / 1 east / 2 south / 3 west) come
from :mod:`scenes.kitchen_layout`; this module adds heights and the agent's camera. Values follow
AI2-THOR where the dissertation relies on them: a 90 degree field of view, camera horizon 0, a
``visibilityDistance`` of 1.5 m and a ``gridSize`` of 0.25 m.
"""

from __future__ import annotations

import math

from scenes.kitchen_layout import CELL_SIZE, DIRECTIONS, GRID_SIZE

__all__ = [
    "BURNER_HEIGHT",
    "BURNER_RADIUS",
    "CAMERA_HEIGHT",
    "CELL_SIZE",
    "COUNTER_HEIGHT",
    "COUNTER_TOP_THICKNESS",
    "DISTANCE_STEP",
    "FIELD_OF_VIEW",
    "FRIDGE_HEIGHT",
    "FRIDGE_SHELF_HEIGHT",
    "GRID_SIZE",
    "HAND_FORWARD",
    "HAND_HEIGHT",
    "ROOM_SIZE",
    "VISIBILITY_DISTANCE",
    "WALL_HEIGHT",
    "cell_centre",
    "heading",
    "round_distance",
    "yaw",
    "yaw_quaternion",
]

ROOM_SIZE = GRID_SIZE * CELL_SIZE  # 4 m
COUNTER_HEIGHT = 0.9
COUNTER_TOP_THICKNESS = 0.04
BURNER_RADIUS = 0.085
BURNER_HEIGHT = 0.012
WALL_HEIGHT = 2.4
WALL_THICKNESS = 0.1
FRIDGE_HEIGHT = 1.8
#: Top of the shelf inside an openable fridge (seen from the floor in front through the open door).
FRIDGE_SHELF_HEIGHT = 1.1

CAMERA_HEIGHT = 1.5
FIELD_OF_VIEW = 90.0  # degrees, horizontal and vertical (square frames)
VISIBILITY_DISTANCE = 1.5
#: ``distance`` values are rounded to multiples of this step so the state is discrete.
DISTANCE_STEP = 0.25

#: Where a held object floats: this far ahead of the camera and at this height (in view, 0.35 m ahead).
HAND_FORWARD = 0.35
HAND_HEIGHT = 1.2


def cell_centre(x: int, y: int) -> tuple[float, float]:
    """Centre of grid cell ``(x, y)`` in metres."""
    return ((x + 0.5) * CELL_SIZE, (y + 0.5) * CELL_SIZE)


def heading(rotation: int) -> tuple[int, int]:
    """Unit grid step of rotation index ``rotation`` (0 north, 1 east, 2 south, 3 west)."""
    return DIRECTIONS[rotation % 4]


def yaw(rotation: int) -> float:
    """World yaw (radians, counter-clockwise from +x) of rotation index ``rotation``."""
    return math.pi / 2 - (rotation % 4) * math.pi / 2


def yaw_quaternion(angle: float) -> tuple[float, float, float, float]:
    """PyBullet quaternion ``(x, y, z, w)`` of a rotation by ``angle`` radians about the vertical axis."""
    return (0.0, 0.0, math.sin(angle / 2), math.cos(angle / 2))


def round_distance(distance: float, step: float = DISTANCE_STEP) -> float:
    """Round half up to a multiple of ``step`` (0.25 m by default): 0.12 -> 0.0, 0.13 -> 0.25."""
    return math.floor(distance / step + 0.5) * step
