"""The named physics queries of a :class:`kitchen_sim.world.KitchenWorld` (dm_control's physics side).

:class:`WorldQueries` is the half of the world that only *asks*: visibility, distances, what supports
an object, and the targets of ``PickupObject``, ``PutObject`` and ``OpenObject`` / ``CloseObject``. It
reads the configuration the world keeps (agent pose, object poses, the held object, which doors are
open) and changes nothing. The rules are AI2-THOR's, as listed in :mod:`kitchen_sim.world`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from kitchen_sim.bullet import p
from kitchen_sim.geometry import (
    CAMERA_HEIGHT,
    FIELD_OF_VIEW,
    HAND_FORWARD,
    HAND_HEIGHT,
    cell_centre,
    heading,
    yaw,
    yaw_quaternion,
)

__all__ = ["PARK", "WorldQueries"]

_NEAR = 0.05
#: Where a body goes while it must not block anything (far below the floor).
PARK = np.array([50.0, 50.0, -10.0])


class WorldQueries:
    """Queries over the world's configuration (a mixin of :class:`kitchen_sim.world.KitchenWorld`)."""

    # Set by KitchenWorld: client, agent, objects, names, visibility_distance, _pick, _rec, _held, _pose,
    # _placement, _opened, _static_points, _static_owner, _centres, _bodies, _ray_alias, _static_view,
    # _points_at.

    def camera_position(self) -> np.ndarray:
        x, y, _ = self.agent
        cx, cy = cell_centre(x, y)
        return np.array([cx, cy, CAMERA_HEIGHT])

    def camera_axes(self) -> tuple[np.ndarray, np.ndarray]:
        """Forward and right unit vectors of the camera (horizon 0)."""
        dx, dy = heading(self.agent[2])
        return np.array([dx, dy, 0.0]), np.array([dy, -dx, 0.0])

    def hand_pose(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Pose of a held object: ahead of the camera, handle towards the agent."""
        cam = self.camera_position()
        forward, _ = self.camera_axes()
        position = cam + forward * HAND_FORWARD
        return (
            (float(position[0]), float(position[1]), HAND_HEIGHT),
            yaw_quaternion(yaw(self.agent[2]) + math.pi),
        )

    def _in_view(self, points: np.ndarray) -> np.ndarray:
        """Frustum and visibility-distance test of world points (no occlusion)."""
        cam = self.camera_position()
        forward, right = self.camera_axes()
        rel = points - cam
        depth = rel @ forward
        half = math.tan(math.radians(FIELD_OF_VIEW / 2))
        within = np.einsum("ij,ij->i", rel, rel) <= self.visibility_distance**2
        return (
            (depth > _NEAR)
            & (np.abs(rel @ right) <= depth * half)
            & (np.abs(rel[:, 2]) <= depth * half)
            & within
        )

    def _unblocked(self, points: np.ndarray, allowed: np.ndarray) -> np.ndarray:
        """Rays from the camera to ``points``; True where the first hit is in ``allowed`` or nothing.

        A hit on a door counts as a hit on the object the door belongs to.
        """
        if len(points) == 0:
            return np.zeros(0, dtype=bool)
        cam = self.camera_position().tolist()
        held = self._held
        if held is not None:
            p.resetBasePositionAndOrientation(
                self.objects[held].body, PARK.tolist(), (0, 0, 0, 1), physicsClientId=self.client
            )
        hits = p.rayTestBatch([cam] * len(points), points.tolist(), physicsClientId=self.client)
        if held is not None:
            pose = self._pose[held]
            p.resetBasePositionAndOrientation(
                self.objects[held].body, pose[0], pose[1], physicsClientId=self.client
            )
        if self._ray_alias:
            alias = self._ray_alias
            first = np.array([alias.get(h[0], h[0]) for h in hits])
        else:
            first = np.array([h[0] for h in hits])
        return (first == -1) | (first == allowed)

    def centres(self) -> np.ndarray:
        """(n, 3) world centres of all objects (held ones at the hand)."""
        centres = self._centres.copy()
        for i in self._pick:
            centres[i] = self._pose[i][0]
        return centres

    def distances(self) -> np.ndarray:
        """Camera-to-centre distance of every object, in metres, in :attr:`names` order."""
        return np.linalg.norm(self.centres() - self.camera_position(), axis=1)

    def distance(self, name: str) -> float:
        """Camera-to-centre distance of ``name`` in metres (unrounded)."""
        return float(self.distances()[self.index(name)])

    def visibility(self) -> np.ndarray:
        """Boolean visibility of every object, in :attr:`names` order (rules in :mod:`kitchen_sim.world`).

        Which static sample points are in the frustum depends on the agent's pose only, and a small
        object's sample points on its pose only: both are kept per pose, so only the rays are cast anew.
        """
        self._check_open()
        static = self._static_view.get(self.agent)
        if static is None:
            candidate = self._in_view(self._static_points)
            static = (self._static_points[candidate], self._static_owner[candidate])
            self._static_view[self.agent] = static
        moving = [self._object_points(i) for i in self._pick if i != self._held]
        points, owners = [static[0]], [static[1]]
        if moving:
            moving_points = np.vstack([m[0] for m in moving])
            moving_owners = np.concatenate([m[1] for m in moving])
            candidate = self._in_view(moving_points)
            points.append(moving_points[candidate])
            owners.append(moving_owners[candidate])
        points_all = np.vstack(points)
        owner_all = np.concatenate(owners)
        ok = self._unblocked(points_all, self._bodies[owner_all])
        visible = np.zeros(len(self.objects), dtype=bool)
        visible[np.unique(owner_all[ok])] = True
        if self._held is not None:
            visible[self._held] = True
        return visible

    def _object_points(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """World sample points of pickupable ``i`` in its current pose, and their owner (``i``)."""
        key = (i, self._pose[i])
        found = self._points_at.get(key)
        if found is None:
            obj = self.objects[i]
            position, orientation = self._pose[i]
            rotation = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
            found = (obj.points @ rotation.T + np.asarray(position), np.full(len(obj.points), i))
            self._points_at[key] = found
        return found

    def is_visible(self, name: str) -> bool:
        """Whether ``name`` is visible from the agent's camera."""
        return bool(self.visibility()[self.index(name)])

    def held_object(self) -> str | None:
        """Name of the held object, or ``None``."""
        return None if self._held is None else self.names[self._held]

    def resting_on(self, name: str) -> str | None:
        """The receptacle physically supporting ``name`` (from PyBullet contact points), else ``None``.

        A contact counts as support when its normal points up at the object; a held object rests on
        nothing.
        """
        i = self.index(name)
        if self._held == i:
            return None
        p.performCollisionDetection(physicsClientId=self.client)
        body = self.objects[i].body
        supporters = set()
        for contact in p.getContactPoints(bodyA=body, physicsClientId=self.client):
            normal_on_b = contact[7]  # points from B towards A
            if normal_on_b[2] > 0.5:
                supporters.add(contact[2])
        for r in self._rec:
            if self.objects[r].body in supporters:
                return self.names[r]
        return None

    def pickup_target(
        self, visible: np.ndarray | None = None, distances: np.ndarray | None = None
    ) -> str | None:
        """What ``PickupObject`` would take: the closest visible pickupable object (ties by name).

        ``None`` while something is held. ``visible`` and ``distances`` (unrounded) may be passed when
        already known for this configuration.
        """
        if self._held is not None:
            return None
        return self._closest_visible(self._pick, visible, distances)

    def openable_target(
        self, visible: np.ndarray | None = None, distances: np.ndarray | None = None
    ) -> str | None:
        """What ``OpenObject`` / ``CloseObject`` would act on: the closest visible openable object."""
        return self._closest_visible(self._opened, visible, distances)

    def _closest_visible(
        self, candidates: Iterable[int], visible: np.ndarray | None, distances: np.ndarray | None
    ) -> str | None:
        """The name of the closest visible object among ``candidates`` (indices; ties by name), or None."""
        visible = self.visibility() if visible is None else visible
        distances = self.distances() if distances is None else distances
        best = min(((distances[i], self.names[i]) for i in candidates if visible[i]), default=None)
        return None if best is None else best[1]

    def put_target(
        self, visible: np.ndarray | None = None, distances: np.ndarray | None = None
    ) -> tuple[int, int] | None:
        """Where ``PutObject`` would put the held object: ``(receptacle index, slot index)`` or ``None``.

        The closest visible receptacle (closed ones take nothing) with a free slot whose surface point
        is in view and unobstructed; of its such slots, the one closest to the camera.
        """
        if self._held is None:
            return None
        visible = self.visibility() if visible is None else visible
        distances = self.distances() if distances is None else distances
        taken = {pl for i, pl in self._placement.items() if pl is not None and i != self._held}
        cam = self.camera_position()
        order = sorted(
            (distances[r], k) for k, r in enumerate(self._rec) if visible[r] and self._opened.get(r, True)
        )
        for _, k in order:
            free = [(s, slot) for s, slot in enumerate(self.slots(k)) if (k, s) not in taken]
            if not free:
                continue
            points = np.array([[*slot.position[:2], slot.position[2] + 0.03] for _, slot in free])
            ok = self._in_view(points)
            idx = np.flatnonzero(ok)
            clear = self._unblocked(points[idx], np.full(len(idx), self.objects[self._rec[k]].body))
            reachable = [free[j] for j in idx[clear]]
            if reachable:
                s, _ = min(
                    reachable,
                    key=lambda item: (float(np.linalg.norm(np.asarray(item[1].position) - cam)), item[0]),
                )
                return (k, s)
        return None
