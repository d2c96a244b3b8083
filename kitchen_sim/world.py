"""The physics side of the kitchen: one layout in its own PyBullet DIRECT client, and named queries.

:class:`KitchenWorld` knows bodies, poses and the simulator's rules; it knows nothing of rewards or
episodes (dm_control's physics/task split). You *configure* it (``place_agent``, ``place_object``,
``hold``) and *ask* it (``is_visible``, ``distance``, ``held_object``, ``resting_on``, and the targets of
``PickupObject`` / ``PutObject``); :class:`kitchen_sim.dynamics.KitchenDynamics` turns that into a
discrete state machine.

The simulator's rules (AI2-THOR's, SPEC "The kitchen"):

- *visible*: at least one of the object's sample points (its centre and a lattice just inside its
  box) lies in the camera frustum (90 degrees, horizon 0, at 1.5 m above the agent's cell centre), within
  ``visibility_distance`` (1.5 m) of the camera, and the ray from the camera to it first hits the object
  itself (or nothing). A held object is always visible and never blocks a ray.
- *distance*: camera to the object's centre, in metres (rounding is the dynamics' business).
- *PickupObject* takes the closest visible pickupable object.
- *PutObject* puts the held object on the closest visible receptacle (CounterTop, StoveBurner) that has
  a free slot whose surface point is in view, within reach and unobstructed; of that receptacle's such
  slots, the one closest to the camera. The object is dropped 2 mm above the slot and PyBullet steps
  until it is at rest; the settled pose is cached per ``(object, receptacle, slot)``.

Put-downs are deterministic and independent of history: small objects never collide with each other
(they rest on separate slots), so each settles against static furniture only, after its old contacts
are flushed. Closing the world (or garbage-collecting it) disconnects its client.
"""

from __future__ import annotations

import math
import pkgutil
import weakref
from collections.abc import Sequence

import numpy as np
from kitchen_sim.bullet import p

from kitchen_sim.build import SceneObject, Slot, build_scene
from kitchen_sim.geometry import (
    CAMERA_HEIGHT,
    FIELD_OF_VIEW,
    HAND_FORWARD,
    HAND_HEIGHT,
    ROOM_SIZE,
    VISIBILITY_DISTANCE,
    cell_centre,
    heading,
    yaw,
)
from scenes.kitchen_layout import KitchenLayout

__all__ = ["RENDERERS", "KitchenWorld"]

RENDERERS = ("tiny", "egl", "auto")
_NEAR = 0.05
_FAR = 12.0
_DROP = 0.002
_SETTLE_MIN_STEPS = 8
_SETTLE_MAX_STEPS = 240
_REST_LINEAR = 2e-3
_REST_ANGULAR = 2e-2
_PARK = np.array([50.0, 50.0, -10.0])
_TOP_EYE_HEIGHT = 40.0


def _disconnect(client: int, plugin: int | None) -> None:
    """Free a client (idempotent: safe from ``close`` and from the garbage-collection finaliser)."""
    if p.isConnected(physicsClientId=client):
        if plugin is not None and plugin >= 0:
            p.unloadPlugin(plugin, physicsClientId=client)
        p.disconnect(physicsClientId=client)


def _yaw_quat(angle: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(angle / 2), math.cos(angle / 2))


class KitchenWorld:
    """A layout built in a fresh PyBullet DIRECT client, with the agent and small objects placed.

    Args:
        layout: the kitchen to build.
        visibility_distance: AI2-THOR's ``visibilityDistance`` in metres.
        renderer: ``"tiny"`` (PyBullet's CPU TinyRenderer: headless, no GPU, deterministic, the
            default), ``"egl"`` (hardware OpenGL through the EGL plugin; ``RuntimeError`` if it cannot
            load) or ``"auto"`` (EGL when the plugin loads, else TinyRenderer, silently).

    The world starts in the layout's configuration: agent at the layout start, objects settled on their
    counters. Use it as a context manager or call :meth:`close`.
    """

    def __init__(
        self,
        layout: KitchenLayout,
        *,
        visibility_distance: float = VISIBILITY_DISTANCE,
        renderer: str = "tiny",
    ):
        if renderer not in RENDERERS:
            raise ValueError(f"renderer must be one of {', '.join(RENDERERS)}, not {renderer!r}")
        if not visibility_distance > 0:
            raise ValueError(f"visibility_distance must be positive, not {visibility_distance!r}")
        self.layout = layout
        self.visibility_distance = float(visibility_distance)
        self.client = p.connect(p.DIRECT)
        if self.client < 0:
            raise RuntimeError("PyBullet could not open a DIRECT physics client")
        self._plugin: int | None = None
        self._finalizer = weakref.finalize(self, _disconnect, self.client, None)
        try:
            self._setup(renderer)
        except BaseException:
            self.close()
            raise

    # ---------------------------------------------------------------------------- construction
    def _setup(self, renderer: str) -> None:
        cid = self.client
        p.setPhysicsEngineParameter(deterministicOverlappingPairs=1, physicsClientId=cid)
        p.setGravity(0, 0, -9.81, physicsClientId=cid)
        p.setTimeStep(1 / 240, physicsClientId=cid)
        self.renderer = "tiny"
        if renderer in ("egl", "auto"):
            self._load_egl(required=renderer == "egl")
        self.scene = build_scene(cid, self.layout)
        self.objects: tuple[SceneObject, ...] = self.scene.objects
        self.names: tuple[str, ...] = tuple(o.name for o in self.objects)
        self._index = {name: i for i, name in enumerate(self.names)}
        self.pickupables: tuple[str, ...] = tuple(o.name for o in self.objects if o.pickupable)
        self.receptacles: tuple[str, ...] = tuple(o.name for o in self.objects if o.receptacle)
        self._pick = [self._index[n] for n in self.pickupables]
        self._rec = [self._index[n] for n in self.receptacles]
        pickups = [self.objects[i].body for i in self._pick]
        for a in range(len(pickups)):
            for b in range(a + 1, len(pickups)):
                p.setCollisionFilterPair(pickups[a], pickups[b], -1, -1, 0, physicsClientId=cid)

        # Static sample points and centres, concatenated once; pickupables are transformed per pose.
        self._static = [i for i, o in enumerate(self.objects) if not o.pickupable]
        self._static_points = np.vstack([self.objects[i].points for i in self._static])
        self._static_owner = np.concatenate([[i] * len(self.objects[i].points) for i in self._static])
        self._centres = np.zeros((len(self.objects), 3))
        for i in self._static:
            self._centres[i] = self.objects[i].centre
        self._bodies = np.array([o.body for o in self.objects])

        self._settled: dict[tuple[int, int, int], tuple[tuple[float, ...], tuple[float, ...]]] = {}
        self._pose: dict[int, tuple[tuple[float, ...], tuple[float, ...]]] = {}
        self._placement: dict[int, tuple[int, int] | None] = {}
        self._held: int | None = None
        self.agent = (self.layout.agent.x, self.layout.agent.y, self.layout.agent.rotation)
        self._settle([(i, *self.objects[i].initial) for i in self._pick])
        for i in self._pick:
            self._placement[i] = self.objects[i].initial
            self._set_pose(i, self._settled[(i, *self.objects[i].initial)])
        self._step_count = 0

    def _load_egl(self, required: bool) -> None:
        loader = pkgutil.get_loader("eglRenderer")
        plugin = -1
        if loader is not None:
            plugin = p.loadPlugin(loader.get_filename(), "_eglRendererPlugin", physicsClientId=self.client)
        if plugin < 0:
            if required:
                raise RuntimeError("the EGL renderer plugin is not available (use renderer='tiny' or 'auto')")
            return
        self._plugin = plugin
        self.renderer = "egl"
        self._finalizer.detach()
        self._finalizer = weakref.finalize(self, _disconnect, self.client, plugin)

    # -------------------------------------------------------------------------------- lifecycle
    def close(self) -> None:
        """Disconnect the PyBullet client (idempotent)."""
        self._finalizer()

    @property
    def closed(self) -> bool:
        return not self._finalizer.alive

    def __enter__(self) -> KitchenWorld:  # noqa: PYI034 (final class in practice)
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _check_open(self) -> None:
        if self.closed:
            raise RuntimeError("this KitchenWorld is closed")

    # ---------------------------------------------------------------------------- configuration
    def index(self, name: str) -> int:
        """Position of object ``name`` in :attr:`names` (``KeyError`` naming the known ones)."""
        try:
            return self._index[name]
        except KeyError:
            raise KeyError(f"no object {name!r} in this kitchen (objects: {', '.join(self.names)})") from None

    def place_agent(self, x: int, y: int, rotation: int) -> None:
        """Put the agent on cell ``(x, y)`` facing ``rotation``; a held object follows it."""
        if not self.layout.is_free((x, y)):
            raise ValueError(f"cell ({x}, {y}) is not free floor")
        if rotation not in (0, 1, 2, 3):
            raise ValueError(f"rotation must be 0..3, not {rotation!r}")
        self.agent = (int(x), int(y), int(rotation))
        if self._held is not None:
            self._set_pose(self._held, self.hand_pose())

    def place_object(self, name: str, receptacle: int, slot: int) -> None:
        """Rest pickupable ``name`` on slot ``slot`` of receptacle number ``receptacle`` (settled pose)."""
        i = self.index(name)
        if not self.objects[i].pickupable:
            raise ValueError(f"{name} is not pickupable")
        key = (i, receptacle, slot)
        if key not in self._settled:
            self._settle([key])
        if self._held == i:
            self._held = None
        self._placement[i] = (receptacle, slot)
        self._set_pose(i, self._settled[key])

    def hold(self, name: str | None) -> None:
        """Make the agent hold ``name`` (it floats in front of the camera), or hold nothing (``None``)."""
        if name is None:
            if self._held is not None:
                raise ValueError("the held object must be put somewhere: use place_object")
            return
        i = self.index(name)
        if not self.objects[i].pickupable:
            raise ValueError(f"{name} is not pickupable")
        if self._held is not None and self._held != i:
            raise ValueError(f"already holding {self.names[self._held]}")
        self._held = i
        self._placement[i] = None
        self._set_pose(i, self.hand_pose())

    def placement(self, name: str) -> tuple[int, int] | None:
        """``(receptacle index, slot index)`` of a resting pickupable, ``None`` while it is held."""
        return self._placement[self.index(name)]

    def slots(self, receptacle: int) -> tuple[Slot, ...]:
        """Slots of receptacle number ``receptacle`` (index into :attr:`receptacles`)."""
        return self.objects[self._rec[receptacle]].slots

    def _set_pose(self, i: int, pose) -> None:
        if self._pose.get(i) != pose:
            p.resetBasePositionAndOrientation(
                self.objects[i].body, pose[0], pose[1], physicsClientId=self.client
            )
            self._pose[i] = pose

    # -------------------------------------------------------------------------------- physics
    def _settle(self, keys: Sequence[tuple[int, int, int]]) -> None:
        """Drop each ``(object, receptacle, slot)`` 2 mm above its slot and step until all rest.

        Objects in ``keys`` settle together (they never touch each other). Afterwards every object that
        had a pose is put back exactly there, so the world stays a function of its configuration;
        callers then move the settled object to its new pose.
        """
        cid = self.client
        movers = [k[0] for k in keys]
        for n, i in enumerate(movers):  # flush contacts left from an earlier pose
            p.resetBasePositionAndOrientation(
                self.objects[i].body, (_PARK + [2.0 * n, 0, 0]).tolist(), (0, 0, 0, 1), physicsClientId=cid
            )
        p.performCollisionDetection(physicsClientId=cid)
        for i, rec, slot_index in keys:
            slot = self.slots(rec)[slot_index]
            x, y, z = slot.position
            start = ((x, y, z + self.objects[i].mesh.bottom + _DROP), _yaw_quat(slot.yaw))
            p.resetBasePositionAndOrientation(self.objects[i].body, *start, physicsClientId=cid)
            p.resetBaseVelocity(self.objects[i].body, (0, 0, 0), (0, 0, 0), physicsClientId=cid)
        calm = 0
        for step in range(_SETTLE_MAX_STEPS):
            p.stepSimulation(physicsClientId=cid)
            moving = False
            for i in movers:
                lin, ang = p.getBaseVelocity(self.objects[i].body, physicsClientId=cid)
                if math.hypot(*lin) > _REST_LINEAR or math.hypot(*ang) > _REST_ANGULAR:
                    moving = True
                    break
            calm = 0 if moving else calm + 1
            if step + 1 >= _SETTLE_MIN_STEPS and calm >= 3:
                break
        for key in keys:
            position, orientation = p.getBasePositionAndOrientation(
                self.objects[key[0]].body, physicsClientId=cid
            )
            self._settled[key] = (tuple(position), tuple(orientation))
        for i, pose in self._pose.items():  # put every object back where its configuration says, bit for bit
            p.resetBasePositionAndOrientation(self.objects[i].body, pose[0], pose[1], physicsClientId=cid)
            p.resetBaseVelocity(self.objects[i].body, (0, 0, 0), (0, 0, 0), physicsClientId=cid)

    def settled_pose(
        self, name: str, receptacle: int, slot: int
    ) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Position and quaternion ``name`` comes to rest in on that slot (simulated once, then cached).

        Asking does not move anything: the world keeps its configuration.
        """
        key = (self.index(name), receptacle, slot)
        if key not in self._settled:
            self._settle([key])
        return self._settled[key]

    # ---------------------------------------------------------------------------------- camera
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
            _yaw_quat(yaw(self.agent[2]) + math.pi),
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
        """Rays from the camera to ``points``; True where the first hit is in ``allowed`` or nothing."""
        if len(points) == 0:
            return np.zeros(0, dtype=bool)
        cam = self.camera_position().tolist()
        held = self._held
        if held is not None:
            p.resetBasePositionAndOrientation(
                self.objects[held].body, _PARK.tolist(), (0, 0, 0, 1), physicsClientId=self.client
            )
        hits = p.rayTestBatch([cam] * len(points), points.tolist(), physicsClientId=self.client)
        if held is not None:
            pose = self._pose[held]
            p.resetBasePositionAndOrientation(
                self.objects[held].body, pose[0], pose[1], physicsClientId=self.client
            )
        first = np.array([h[0] for h in hits])
        return (first == -1) | (first == allowed)

    # ---------------------------------------------------------------------------------- queries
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
        """Boolean visibility of every object, in :attr:`names` order (rules in the module docstring)."""
        self._check_open()
        points = [self._static_points]
        owners = [self._static_owner]
        for i in self._pick:
            if i == self._held:
                continue
            obj = self.objects[i]
            position, orientation = self._pose[i]
            rotation = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
            points.append(obj.points @ rotation.T + np.asarray(position))
            owners.append(np.full(len(obj.points), i))
        points_all = np.vstack(points)
        owner_all = np.concatenate(owners)
        candidate = self._in_view(points_all)
        visible = np.zeros(len(self.objects), dtype=bool)
        idx = np.flatnonzero(candidate)
        ok = self._unblocked(points_all[idx], self._bodies[owner_all[idx]])
        visible[np.unique(owner_all[idx[ok]])] = True
        if self._held is not None:
            visible[self._held] = True
        return visible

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
        """What ``PickupObject`` would take: the closest visible pickupable object (ties by name)."""
        if self._held is not None:
            return None
        visible = self.visibility() if visible is None else visible
        distances = self.distances() if distances is None else distances
        best = min(((distances[i], self.names[i]) for i in self._pick if visible[i]), default=None)
        return None if best is None else best[1]

    def put_target(
        self, visible: np.ndarray | None = None, distances: np.ndarray | None = None
    ) -> tuple[int, int] | None:
        """Where ``PutObject`` would put the held object: ``(receptacle index, slot index)`` or ``None``."""
        if self._held is None:
            return None
        visible = self.visibility() if visible is None else visible
        distances = self.distances() if distances is None else distances
        taken = {pl for i, pl in self._placement.items() if pl is not None and i != self._held}
        cam = self.camera_position()
        order = sorted((distances[r], k) for k, r in enumerate(self._rec) if visible[r])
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

    # -------------------------------------------------------------------------------- rendering
    def _image(self, size: int, view: list[float], projection: list[float]) -> np.ndarray:
        renderer = p.ER_BULLET_HARDWARE_OPENGL if self.renderer == "egl" else p.ER_TINY_RENDERER
        _, _, rgba, _, _ = p.getCameraImage(
            size,
            size,
            view,
            projection,
            renderer=renderer,
            shadow=0,
            lightDirection=[1.0, -1.4, 2.5],
            lightColor=[1.0, 1.0, 1.0],
            lightAmbientCoeff=0.62,
            lightDiffuseCoeff=0.42,
            lightSpecularCoeff=0.02,
            flags=p.ER_NO_SEGMENTATION_MASK,
            physicsClientId=self.client,
        )
        return np.ascontiguousarray(np.reshape(rgba, (size, size, 4))[:, :, :3], dtype=np.uint8)

    def render_agent_view(self, size: int = 128) -> np.ndarray:
        """(size, size, 3) uint8 RGB frame from the agent's camera."""
        self._check_open()
        cam = self.camera_position()
        forward, _ = self.camera_axes()
        view = p.computeViewMatrix(
            cam.tolist(), (cam + forward).tolist(), [0, 0, 1], physicsClientId=self.client
        )
        projection = p.computeProjectionMatrixFOV(
            FIELD_OF_VIEW, 1.0, _NEAR, _FAR, physicsClientId=self.client
        )
        return self._image(size, view, projection)

    def render_topdown(self, size: int = 256) -> np.ndarray:
        """(size, size, 3) uint8 RGB view from straight above (north up), agent shown as a red ring."""
        self._check_open()
        cid = self.client
        x, y, rotation = self.agent
        cx, cy = cell_centre(x, y)
        forward, _ = self.camera_axes()
        p.resetBasePositionAndOrientation(
            self.scene.agent_marker, (cx, cy, 0.01), (0, 0, 0, 1), physicsClientId=cid
        )
        p.resetBasePositionAndOrientation(
            self.scene.agent_pointer,
            (cx + forward[0] * 0.13, cy + forward[1] * 0.13, 0.01),
            _yaw_quat(yaw(rotation)),
            physicsClientId=cid,
        )
        ceiling_pose = p.getBasePositionAndOrientation(self.scene.ceiling, physicsClientId=cid)
        p.resetBasePositionAndOrientation(self.scene.ceiling, (0, 0, -50), (0, 0, 0, 1), physicsClientId=cid)
        centre = ROOM_SIZE / 2
        eye = [centre, centre, _TOP_EYE_HEIGHT]
        view = p.computeViewMatrix(eye, [centre, centre, 0.0], [0, 1, 0], physicsClientId=cid)
        fov = math.degrees(2 * math.atan((centre + 0.15) / _TOP_EYE_HEIGHT))
        projection = p.computeProjectionMatrixFOV(
            fov, 1.0, _TOP_EYE_HEIGHT - 3.0, _TOP_EYE_HEIGHT + 1.0, physicsClientId=cid
        )
        try:
            return self._image(size, view, projection)
        finally:
            p.resetBasePositionAndOrientation(self.scene.ceiling, *ceiling_pose, physicsClientId=cid)
            p.resetBasePositionAndOrientation(
                self.scene.agent_marker, (0, 0, -20), (0, 0, 0, 1), physicsClientId=cid
            )
            p.resetBasePositionAndOrientation(
                self.scene.agent_pointer, (0, 0, -20), (0, 0, 0, 1), physicsClientId=cid
            )
