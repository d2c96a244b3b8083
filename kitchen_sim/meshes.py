"""Meshes of the small kitchen objects, built with trimesh (pan with a handle, pot, bowl, mug, ...).

Each mesh lives in the object's own frame: the origin is the object's *centre* (its centre of mass, and
the point AI2-THOR-style ``distance`` is measured to), ``+z`` is up, the handle (pan, mug) points along
``+x``, and the lowest collision point is at ``z = -bottom``. Shapes are revolved profiles, boxes, tori
and icospheres with few sections (tens to a few hundred triangles each), so PyBullet's TinyRenderer
draws a whole kitchen fast (``benchmarks/kitchen_step.py`` measures it).

Collision geometry is one convex hull per object (PyBullet turns the vertices into a hull): the pan's
hull spans its body and handle, and as the centre of mass sits over the flat base the pan rests flat
on a burner. (Cylinder primitives were tried: they rock for ~30 physics steps before resting and
cost five times as much to create.) :func:`object_mesh` memoises the arrays per type (they are
read-only): building a world never re-runs trimesh.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
import trimesh

__all__ = ["MESH_TYPES", "ObjectMesh", "as_lists", "burner_meshes", "hull_list", "object_mesh", "ring_mesh"]


@dataclass(frozen=True)
class ObjectMesh:
    """Render and collision data of one object type, in the object's frame.

    Attributes:
        vertices: (n, 3) float vertex positions (metres).
        indices: (3m,) int triangle vertex indices.
        normals: (n, 3) per-vertex normals (flat for boxy parts, smooth for round ones).
        hull: (k, 3) vertices whose convex hull is the collision shape.
        bottom: distance from the centre down to the lowest collision point.
        mass: kilograms.
    """

    vertices: np.ndarray
    indices: np.ndarray
    normals: np.ndarray
    hull: np.ndarray
    bottom: float
    mass: float

    @property
    def triangles(self) -> int:
        return len(self.indices) // 3

    @property
    def half_extents(self) -> np.ndarray:
        """Half size of the axis-aligned box around the collision parts, about the centre."""
        points = self.hull
        return np.maximum(np.abs(points.min(axis=0)), np.abs(points.max(axis=0)))


def _flat(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """Unshare vertices so every face gets its own normal (crisp edges on boxes)."""
    mesh = mesh.copy()
    mesh.unmerge_vertices()
    return mesh


def _box(extents, centre) -> trimesh.Trimesh:
    return _flat(
        trimesh.creation.box(extents=extents, transform=trimesh.transformations.translation_matrix(centre))
    )


def _revolve(profile, sections: int = 20) -> trimesh.Trimesh:
    """Solid of revolution about z of a closed (radius, height) profile."""
    mesh = trimesh.creation.revolve(np.asarray(profile, dtype=float), sections=sections)
    mesh.fix_normals()
    return mesh


def _assemble(
    parts: list[trimesh.Trimesh], mass: float, hull_of: list[trimesh.Trimesh] | None = None
) -> ObjectMesh:
    """Concatenate visual ``parts``; the collision hull is that of ``hull_of`` (default: all parts)."""
    vertices, indices, normals = [], [], []
    offset = 0
    for part in parts:
        vertices.append(np.asarray(part.vertices, dtype=float))
        normals.append(np.asarray(part.vertex_normals, dtype=float))
        indices.append(np.asarray(part.faces, dtype=np.int32).reshape(-1) + offset)
        offset += len(part.vertices)
    cloud = np.vstack([np.asarray(m.vertices, dtype=float) for m in (hull_of or parts)])
    hull = np.asarray(trimesh.PointCloud(cloud).convex_hull.vertices, dtype=float)
    arrays = [np.vstack(vertices), np.concatenate(indices), np.vstack(normals), hull]
    for array in arrays:
        array.setflags(write=False)
    return ObjectMesh(arrays[0], arrays[1], arrays[2], arrays[3], float(-hull[:, 2].min()), mass)


def _pan() -> ObjectMesh:
    body = _revolve([(0, -0.02), (0.08, -0.02), (0.09, 0.02), (0.084, 0.02), (0.075, -0.014), (0, -0.014)])
    handle = _box((0.11, 0.022, 0.012), (0.14, 0.0, 0.012))
    return _assemble([body, handle], 1.0)


def _pot() -> ObjectMesh:
    body = _revolve([(0, -0.06), (0.085, -0.06), (0.085, 0.06), (0.079, 0.06), (0.079, -0.054), (0, -0.054)])
    handles = [_box((0.03, 0.045, 0.01), (side * 0.098, 0.0, 0.045)) for side in (-1, 1)]
    return _assemble([body, *handles], 1.2, hull_of=[body])


def _bowl() -> ObjectMesh:
    body = _revolve(
        [
            (0, -0.03),
            (0.04, -0.03),
            (0.065, 0.0),
            (0.075, 0.03),
            (0.069, 0.03),
            (0.058, 0.002),
            (0.035, -0.024),
            (0, -0.024),
        ]
    )
    return _assemble([body], 0.3)


def _plate() -> ObjectMesh:
    body = _revolve(
        [
            (0, -0.008),
            (0.07, -0.008),
            (0.1, 0.006),
            (0.1, 0.008),
            (0.094, 0.008),
            (0.068, -0.003),
            (0, -0.003),
        ],
        sections=24,
    )
    return _assemble([body], 0.3)


def _mug() -> ObjectMesh:
    body = _revolve(
        [(0, -0.047), (0.04, -0.047), (0.04, 0.047), (0.035, 0.047), (0.035, -0.041), (0, -0.041)], 16
    )
    handle = trimesh.creation.torus(
        major_radius=0.026, minor_radius=0.007, major_sections=12, minor_sections=6
    )
    handle.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (1, 0, 0)))
    handle.apply_translation((0.045, 0.0, 0.0))
    return _assemble([body, handle], 0.3)


def _cup() -> ObjectMesh:
    body = _revolve(
        [(0, -0.05), (0.028, -0.05), (0.038, 0.05), (0.034, 0.05), (0.025, -0.044), (0, -0.044)], 16
    )
    return _assemble([body], 0.2)


def _apple() -> ObjectMesh:
    fruit = trimesh.creation.icosphere(subdivisions=2, radius=0.04)
    fruit.apply_scale((1.0, 1.0, 0.9))
    stem = _box((0.006, 0.006, 0.02), (0.0, 0.0, 0.043))
    collision = trimesh.creation.icosphere(subdivisions=1, radius=0.04)
    collision.apply_scale((1.0, 1.0, 0.9))
    return _assemble([fruit, stem], 0.2, hull_of=[collision])


def _egg() -> ObjectMesh:
    egg = trimesh.creation.icosphere(subdivisions=2, radius=0.024)
    egg.apply_scale((1.3, 1.0, 1.0))
    collision = trimesh.creation.icosphere(subdivisions=1, radius=0.024)
    collision.apply_scale((1.3, 1.0, 1.0))
    return _assemble([egg], 0.06, hull_of=[collision])


def _bread() -> ObjectMesh:
    base = _box((0.2, 0.1, 0.04), (0.0, 0.0, -0.02))
    crust = trimesh.creation.cylinder(radius=0.05, height=0.2, sections=16)
    crust.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (0, 1, 0)))
    crust.apply_scale((1.0, 1.0, 0.8))
    return _assemble([base, crust], 0.3)


def _fork() -> ObjectMesh:
    parts = [_box((0.11, 0.014, 0.005), (-0.05, 0.0, 0.0)), _box((0.03, 0.024, 0.005), (0.02, 0.0, 0.0))]
    parts += [_box((0.045, 0.004, 0.004), (0.057, y, 0.0)) for y in (-0.0095, -0.0032, 0.0032, 0.0095)]
    return _assemble(parts, 0.05)


def _spoon() -> ObjectMesh:
    handle = _box((0.12, 0.013, 0.005), (-0.04, 0.0, 0.0))
    bowl = trimesh.creation.icosphere(subdivisions=1, radius=1.0)
    bowl.apply_scale((0.032, 0.02, 0.007))
    bowl.apply_translation((0.05, 0.0, 0.0))
    return _assemble([handle, bowl], 0.05)


_BUILDERS = {
    "Apple": _apple,
    "Bowl": _bowl,
    "Bread": _bread,
    "Cup": _cup,
    "Egg": _egg,
    "Fork": _fork,
    "Mug": _mug,
    "Pan": _pan,
    "Plate": _plate,
    "Pot": _pot,
    "Spoon": _spoon,
}
MESH_TYPES = tuple(sorted(_BUILDERS))


@cache
def object_mesh(object_type: str) -> ObjectMesh:
    """The (memoised, read-only) mesh of a small-object type; ``KeyError`` for an unknown type."""
    try:
        builder = _BUILDERS[object_type]
    except KeyError:
        raise KeyError(f"no mesh for object type {object_type!r} (known: {', '.join(MESH_TYPES)})") from None
    return builder()


@cache
def ring_mesh(major: float, minor: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A flat torus (burner coil, agent marker): vertices, indices, normals, memoised and read-only."""
    ring = trimesh.creation.torus(major_radius=major, minor_radius=minor, major_sections=20, minor_sections=6)
    ring.apply_scale((1.0, 1.0, 0.4))
    return _frozen(ring)


def _frozen(mesh: trimesh.Trimesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    arrays = (
        np.asarray(mesh.vertices, dtype=float),
        np.asarray(mesh.faces, dtype=np.int32).reshape(-1),
        np.asarray(mesh.vertex_normals, dtype=float),
    )
    for array in arrays:
        array.setflags(write=False)
    return arrays


@cache
def burner_meshes(radius: float, height: float) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """A burner's dark disc (centred, ``height`` thick) and its red coil: two flat rings on the disc top.

    Meshes, not PyBullet cylinders: PyBullet creates a mesh shape several times faster than a cylinder.
    """
    disc = _revolve([(0, -height / 2), (radius, -height / 2), (radius, height / 2), (0, height / 2)], 20)
    top = height / 2
    rings = [
        _revolve([(r0, top), (r1, top), (r1, top + 0.002), (r0, top + 0.002)], 20)
        for r0, r1 in ((0.05, 0.066), (0.02, 0.034))
    ]
    return _frozen(disc), _frozen(trimesh.util.concatenate(rings))


@cache
def _lists(key: tuple) -> tuple[list, list, list]:
    kind, *args = key
    if kind == "object":
        mesh = object_mesh(args[0])
        arrays = (mesh.vertices, mesh.indices, mesh.normals)
    elif kind == "ring":
        arrays = ring_mesh(*args)
    else:
        disc, coil = burner_meshes(*args[1:])
        arrays = disc if args[0] == "disc" else coil
    return tuple(array.tolist() for array in arrays)


def as_lists(*key) -> tuple[list, list, list]:
    """Vertices, indices and normals as the Python lists PyBullet takes, converted once per mesh.

    ``key`` names a mesh: ``("object", "Pan")``, ``("ring", major, minor)`` or
    ``("burner", "disc" | "coil", radius, height)``. The lists are shared: treat them as read-only.
    Converting a mesh's arrays is a noticeable part of building a world, hence the cache.
    """
    return _lists(tuple(key))


@cache
def hull_list(object_type: str) -> list:
    """The collision hull vertices of ``object_type`` as a (shared, read-only) list, converted once."""
    return object_mesh(object_type).hull.tolist()
