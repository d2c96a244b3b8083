"""The physics side of the kitchen: one layout in its own PyBullet DIRECT client, and named queries.

:class:`KitchenWorld` knows bodies, poses and the simulator's rules; it knows nothing of rewards or
episodes (dm_control's physics/task split). You *configure* it (``place_agent``, ``place_object``,
``hold``, ``set_open``) and *ask* it (:class:`kitchen_sim.queries.WorldQueries`: ``is_visible``,
``distance``, ``held_object``, ``resting_on``, and the targets of ``PickupObject``, ``PutObject`` and
``OpenObject``); :class:`kitchen_sim.dynamics.KitchenDynamics` turns that into a discrete state machine.

The simulator's rules (AI2-THOR's):

- *visible*: at least one of the object's sample points (its centre and a lattice just inside its
  box) lies in the camera frustum (90 degrees, horizon 0, at 1.5 m above the agent's cell centre), within
  ``visibility_distance`` (1.5 m) of the camera, and the ray from the camera to it first hits the object
  itself (or nothing). A held object is always visible and never blocks a ray.
- *distance*: camera to the object's centre, in metres (rounding is the dynamics' business).
- *PickupObject* takes the closest visible pickupable object.
- *PutObject* puts the held object on the closest visible receptacle (CounterTop, StoveBurner, and the
  appliances a task makes receptacles; a closed Fridge takes nothing) that has a free slot whose surface
  point is in view, within reach and unobstructed; of that receptacle's such slots, the one closest to
  the camera. The object is dropped 2 mm above the slot and PyBullet steps until it is at rest; the
  settled pose is cached per ``(object, receptacle, slot)``.
- *OpenObject* / *CloseObject* act on the closest visible openable object (a Fridge built as a
  receptacle); its door swings between its two poses.

Put-downs are deterministic and independent of history: small objects never collide with each other
(they rest on separate slots), so each settles against static furniture only, after its old contacts
are flushed. Closing the world (or garbage-collecting it) disconnects its client. A world cannot be
copied or pickled: its PyBullet client is a process-local handle.
"""

from __future__ import annotations

import math
import warnings
import weakref
from collections.abc import Collection, Sequence

import numpy as np

from kitchen_sim.bodies import SceneObject, Slot
from kitchen_sim.build import build_scene
from kitchen_sim.bullet import p
from kitchen_sim.capture import captured_fd
from kitchen_sim.geometry import (
    VISIBILITY_DISTANCE,
    yaw_quaternion,
)
from kitchen_sim.queries import PARK, WorldQueries
from kitchen_sim.rendering import RENDERERS, agent_view, load_egl, missing_meshes, topdown_view
from scenes.kitchen_layout import KitchenLayout

__all__ = ["RENDERERS", "KitchenWorld"]

_DROP = 0.002
_SETTLE_MIN_STEPS = 8
_SETTLE_MAX_STEPS = 240
_REST_LINEAR = 2e-3
_REST_ANGULAR = 2e-2


def _disconnect(client: int, plugin: int | None) -> None:
    """Free a client (idempotent: safe from ``close`` and from the garbage-collection finaliser)."""
    if p.isConnected(physicsClientId=client):
        if plugin is not None and plugin >= 0:
            p.unloadPlugin(plugin, physicsClientId=client)
        p.disconnect(physicsClientId=client)


class KitchenWorld(WorldQueries):
    """A layout built in a fresh PyBullet DIRECT client, with the agent and small objects placed.

    Args:
        layout: the kitchen to build.
        visibility_distance: AI2-THOR's ``visibilityDistance`` in metres.
        renderer: ``"tiny"`` (PyBullet's CPU TinyRenderer: headless, no GPU, deterministic, the
            default), ``"egl"`` (hardware OpenGL through the EGL plugin; ``RuntimeError`` if it cannot
            load, a warning if it cannot draw every mesh) or ``"auto"`` (EGL when the plugin loads and
            draws every mesh, else TinyRenderer with one warning; see :mod:`kitchen_sim.rendering`).
        receptacles: appliances to build as receptacles besides CounterTop and StoveBurner (``Fridge``,
            ``Sink``, ``Toaster``; a task's choice). A Fridge receptacle opens.

    The world starts in the layout's configuration: agent at the layout start, objects settled on their
    counters, doors closed. Use it as a context manager or call :meth:`close`.
    """

    def __init__(
        self,
        layout: KitchenLayout,
        *,
        visibility_distance: float = VISIBILITY_DISTANCE,
        renderer: str = "tiny",
        receptacles: Collection[str] = (),
    ):
        if renderer not in RENDERERS:
            raise ValueError(f"renderer must be one of {', '.join(RENDERERS)}, not {renderer!r}")
        if not visibility_distance > 0:
            raise ValueError(f"visibility_distance must be positive, not {visibility_distance!r}")
        self.layout = layout
        self.visibility_distance = float(visibility_distance)
        self.receptacle_types = tuple(sorted(receptacles))
        #: Meshes the EGL plugin could not draw (0 with TinyRenderer).
        self.missing_meshes = 0
        self._connect()
        try:
            self._setup(renderer)
        except BaseException:
            self.close()
            raise

    # ---------------------------------------------------------------------------- construction
    def _connect(self, plugin: int | None = None) -> None:
        self.client = p.connect(p.DIRECT)
        if self.client < 0:
            raise RuntimeError("PyBullet could not open a DIRECT physics client")
        self._plugin = plugin
        self._finalizer = weakref.finalize(self, _disconnect, self.client, None)
        cid = self.client
        p.setPhysicsEngineParameter(deterministicOverlappingPairs=1, physicsClientId=cid)
        p.setGravity(0, 0, -9.81, physicsClientId=cid)
        p.setTimeStep(1 / 240, physicsClientId=cid)

    def _setup(self, renderer: str) -> None:
        self.renderer = "tiny"
        if renderer == "tiny":
            self._build()
            return
        with captured_fd(1) as output:
            plugin = load_egl(self.client)
            if plugin >= 0:
                self._plugin = plugin
                self.renderer = "egl"
                self._finalizer.detach()
                self._finalizer = weakref.finalize(self, _disconnect, self.client, plugin)
                self._build()
        if plugin < 0:
            if renderer == "egl":
                raise RuntimeError("the EGL renderer plugin is not available (use renderer='tiny' or 'auto')")
            self._build()
            return
        missing = missing_meshes(output.text)
        if not missing:
            return
        if renderer == "egl":
            self.missing_meshes = missing
            warnings.warn(
                f"the EGL renderer cannot draw {missing} meshes of this kitchen (they are missing from "
                "its frames); renderer='tiny' draws them",
                RuntimeWarning,
                stacklevel=3,
            )
            return
        warnings.warn(
            "renderer='auto': the EGL renderer cannot draw this kitchen's meshes; using TinyRenderer",
            RuntimeWarning,
            stacklevel=3,
        )
        self.close()
        self.renderer = "tiny"
        self._connect()
        self._build()

    def _build(self) -> None:
        cid = self.client
        self.scene = build_scene(cid, self.layout, self.receptacle_types)
        self.objects: tuple[SceneObject, ...] = self.scene.objects
        self.names: tuple[str, ...] = tuple(o.name for o in self.objects)
        self._index = {name: i for i, name in enumerate(self.names)}
        self.pickupables: tuple[str, ...] = tuple(o.name for o in self.objects if o.pickupable)
        self.receptacles: tuple[str, ...] = tuple(o.name for o in self.objects if o.receptacle)
        self.openables: tuple[str, ...] = tuple(o.name for o in self.objects if o.openable)
        self._pick = [self._index[n] for n in self.pickupables]
        self._rec = [self._index[n] for n in self.receptacles]
        pickups = [self.objects[i].body for i in self._pick]
        for a in range(len(pickups)):
            for b in range(a + 1, len(pickups)):
                p.setCollisionFilterPair(pickups[a], pickups[b], -1, -1, 0, physicsClientId=cid)
        #: Open state of every openable object (index -> bool); doors start closed.
        self._opened: dict[int, bool] = {self._index[n]: False for n in self.openables}
        self._ray_alias = {o.door.body: o.body for o in self.objects if o.door is not None}

        # Static sample points and centres, concatenated once; pickupables are transformed per pose.
        self._static = [i for i, o in enumerate(self.objects) if not o.pickupable]
        self._static_points = np.vstack([self.objects[i].points for i in self._static])
        self._static_owner = np.concatenate([[i] * len(self.objects[i].points) for i in self._static])
        self._centres = np.zeros((len(self.objects), 3))
        for i in self._static:
            self._centres[i] = self.objects[i].centre
        self._bodies = np.array([o.body for o in self.objects])
        self._static_view: dict[tuple[int, int, int], tuple[np.ndarray, np.ndarray]] = {}  # per agent pose
        self._points_at: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}  # per (object, pose)

        self._settled: dict[tuple[int, int, int], tuple[tuple[float, ...], tuple[float, ...]]] = {}
        self._pose: dict[int, tuple[tuple[float, ...], tuple[float, ...]]] = {}
        self._placement: dict[int, tuple[int, int] | None] = {}
        self._held: int | None = None
        self.agent = (self.layout.agent.x, self.layout.agent.y, self.layout.agent.rotation)
        self._settle([(i, *self.objects[i].initial) for i in self._pick])
        for i in self._pick:
            self._placement[i] = self.objects[i].initial
            self._set_pose(i, self._settled[(i, *self.objects[i].initial)])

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

    def __reduce_ex__(self, protocol):
        raise TypeError(
            "a KitchenWorld owns a PyBullet client and cannot be copied or pickled; build another from "
            "its layout (a kitchen env rebuilds its own when copied)"
        )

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

    def set_open(self, name: str, is_open: bool) -> None:
        """Open or close openable object ``name`` (its door moves to the matching pose)."""
        i = self.index(name)
        door = self.objects[i].door
        if door is None:
            raise ValueError(f"{name} does not open (openable: {', '.join(self.openables) or 'none'})")
        if self._opened[i] != bool(is_open):
            pose = door.opened if is_open else door.closed
            p.resetBasePositionAndOrientation(door.body, pose[0], pose[1], physicsClientId=self.client)
            self._opened[i] = bool(is_open)

    def is_open(self, name: str) -> bool:
        """Whether openable object ``name`` is open."""
        i = self.index(name)
        if i not in self._opened:
            raise ValueError(f"{name} does not open")
        return self._opened[i]

    def placement(self, name: str) -> tuple[int, int] | None:
        """``(receptacle index, slot index)`` of a resting pickupable, ``None`` while it is held."""
        return self._placement[self.index(name)]

    def pose(self, i: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Position and quaternion of pickupable object number ``i`` (index into :attr:`names`)."""
        return self._pose[i]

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
                self.objects[i].body, (PARK + [2.0 * n, 0, 0]).tolist(), (0, 0, 0, 1), physicsClientId=cid
            )
        p.performCollisionDetection(physicsClientId=cid)
        for i, rec, slot_index in keys:
            slot = self.slots(rec)[slot_index]
            x, y, z = slot.position
            start = ((x, y, z + self.objects[i].mesh.bottom + _DROP), yaw_quaternion(slot.yaw))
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

    # -------------------------------------------------------------------------------- rendering
    def render_agent_view(self, size: int = 128) -> np.ndarray:
        """(size, size, 3) uint8 RGB frame from the agent's camera."""
        self._check_open()
        return agent_view(self, size)

    def render_topdown(self, size: int = 256) -> np.ndarray:
        """(size, size, 3) uint8 RGB view from straight above (north up), agent shown as a red ring."""
        self._check_open()
        return topdown_view(self, size)
