"""The kitchen's furniture as PyBullet bodies: room, counters, floor units and counter appliances.

Each function creates its bodies in the order :func:`kitchen_sim.build.build_scene` has always used
(body ids, hence ray-test answers, depend on it) and returns the metadata objects it made. Which
appliances are receptacles is the task's choice (``receptacles``): the dissertation's pan task has only
CounterTop and StoveBurner, so the Sink is scenery, the Toaster a box and the Fridge a solid box there.
As a receptacle the Sink takes objects on its basin, the Toaster in its top slot and the Fridge on a
shelf behind a door that ``OpenObject`` swings open (the Fridge is then built hollow, the door its own
body).
"""

from __future__ import annotations

from collections.abc import Collection

import numpy as np

from kitchen_sim.appearance import colour
from kitchen_sim.bodies import (
    Builder,
    Door,
    SceneObject,
    Slot,
    Visuals,
    front_axes,
    object_id,
    oriented_half,
    rect_box,
    sample_points,
)
from kitchen_sim.bullet import p
from kitchen_sim.geometry import (
    BURNER_HEIGHT,
    BURNER_RADIUS,
    CELL_SIZE,
    COUNTER_HEIGHT,
    COUNTER_TOP_THICKNESS,
    FRIDGE_HEIGHT,
    FRIDGE_SHELF_HEIGHT,
    ROOM_SIZE,
    WALL_HEIGHT,
    WALL_THICKNESS,
    cell_centre,
    yaw,
    yaw_quaternion,
)
from scenes.kitchen_layout import FloorUnit, KitchenLayout

__all__ = [
    "build_counter_appliances",
    "build_counters",
    "build_floor_units",
    "build_room",
]

_SEAM = 0.004  # visual gap between neighbouring units, so their edges read in frames
_MICROWAVE = (0.46, 0.22, 0.27)  # along the wall, depth, height
_TOASTER = (0.2, 0.12, 0.17)
_PUT_HEIGHT = COUNTER_HEIGHT
_TOP_DZ = COUNTER_HEIGHT / 2 - COUNTER_TOP_THICKNESS / 2
_ZERO = (0.0, 0.0, 0.0)
_WALL = 0.03  # fridge shell thickness
_DOOR = 0.04  # fridge door thickness


def build_room(b: Builder) -> int:
    """Floor and walls (one body), backsplash band, and the ceiling (its own body); returns the ceiling."""
    client = b.client
    zero = _ZERO
    half_room = ROOM_SIZE / 2
    room_visuals = Visuals()
    room_collision_halves, room_collision_offsets = [], []
    floor_half = [half_room + WALL_THICKNESS, half_room + WALL_THICKNESS, 0.01]
    room_visuals.box(floor_half, (0, 0, -0.01 - WALL_HEIGHT / 2), "Floor")
    room_collision_halves.append(floor_half)
    room_collision_offsets.append([0, 0, -0.01 - WALL_HEIGHT / 2])
    for axis in (0, 1):
        for side in (-1, 1):
            half = [half_room + WALL_THICKNESS, WALL_THICKNESS / 2, WALL_HEIGHT / 2]
            offset = [0.0, side * (half_room + WALL_THICKNESS / 2), 0.0]
            tile_half = [half_room, 0.004, 0.3]
            tile_offset = [0.0, side * (half_room - 0.004), COUNTER_HEIGHT + 0.3 - WALL_HEIGHT / 2]
            if axis == 1:
                half, offset = [half[1], half[0], half[2]], [offset[1], offset[0], offset[2]]
                tile_half, tile_offset = (
                    [tile_half[1], tile_half[0], tile_half[2]],
                    [tile_offset[1], tile_offset[0], tile_offset[2]],
                )
            room_visuals.box(half, offset, "Wall").box(tile_half, tile_offset, "Backsplash")
            room_collision_halves.append(half)
            room_collision_offsets.append(offset)
    room_collision = p.createCollisionShapeArray(
        shapeTypes=[p.GEOM_BOX] * len(room_collision_halves),
        halfExtents=room_collision_halves,
        collisionFramePositions=room_collision_offsets,
        physicsClientId=client,
    )
    b.body((half_room, half_room, WALL_HEIGHT / 2), room_visuals, room_collision)
    ceiling = b.body(
        (half_room, half_room, WALL_HEIGHT + 0.01),
        Visuals().box((half_room, half_room, 0.01), zero, "Ceiling"),
    )[0]
    return ceiling


def build_counters(b: Builder, layout: KitchenLayout, names: dict) -> list[SceneObject]:
    """Every counter: a collision box of the whole counter, a stone top and a cabinet."""
    objects: list[SceneObject] = []
    for i, counter in enumerate(layout.counters):
        half, centre = rect_box(counter.rect, 0.0, COUNTER_HEIGHT)
        visuals = Visuals()
        visuals.box(
            (half[0] - _SEAM / 2, half[1] - _SEAM / 2, COUNTER_TOP_THICKNESS / 2),
            (0, 0, _TOP_DZ),
            "CounterTop",
        )
        visuals.box(
            (half[0] - 0.03, half[1] - 0.03, half[2] - COUNTER_TOP_THICKNESS / 2),
            (0, 0, -COUNTER_TOP_THICKNESS / 2),
            "IslandCabinet" if counter.island else "Cabinet",
        )
        body = b.body(centre, visuals, b.box_collision(half))[0]
        front = yaw(layout.counter_front(i))
        slots = tuple(Slot(c, (*cell_centre(*c), _PUT_HEIGHT), front) for c in layout.counter_slots(i))
        objects.append(
            SceneObject(
                names["CounterTop"][i],
                "CounterTop",
                body,
                False,
                True,
                object_id("CounterTop", centre),
                sample_points(half, centre),
                centre,
                slots,
            )
        )
    return objects


def build_floor_units(
    b: Builder, layout: KitchenLayout, names: dict, receptacles: Collection[str]
) -> list[SceneObject]:
    """Fridge, Stove (with its burners) and Sink, in layout order."""
    objects: list[SceneObject] = []
    for unit, name in zip(layout.units, names["units"], strict=True):
        if unit.type == "Fridge":
            build = _open_fridge if "Fridge" in receptacles else _solid_fridge
            objects.append(build(b, unit, name))
        elif unit.type == "Stove":
            objects.extend(_stove(b, layout, unit, names))
        else:
            sink = _sink(b, unit, name, receptacle="Sink" in receptacles)
            if sink is not None:
                objects.append(sink)
    return objects


def _fridge_handles(visuals: Visuals, forward, lateral, along: float, face) -> None:
    visuals.box(oriented_half(forward, along - 0.06, 0.012, 0.01), face + [0, 0, 0.45], "Handle")
    grip = face + forward * 0.02 + lateral * (along / 2 - 0.08)
    visuals.box(oriented_half(forward, 0.025, 0.03, 0.5), grip + [0, 0, 0.05], "Handle")
    visuals.box(oriented_half(forward, 0.025, 0.03, 0.22), grip + [0, 0, 0.66], "Handle")


def _solid_fridge(b: Builder, unit: FloorUnit, name: str) -> SceneObject:
    """A closed 1.8 m box with a handle and a freezer line (not a receptacle)."""
    forward, lateral, depth = front_axes(unit.rect, unit.facing)
    along = (unit.rect.w if forward[0] == 0 else unit.rect.h) * CELL_SIZE
    half, centre = rect_box(unit.rect, 0.0, FRIDGE_HEIGHT)
    visuals = Visuals().box(half - np.array([0.02, 0.02, 0.0]), _ZERO, "Fridge")
    _fridge_handles(visuals, forward, lateral, along, forward * (depth - 0.02))
    body = b.body(centre, visuals, b.box_collision(half))[0]
    return SceneObject(
        name, "Fridge", body, False, False, object_id("Fridge", centre), sample_points(half, centre), centre
    )


def _open_fridge(b: Builder, unit: FloorUnit, name: str) -> SceneObject:
    """A hollow fridge: shell, a shelf with one slot per cell, and a door hinged on its left edge.

    Closed, the door covers the front (rays to the shelf hit it); open, it stands at 90 degrees out from
    the hinge, so the shelf can be seen and reached from the floor in front.
    """
    forward, lateral, depth = front_axes(unit.rect, unit.facing)
    along = (unit.rect.w if forward[0] == 0 else unit.rect.h) * CELL_SIZE
    half, centre = rect_box(unit.rect, 0.0, FRIDGE_HEIGHT)
    outer, height = along - 0.04, FRIDGE_HEIGHT
    shell = 2 * depth - 0.04 - _DOOR  # front-to-back length of the shell behind the door
    back = -forward * _DOOR / 2
    shelf_z = FRIDGE_SHELF_HEIGHT - _WALL / 2 - height / 2
    parts = [
        (oriented_half(forward, outer, _WALL, height), -forward * (depth - 0.02 - _WALL / 2), "Fridge"),
        (oriented_half(forward, _WALL, shell, height), back + lateral * (outer - _WALL) / 2, "Fridge"),
        (oriented_half(forward, _WALL, shell, height), back - lateral * (outer - _WALL) / 2, "Fridge"),
        (oriented_half(forward, outer, shell, _WALL), back + [0, 0, (height - _WALL) / 2], "Fridge"),
        (oriented_half(forward, outer, shell, 0.1), back + [0, 0, 0.05 - height / 2], "Fridge"),
        (oriented_half(forward, outer - 2 * _WALL, shell - _WALL, _WALL), back + [0, 0, shelf_z], "Shelf"),
    ]
    visuals = Visuals()
    for part_half, offset, kind in parts:
        visuals.box(part_half, offset, kind)
    visuals.box(
        oriented_half(forward, outer - 2 * _WALL, 0.004, height - 0.2),
        -forward * (depth - 0.02 - _WALL - 0.002),
        "FridgeInside",
    )
    collision = p.createCollisionShapeArray(
        shapeTypes=[p.GEOM_BOX] * len(parts),
        halfExtents=[[float(v) for v in h] for h, _, _ in parts],
        collisionFramePositions=[[float(v) for v in o] for _, o, _ in parts],
        physicsClientId=b.client,
    )
    body = b.body(centre, visuals, collision)[0]
    # The door: its own body, built closed; the handle is on its right, the hinge on its left edge.
    door_half = oriented_half(forward, outer, _DOOR, height)
    door_visuals = Visuals().box(door_half, _ZERO, "Fridge")
    _fridge_handles(door_visuals, forward, lateral, along, forward * (_DOOR / 2))
    closed_centre = centre + forward * (depth - 0.02 - _DOOR / 2)
    hinge = centre + forward * (depth - 0.02) - lateral * (outer / 2)
    opened_centre = hinge + forward * (outer / 2) + lateral * (_DOOR / 2)
    door_body = b.body(closed_centre, door_visuals, b.box_collision(door_half))[0]
    door = Door(
        door_body,
        (tuple(float(v) for v in closed_centre), (0.0, 0.0, 0.0, 1.0)),
        (tuple(float(v) for v in opened_centre), yaw_quaternion(np.pi / 2)),
    )
    slot_yaw = yaw(unit.facing)
    slots = tuple(Slot(c, (*cell_centre(*c), FRIDGE_SHELF_HEIGHT), slot_yaw) for c in unit.rect.cells())
    return SceneObject(
        name,
        "Fridge",
        body,
        False,
        True,
        object_id("Fridge", centre),
        sample_points(half, centre),
        centre,
        slots,
        door=door,
    )


def _stove(b: Builder, layout: KitchenLayout, unit: FloorUnit, names: dict) -> list[SceneObject]:
    """The range (scenery) and one ``StoveBurner`` disc with a red coil per stove cell."""
    forward, lateral, depth = front_axes(unit.rect, unit.facing)
    along = (unit.rect.w if forward[0] == 0 else unit.rect.h) * CELL_SIZE
    half, centre = rect_box(unit.rect, 0.0, COUNTER_HEIGHT)
    face = forward * depth
    visuals = Visuals().box(half - np.array([_SEAM, _SEAM, 0.002]), (0, 0, -0.002), "Stove")
    visuals.box((half[0] - 0.012, half[1] - 0.012, 0.002), (0, 0, half[2]), "Cooktop")
    visuals.box(oriented_half(forward, along - 0.1, 0.01, 0.3), face + [0, 0, -0.05], "Window")
    burners = layout.burner_cells()
    for k in range(len(burners)):
        knob = face + forward * 0.012 + lateral * ((k + 0.5) / len(burners) - 0.5) * (along - 0.1)
        visuals.box(oriented_half(forward, 0.035, 0.024, 0.035), knob + [0, 0, half[2] - 0.08], "Knob")
    b.body(centre, visuals, b.box_collision(half))
    # Burners: identical discs (collision: a thin box) with a red coil, in two batched calls.
    bz = COUNTER_HEIGHT + BURNER_HEIGHT / 2
    collision = b.box_collision((BURNER_RADIUS, BURNER_RADIUS, BURNER_HEIGHT / 2))
    positions = [(*cell_centre(*cell), bz) for cell in burners]
    disc = ("burner", "disc", BURNER_RADIUS, BURNER_HEIGHT)
    coil = ("burner", "coil", BURNER_RADIUS, BURNER_HEIGHT)
    bodies = b.mesh_body(disc, colour("StoveBurner"), None, collision, batch=positions)
    b.mesh_body(coil, colour("BurnerCoil"), None, batch=positions)
    objects = []
    for k, (cell, body, pos) in enumerate(zip(burners, bodies, positions, strict=True)):
        burner_centre = np.array(pos)
        top = (pos[0], pos[1], COUNTER_HEIGHT + BURNER_HEIGHT)
        objects.append(
            SceneObject(
                names["StoveBurner"][k],
                "StoveBurner",
                body,
                False,
                True,
                object_id("StoveBurner", burner_centre),
                sample_points(
                    np.array([BURNER_RADIUS * 0.7, BURNER_RADIUS * 0.7, BURNER_HEIGHT / 2]), burner_centre
                ),
                burner_centre,
                (Slot(cell, top, yaw(unit.facing)),),
            )
        )
    return objects


def _sink(b: Builder, unit: FloorUnit, name: str, receptacle: bool) -> SceneObject | None:
    """A cabinet with a steel basin and a faucet; a receptacle (one slot per basin cell) if asked."""
    forward, _, depth = front_axes(unit.rect, unit.facing)
    half, centre = rect_box(unit.rect, 0.0, COUNTER_HEIGHT)
    back = -forward * (depth - 0.05)
    visuals = Visuals()
    visuals.box(
        (half[0] - _SEAM / 2, half[1] - _SEAM / 2, COUNTER_TOP_THICKNESS / 2), (0, 0, _TOP_DZ), "CounterTop"
    )
    visuals.box(
        (half[0] - 0.03, half[1] - 0.03, half[2] - COUNTER_TOP_THICKNESS / 2),
        (0, 0, -COUNTER_TOP_THICKNESS / 2),
        "Sink",
    )
    visuals.box((half[0] - 0.06, half[1] - 0.06, 0.002), (0, 0, half[2] + 0.001), "Basin")
    visuals.box((0.012, 0.012, 0.125), back + [0, 0, half[2] + 0.125], "Sink")
    visuals.box(
        oriented_half(forward, 0.02, 0.14, 0.02), back + forward * 0.07 + [0, 0, half[2] + 0.24], "Sink"
    )
    body = b.body(centre, visuals, b.box_collision(half))[0]
    if not receptacle:
        return None
    slot_yaw = yaw(unit.facing)
    slots = tuple(Slot(c, (*cell_centre(*c), _PUT_HEIGHT), slot_yaw) for c in unit.rect.cells())
    return SceneObject(
        name, "Sink", body, False, True, object_id("Sink", centre), sample_points(half, centre), centre, slots
    )


def build_counter_appliances(
    b: Builder, layout: KitchenLayout, names: dict, receptacles: Collection[str]
) -> list[SceneObject]:
    """Microwaves and Toasters on counters; a Toaster is a receptacle (its top slot) if asked."""
    objects = []
    for i, app in enumerate(layout.counter_appliances):
        forward, lateral, depth = front_axes(app.rect, app.facing)
        size = _MICROWAVE if app.type == "Microwave" else _TOASTER
        half = oriented_half(forward, size[0], size[1], size[2])
        cx, cy = app.rect.centre()
        centre = np.array([cx, cy, COUNTER_HEIGHT + size[2] / 2]) - forward * (depth - size[1] / 2 - 0.01)
        face = forward * (size[1] / 2 + 0.002)
        visuals = Visuals().box(half, _ZERO, app.type)
        if app.type == "Microwave":
            visuals.box(
                oriented_half(forward, size[0] * 0.62, 0.004, size[2] * 0.62), face - lateral * 0.06, "Window"
            )
            visuals.box(
                oriented_half(forward, 0.08, 0.004, size[2] * 0.7),
                face + lateral * (size[0] / 2 - 0.06),
                "Toaster",
            )
        else:
            for offset in (-0.025, 0.025):
                visuals.box(
                    oriented_half(forward, 0.15, 0.018, 0.004),
                    forward * offset + [0, 0, size[2] / 2 + 0.002],
                    "Slot",
                )
            visuals.box(oriented_half(forward, 0.02, 0.02, 0.015), face + [0, 0, size[2] * 0.2], "Slot")
        body = b.body(centre, visuals, b.box_collision(half))[0]
        receptacle = app.type in receptacles
        slots = (
            (
                Slot(
                    app.rect.cells()[0],
                    (float(centre[0]), float(centre[1]), COUNTER_HEIGHT + size[2]),
                    yaw(app.facing),
                ),
            )
            if receptacle
            else ()
        )
        objects.append(
            SceneObject(
                names["counter_appliances"][i],
                app.type,
                body,
                False,
                receptacle,
                object_id(app.type, centre),
                sample_points(half, centre),
                centre,
                slots,
            )
        )
    return objects
