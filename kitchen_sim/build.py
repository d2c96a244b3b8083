"""Build a :class:`scenes.kitchen_layout.KitchenLayout` as PyBullet bodies in one physics client.

What gets built (heights in :mod:`kitchen_sim.geometry`):

- the room: floor, four walls with a tiled backsplash band, a ceiling (hidden for the top-down view);
- every counter as a 0.9 m cabinet with a stone top (``CounterTop_k``); islands in another colour;
- the Stove: a steel range with a black cooktop, one ``StoveBurner_k`` disc (with a red coil) per cell,
  knobs and an oven window on its front; the Sink: a cabinet with a steel basin and a faucet; the
  Fridge: a 1.8 m box with a handle and a freezer line; Microwave and Toaster boxes on counters;
- every small object from :func:`kitchen_sim.meshes.object_mesh` with its collision shape and mass.

Only bodies that matter to queries have collision shapes (furniture, appliances, burners, small
objects); decoration (cabinet fronts, coils, knobs, handles) is visual only, so it never blocks a
visibility ray or a put-down. Each metadata object is described by a :class:`SceneObject`: its body,
its visibility sample points, and, for receptacles, its :class:`Slot` s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from kitchen_sim.bullet import p

from kitchen_sim.appearance import colour
from kitchen_sim.geometry import (
    BURNER_HEIGHT,
    BURNER_RADIUS,
    CELL_SIZE,
    COUNTER_HEIGHT,
    COUNTER_TOP_THICKNESS,
    FRIDGE_HEIGHT,
    ROOM_SIZE,
    WALL_HEIGHT,
    WALL_THICKNESS,
    cell_centre,
    yaw,
)
from kitchen_sim.meshes import ObjectMesh, as_lists, hull_list, object_mesh
from scenes.kitchen_layout import DIRECTIONS, KitchenLayout, Rect, instance_names

__all__ = ["Scene", "SceneObject", "Slot", "build_scene", "sample_points", "sort_key"]

_SEAM = 0.004  # visual gap between neighbouring units, so their edges read in frames
_MICROWAVE = (0.46, 0.22, 0.27)  # along the wall, depth, height
_TOASTER = (0.2, 0.12, 0.17)
_PUT_HEIGHT = COUNTER_HEIGHT


@dataclass(frozen=True)
class Slot:
    """A place on a receptacle where one object can rest: cell, surface point, yaw of a handle."""

    cell: tuple[int, int]
    position: tuple[float, float, float]
    yaw: float


@dataclass
class SceneObject:
    """One metadata object: a named body and what visibility, distance and put-down need to know.

    ``points`` are visibility sample points: world coordinates for static objects, object-frame
    coordinates for pickupable ones (they move). ``centre`` is the world centre of a static object.
    ``initial`` is a pickupable object's layout placement ``(receptacle index, slot index)``.
    """

    name: str
    type: str
    body: int
    pickupable: bool
    receptacle: bool
    object_id: str
    points: np.ndarray
    centre: np.ndarray | None = None
    slots: tuple[Slot, ...] = ()
    mesh: ObjectMesh | None = None
    initial: tuple[int, int] | None = None


@dataclass
class Scene:
    """Everything built in a client: metadata objects in name order, and the bodies rendering moves."""

    objects: tuple[SceneObject, ...]
    ceiling: int
    agent_marker: int
    agent_pointer: int


def sample_points(
    half: np.ndarray, centre: np.ndarray | None = None, spacing: float = 0.5, shrink: float = 0.8
) -> np.ndarray:
    """Visibility sample points of a box: its centre plus a lattice (at least 2 per axis, at most
    ``spacing`` apart) pulled ``shrink`` of the way towards the surface, i.e. just inside the body."""
    lattice = _lattice(tuple(round(float(h), 6) for h in half), spacing, shrink)
    return lattice if centre is None else lattice + np.asarray(centre, dtype=float)


@lru_cache(maxsize=512)
def _lattice(half: tuple[float, float, float], spacing: float, shrink: float) -> np.ndarray:
    axes = []
    for h in half:
        n = max(2, math.ceil(2 * h / spacing) + 1)
        axes.append(np.linspace(-h * shrink, h * shrink, n))
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    points = np.vstack([np.zeros((1, 3)), grid])
    points.setflags(write=False)
    return points


def _quat(angle: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(angle / 2), math.cos(angle / 2))


def _object_id(kind: str, position) -> str:
    x, y, z = position
    return f"{kind}|{x:+.2f}|{y:+.2f}|{z:+.2f}"


class _Visuals:
    """Visual primitives of one body (at most 16: PyBullet's limit for a visual shape array)."""

    def __init__(self):
        self.kinds: list[int] = []
        self.halves: list[list[float]] = []
        self.radii: list[float] = []
        self.lengths: list[float] = []
        self.positions: list[list[float]] = []
        self.colours: list[tuple[float, float, float, float]] = []

    def box(self, half, offset, kind: str) -> _Visuals:
        self._add(p.GEOM_BOX, [float(h) for h in half], 0.0, 0.0, offset, kind)
        return self

    def cylinder(self, radius: float, length: float, offset, kind: str) -> _Visuals:
        self._add(p.GEOM_CYLINDER, [0.0, 0.0, 0.0], radius, length, offset, kind)
        return self

    def _add(self, kind, half, radius, length, offset, name) -> None:
        if len(self.kinds) == 16:
            raise ValueError("a body takes at most 16 visual primitives")
        self.kinds.append(kind)
        self.halves.append(half)
        self.radii.append(radius)
        self.lengths.append(length)
        self.positions.append([float(v) for v in offset])
        self.colours.append(colour(name))


class _Builder:
    """Creates bodies in one client with as few PyBullet calls as possible.

    Each PyBullet ``createMultiBody`` call costs about 0.1 ms whatever it creates, so a body carries all
    its decoration as one visual shape array (coloured per shape), identical bodies (burners, small
    objects of one type) are created in one batched call, and shapes are reused.
    """

    def __init__(self, client: int):
        self.client = client
        self._shapes: dict[tuple, int] = {}

    def body(
        self,
        position,
        visuals: _Visuals | None,
        collision: int = -1,
        mass: float = 0.0,
        batch: list | None = None,
    ) -> list[int]:
        """Create a body (or one per position in ``batch``) and colour its visual shapes."""
        visual = -1
        if visuals is not None and visuals.kinds:
            visual = p.createVisualShapeArray(
                shapeTypes=visuals.kinds,
                halfExtents=visuals.halves,
                radii=visuals.radii,
                lengths=visuals.lengths,
                visualFramePositions=visuals.positions,
                physicsClientId=self.client,
            )
        if batch is None:
            ids = [
                p.createMultiBody(
                    mass,
                    collision,
                    visual,
                    basePosition=[float(v) for v in position],
                    physicsClientId=self.client,
                )
            ]
        else:
            created = p.createMultiBody(
                mass,
                collision,
                visual,
                batchPositions=[[float(v) for v in q] for q in batch],
                physicsClientId=self.client,
            )
            ids = list(created) if isinstance(created, (tuple, list)) else [created]
        if visual >= 0:
            for body in ids:
                for k, rgba in enumerate(visuals.colours):
                    p.changeVisualShape(
                        body, -1, shapeIndex=k, rgbaColor=list(rgba), physicsClientId=self.client
                    )
        return ids

    def box_collision(self, half, offset=(0.0, 0.0, 0.0)) -> int:
        key = ("cbox", tuple(np.round(half, 6)), tuple(np.round(offset, 6)))
        if key not in self._shapes:
            self._shapes[key] = p.createCollisionShape(
                p.GEOM_BOX,
                halfExtents=[float(h) for h in half],
                collisionFramePosition=[float(v) for v in offset],
                physicsClientId=self.client,
            )
        return self._shapes[key]

    def mesh_body(self, mesh_key, rgba, position, collision=-1, mass=0.0, batch=None) -> list[int]:
        """A body whose visual is the mesh named ``mesh_key`` (see :func:`kitchen_sim.meshes.as_lists`)."""
        vertices, indices, normals = as_lists(*mesh_key)
        visual = p.createVisualShape(
            p.GEOM_MESH,
            vertices=vertices,
            indices=indices,
            normals=normals,
            rgbaColor=list(rgba),
            physicsClientId=self.client,
        )
        if batch is None:
            return [
                p.createMultiBody(
                    mass, collision, visual, basePosition=list(position), physicsClientId=self.client
                )
            ]
        created = p.createMultiBody(
            mass, collision, visual, batchPositions=[list(q) for q in batch], physicsClientId=self.client
        )
        return list(created) if isinstance(created, (tuple, list)) else [created]

    def object_collision(self, kind: str, mesh: ObjectMesh) -> int:
        key = ("cobj", kind)
        if key not in self._shapes:
            self._shapes[key] = p.createCollisionShape(
                p.GEOM_MESH, vertices=hull_list(kind), physicsClientId=self.client
            )
        return self._shapes[key]


def _rect_box(rect: Rect, z0: float, z1: float, inset: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Half extents and centre of the box over ``rect`` between heights z0 and z1."""
    cx, cy = rect.centre()
    half = np.array([rect.w * CELL_SIZE / 2 - inset, rect.h * CELL_SIZE / 2 - inset, (z1 - z0) / 2])
    return half, np.array([cx, cy, (z0 + z1) / 2])


def _front(rect: Rect, facing: int) -> tuple[np.ndarray, np.ndarray, float]:
    """Unit front direction, unit lateral direction (to the right when facing the front) and the
    distance from the rect's centre to its front face."""
    dx, dy = DIRECTIONS[facing]
    forward = np.array([dx, dy, 0.0])
    lateral = np.array([dy, -dx, 0.0])
    depth = (rect.h if dx == 0 else rect.w) * CELL_SIZE / 2
    return forward, lateral, depth


def _oriented_half(forward: np.ndarray, along: float, deep: float, high: float) -> np.ndarray:
    """Axis-aligned half extents of a box ``along`` wide, ``deep`` deep (along ``forward``), ``high`` tall."""
    if forward[0] == 0:
        return np.array([along / 2, deep / 2, high / 2])
    return np.array([deep / 2, along / 2, high / 2])


def build_scene(client: int, layout: KitchenLayout) -> Scene:
    """Create every body of ``layout`` in ``client`` and describe its metadata objects."""
    b = _Builder(client)
    names = instance_names(layout)
    objects: list[SceneObject] = []
    zero = (0.0, 0.0, 0.0)

    # Room: floor and walls (one body), backsplash band, ceiling (its own body: hidden from above).
    half_room = ROOM_SIZE / 2
    room_visuals = _Visuals()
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
        _Visuals().box((half_room, half_room, 0.01), zero, "Ceiling"),
    )[0]

    # Counters: a collision box of the whole counter; a stone top and a cabinet.
    top_dz = COUNTER_HEIGHT / 2 - COUNTER_TOP_THICKNESS / 2
    for i, counter in enumerate(layout.counters):
        half, centre = _rect_box(counter.rect, 0.0, COUNTER_HEIGHT)
        visuals = _Visuals()
        visuals.box(
            (half[0] - _SEAM / 2, half[1] - _SEAM / 2, COUNTER_TOP_THICKNESS / 2),
            (0, 0, top_dz),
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
                _object_id("CounterTop", centre),
                sample_points(half, centre),
                centre,
                slots,
            )
        )

    # Floor units.
    fridge_names = iter(n for n in names["units"] if n is not None)
    for unit in layout.units:
        forward, lateral, depth = _front(unit.rect, unit.facing)
        along = (unit.rect.w if forward[0] == 0 else unit.rect.h) * CELL_SIZE
        if unit.type == "Fridge":
            half, centre = _rect_box(unit.rect, 0.0, FRIDGE_HEIGHT)
            face = forward * (depth - 0.02)
            visuals = _Visuals().box(half - np.array([0.02, 0.02, 0.0]), zero, "Fridge")
            visuals.box(_oriented_half(forward, along - 0.06, 0.012, 0.01), face + [0, 0, 0.45], "Handle")
            grip = face + forward * 0.02 + lateral * (along / 2 - 0.08)
            visuals.box(_oriented_half(forward, 0.025, 0.03, 0.5), grip + [0, 0, 0.05], "Handle")
            visuals.box(_oriented_half(forward, 0.025, 0.03, 0.22), grip + [0, 0, 0.66], "Handle")
            body = b.body(centre, visuals, b.box_collision(half))[0]
            objects.append(
                SceneObject(
                    next(fridge_names),
                    "Fridge",
                    body,
                    False,
                    False,
                    _object_id("Fridge", centre),
                    sample_points(half, centre),
                    centre,
                )
            )
        elif unit.type == "Stove":
            half, centre = _rect_box(unit.rect, 0.0, COUNTER_HEIGHT)
            face = forward * depth
            visuals = _Visuals().box(half - np.array([_SEAM, _SEAM, 0.002]), (0, 0, -0.002), "Stove")
            visuals.box((half[0] - 0.012, half[1] - 0.012, 0.002), (0, 0, half[2]), "Cooktop")
            visuals.box(_oriented_half(forward, along - 0.1, 0.01, 0.3), face + [0, 0, -0.05], "Window")
            burners = layout.burner_cells()
            for k in range(len(burners)):
                knob = face + forward * 0.012 + lateral * ((k + 0.5) / len(burners) - 0.5) * (along - 0.1)
                visuals.box(
                    _oriented_half(forward, 0.035, 0.024, 0.035), knob + [0, 0, half[2] - 0.08], "Knob"
                )
            b.body(centre, visuals, b.box_collision(half))
            # Burners: identical discs (collision: a thin box) with a red coil, in two batched calls.
            bz = COUNTER_HEIGHT + BURNER_HEIGHT / 2
            collision = b.box_collision((BURNER_RADIUS, BURNER_RADIUS, BURNER_HEIGHT / 2))
            positions = [(*cell_centre(*cell), bz) for cell in burners]
            disc = ("burner", "disc", BURNER_RADIUS, BURNER_HEIGHT)
            coil = ("burner", "coil", BURNER_RADIUS, BURNER_HEIGHT)
            bodies = b.mesh_body(disc, colour("StoveBurner"), None, collision, batch=positions)
            b.mesh_body(coil, colour("BurnerCoil"), None, batch=positions)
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
                        _object_id("StoveBurner", burner_centre),
                        sample_points(
                            np.array([BURNER_RADIUS * 0.7, BURNER_RADIUS * 0.7, BURNER_HEIGHT / 2]),
                            burner_centre,
                        ),
                        burner_centre,
                        (Slot(cell, top, yaw(unit.facing)),),
                    )
                )
        else:  # Sink: scenery only (the dissertation's Table 4.2 has no sink object)
            half, centre = _rect_box(unit.rect, 0.0, COUNTER_HEIGHT)
            back = -forward * (depth - 0.05)
            visuals = _Visuals()
            visuals.box(
                (half[0] - _SEAM / 2, half[1] - _SEAM / 2, COUNTER_TOP_THICKNESS / 2),
                (0, 0, top_dz),
                "CounterTop",
            )
            visuals.box(
                (half[0] - 0.03, half[1] - 0.03, half[2] - COUNTER_TOP_THICKNESS / 2),
                (0, 0, -COUNTER_TOP_THICKNESS / 2),
                "Sink",
            )
            visuals.box((half[0] - 0.06, half[1] - 0.06, 0.002), (0, 0, half[2] + 0.001), "Basin")
            visuals.box((0.012, 0.012, 0.125), back + [0, 0, half[2] + 0.125], "Sink")
            visuals.box(
                _oriented_half(forward, 0.02, 0.14, 0.02),
                back + forward * 0.07 + [0, 0, half[2] + 0.24],
                "Sink",
            )
            b.body(centre, visuals, b.box_collision(half))

    # Counter appliances.
    for i, app in enumerate(layout.counter_appliances):
        forward, lateral, depth = _front(app.rect, app.facing)
        size = _MICROWAVE if app.type == "Microwave" else _TOASTER
        half = _oriented_half(forward, size[0], size[1], size[2])
        cx, cy = app.rect.centre()
        centre = np.array([cx, cy, COUNTER_HEIGHT + size[2] / 2]) - forward * (depth - size[1] / 2 - 0.01)
        face = forward * (size[1] / 2 + 0.002)
        visuals = _Visuals().box(half, zero, app.type)
        if app.type == "Microwave":
            visuals.box(
                _oriented_half(forward, size[0] * 0.62, 0.004, size[2] * 0.62),
                face - lateral * 0.06,
                "Window",
            )
            visuals.box(
                _oriented_half(forward, 0.08, 0.004, size[2] * 0.7),
                face + lateral * (size[0] / 2 - 0.06),
                "Toaster",
            )
        else:
            for offset in (-0.025, 0.025):
                visuals.box(
                    _oriented_half(forward, 0.15, 0.018, 0.004),
                    forward * offset + [0, 0, size[2] / 2 + 0.002],
                    "Slot",
                )
            visuals.box(_oriented_half(forward, 0.02, 0.02, 0.015), face + [0, 0, size[2] * 0.2], "Slot")
        body = b.body(centre, visuals, b.box_collision(half))[0]
        objects.append(
            SceneObject(
                names["counter_appliances"][i],
                app.type,
                body,
                False,
                False,
                _object_id(app.type, centre),
                sample_points(half, centre),
                centre,
            )
        )

    # Small objects: one batched call per type; they start parked below the floor (the world settles them).
    counter_names = names["CounterTop"]
    receptacle_order = sorted([o for o in objects if o.receptacle], key=lambda o: sort_key(o.name))
    receptacle_index = {o.name: k for k, o in enumerate(receptacle_order)}
    by_type: dict[str, list[int]] = {}
    for i, obj in enumerate(layout.objects):
        by_type.setdefault(obj.type, []).append(i)
    bodies: dict[int, int] = {}
    for kind, members in by_type.items():
        mesh = object_mesh(kind)
        parked = [(0.0, 0.0, -5.0 - i) for i in members]
        created = b.mesh_body(
            ("object", kind),
            colour(kind),
            None,
            b.object_collision(kind, mesh),
            mesh.mass,
            batch=parked,
        )
        for i, body in zip(members, created, strict=True):
            bodies[i] = body
            p.changeDynamics(
                body,
                -1,
                lateralFriction=0.9,
                rollingFriction=0.002,
                spinningFriction=0.002,
                restitution=0.0,
                linearDamping=0.4,
                angularDamping=0.4,
                physicsClientId=client,
            )
    for i, obj in enumerate(layout.objects):
        mesh = object_mesh(obj.type)
        counter = layout.counter_of(obj.cell)
        x, y = cell_centre(*obj.cell)
        objects.append(
            SceneObject(
                names["objects"][i],
                obj.type,
                bodies[i],
                True,
                False,
                _object_id(obj.type, (x, y, COUNTER_HEIGHT + mesh.bottom)),
                sample_points(mesh.half_extents * 0.9, spacing=0.2),
                None,
                (),
                mesh,
                (receptacle_index[counter_names[counter]], layout.counter_slots(counter).index(obj.cell)),
            )
        )

    # The agent marker: a red ring with a pointer, seen from above (the agent view never sees it).
    marker = b.mesh_body(("ring", 0.1, 0.018), colour("Agent"), (0.0, 0.0, -20.0))[0]
    pointer = b.body((0.0, 0.0, -20.0), _Visuals().box((0.05, 0.018, 0.008), zero, "Agent"))[0]
    ordered = tuple(sorted(objects, key=lambda o: sort_key(o.name)))
    return Scene(ordered, ceiling, marker, pointer)


def sort_key(name: str) -> tuple[str, int]:
    """Order names by type, then by instance number (CounterTop_2 before CounterTop_10)."""
    kind, _, number = name.partition("_")
    return (kind, int(number) if number.isdigit() else 0)
