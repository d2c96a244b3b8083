"""Bodies of a kitchen in PyBullet: the metadata-object records, visibility sample points and a builder.

:class:`SceneObject` describes one metadata object (its body, visibility sample points, slots if it is
a receptacle, door poses if it opens); :class:`Builder` creates bodies with as few PyBullet calls as
possible; the small geometric helpers place boxes on layout rectangles. :mod:`kitchen_sim.furniture`
and :mod:`kitchen_sim.build` use them to build a layout.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from kitchen_sim.appearance import colour
from kitchen_sim.bullet import p
from kitchen_sim.geometry import CELL_SIZE
from kitchen_sim.meshes import ObjectMesh, as_lists, hull_list
from scenes.kitchen_layout import DIRECTIONS, Rect

__all__ = [
    "Builder",
    "Door",
    "Scene",
    "SceneObject",
    "Slot",
    "Visuals",
    "front_axes",
    "object_id",
    "oriented_half",
    "rect_box",
    "sample_points",
]


@dataclass(frozen=True)
class Slot:
    """A place on a receptacle where one object can rest: cell, surface point, yaw of a handle."""

    cell: tuple[int, int]
    position: tuple[float, float, float]
    yaw: float


@dataclass(frozen=True)
class Door:
    """The door of an openable object: its own body and its two poses (position, quaternion).

    Rays that hit the door count as hitting the object it closes (it is part of that object).
    """

    body: int
    closed: tuple[tuple[float, float, float], tuple[float, float, float, float]]
    opened: tuple[tuple[float, float, float], tuple[float, float, float, float]]


@dataclass
class SceneObject:
    """One metadata object: a named body and what visibility, distance and put-down need to know.

    ``points`` are visibility sample points: world coordinates for static objects, object-frame
    coordinates for pickupable ones (they move). ``centre`` is the world centre of a static object.
    ``initial`` is a pickupable object's layout placement ``(receptacle index, slot index)``.
    ``door`` is set for an openable object (it starts closed); an openable receptacle takes objects
    only while open.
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
    door: Door | None = None

    @property
    def openable(self) -> bool:
        return self.door is not None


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


def object_id(kind: str, position) -> str:
    x, y, z = position
    return f"{kind}|{x:+.2f}|{y:+.2f}|{z:+.2f}"


class Visuals:
    """Visual primitives of one body (at most 16: PyBullet's limit for a visual shape array)."""

    def __init__(self):
        self.kinds: list[int] = []
        self.halves: list[list[float]] = []
        self.radii: list[float] = []
        self.lengths: list[float] = []
        self.positions: list[list[float]] = []
        self.colours: list[tuple[float, float, float, float]] = []

    def box(self, half, offset, kind: str) -> Visuals:
        self._add(p.GEOM_BOX, [float(h) for h in half], 0.0, 0.0, offset, kind)
        return self

    def cylinder(self, radius: float, length: float, offset, kind: str) -> Visuals:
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


class Builder:
    """Creates bodies in one client with as few PyBullet calls as possible.

    A PyBullet ``createMultiBody`` call costs about the same whatever it creates, so a body carries all
    its decoration as one visual shape array (coloured per shape), identical bodies (burners, small
    objects of one type) are created in one batched call, and shapes are reused.
    """

    def __init__(self, client: int):
        self.client = client
        self._shapes: dict[tuple, int] = {}

    def body(
        self,
        position,
        visuals: Visuals | None,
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


def rect_box(rect: Rect, z0: float, z1: float, inset: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Half extents and centre of the box over ``rect`` between heights z0 and z1."""
    cx, cy = rect.centre()
    half = np.array([rect.w * CELL_SIZE / 2 - inset, rect.h * CELL_SIZE / 2 - inset, (z1 - z0) / 2])
    return half, np.array([cx, cy, (z0 + z1) / 2])


def front_axes(rect: Rect, facing: int) -> tuple[np.ndarray, np.ndarray, float]:
    """Unit front direction, unit lateral direction (to the right when facing the front) and the
    distance from the rect's centre to its front face."""
    dx, dy = DIRECTIONS[facing]
    forward = np.array([dx, dy, 0.0])
    lateral = np.array([dy, -dx, 0.0])
    depth = (rect.h if dx == 0 else rect.w) * CELL_SIZE / 2
    return forward, lateral, depth


def oriented_half(forward: np.ndarray, along: float, deep: float, high: float) -> np.ndarray:
    """Axis-aligned half extents of a box ``along`` wide, ``deep`` deep (along ``forward``), ``high`` tall."""
    if forward[0] == 0:
        return np.array([along / 2, deep / 2, high / 2])
    return np.array([deep / 2, along / 2, high / 2])
