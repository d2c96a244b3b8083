"""The kitchen as a discrete state machine: ``transition``, ``metadata`` and ``state_vector`` on any state.

:class:`KitchenDynamics` wraps a :class:`kitchen_sim.world.KitchenWorld` and answers questions about
*any* :class:`kitchen_sim.state.KitchenState` without replaying history: it configures the world to
that state (cheap: only poses that differ are reset; put-down poses are simulated once and cached),
then asks the world. A graph search or a tabular learner can therefore call ``transition(s, a)`` on
states in any order.

With ``cache=True`` (the default) observations are memoised per state and transitions per
``(state, action)`` (FIFO-bounded by ``cache_size`` states); results are identical to ``cache=False``
(a test checks this over many random episodes), just faster when states repeat.

State vector (:attr:`variable_names`; :attr:`variable_groups` maps each variable to its group: ``agent``
for the agent's three, the object's name for each object's):

====================================  ==================================================================
``agent.x``, ``agent.y``              grid cell, 0..15
``agent.rotation``                    0 north, 1 east, 2 south, 3 west
``<Name>.visible``                    1 if visible (AI2-THOR's rule, see :mod:`kitchen_sim.world`), else 0
``<Name>.distance``                   camera to object centre, rounded half up to 0.25 m
``<Name>.isPickedUp``                 pickupable objects: 1 while held
``<Name>.parentReceptacle``           pickupable objects: index of the receptacle it rests on in
                                      :attr:`receptacles` (``CounterTop_*`` then ``StoveBurner_*``),
                                      -1 while held
``<Name>.receptacle``                 receptacle objects (CounterTop, StoveBurner, and the appliances a
                                      task makes receptacles): always 1, AI2-THOR's "can hold objects"
                                      flag (the dissertation's Table 4.2 attribute)
``<Name>.isOpen``                     openable objects (a Fridge built as a receptacle): 1 while open
====================================  ==================================================================

Objects appear in name order (``Apple``, ``Bowl_1``, ``Bowl_2``, ``CounterTop_1``, ...). The dynamics
knows no task: which objects a task lets move, and when it is done, is :mod:`kitchen_sim.tasks`'
business. Metadata dicts are built by :mod:`kitchen_sim.metadata`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kitchen_sim.geometry import CAMERA_HEIGHT, DISTANCE_STEP, ROOM_SIZE, round_distance
from kitchen_sim.metadata import metadata, thor_object_id
from kitchen_sim.state import EMPTY_HAND, HELD, Action, KitchenState
from kitchen_sim.world import KitchenWorld
from scenes.kitchen_layout import DIRECTIONS, KitchenLayout

__all__ = ["MAX_DISTANCE", "KitchenDynamics"]

MAX_DISTANCE = round_distance(float(np.sqrt(2 * ROOM_SIZE**2 + CAMERA_HEIGHT**2))) + DISTANCE_STEP


@dataclass(frozen=True)
class _Observation:
    """What the world reports in one state (read-only arrays, in object order)."""

    visible: np.ndarray
    distance: np.ndarray  # metres, unrounded
    centres: np.ndarray
    vector: np.ndarray
    # The same as plain Python values, for building metadata dicts quickly.
    visible_list: list[bool]
    rounded_list: list[float]
    positions: list[tuple[float, float, float]]
    orientations: list[tuple[float, ...] | None]  # quaternion of every small object (None: furniture)


class KitchenDynamics:
    """Transitions, metadata and state vectors of one kitchen over :class:`KitchenState` s.

    The dynamics owns its world's configuration: move the agent or objects through it (or
    :meth:`configure`), not through the world directly, or the cached configuration goes stale.

    Args:
        world: the physics world (owned by the caller unless built by :meth:`from_layout`).
        cache: memoise observations and transitions per state.
        cache_size: most states kept in each cache (oldest dropped first).
    """

    def __init__(self, world: KitchenWorld, *, cache: bool = True, cache_size: int = 50_000):
        if cache_size < 1:
            raise ValueError(f"cache_size must be positive, not {cache_size!r}")
        self.world = world
        self.cache = bool(cache)
        self.cache_size = int(cache_size)
        self.layout: KitchenLayout = world.layout
        self.names = world.names
        self.pickupables = world.pickupables
        self.receptacles = world.receptacles
        self.openables = world.openables
        self._pick_names = {name: k for k, name in enumerate(self.pickupables)}
        self._open_names = {name: k for k, name in enumerate(self.openables)}
        self._object_pick = [self._pick_names.get(name, -1) for name in self.names]
        self.pick_object = [world.index(name) for name in self.pickupables]
        self.rec_object = [world.index(name) for name in self.receptacles]
        rec_numbers = {name: r for r, name in enumerate(self.receptacles)}
        self.object_rec = [rec_numbers.get(name, -1) for name in self.names]
        self._pick_set = frozenset(self.pick_object)
        self.object_ids = [obj.object_id for obj in world.objects]
        self.thor_ids = [thor_object_id(i) for i in self.object_ids]
        self._build_variables()
        self._observations: dict[KitchenState, _Observation] = {}
        self._next: dict[tuple[KitchenState, int], KitchenState] = {}
        self._configured: KitchenState | None = None
        self._free = frozenset(self.layout.reachable_cells())

    @classmethod
    def from_layout(cls, layout: KitchenLayout, *, cache: bool = True, **world_kwargs) -> KitchenDynamics:
        """Build a world for ``layout`` (``world_kwargs`` go to :class:`KitchenWorld`; closed by
        :meth:`close`) and its dynamics."""
        return cls(KitchenWorld(layout, **world_kwargs), cache=cache)

    def close(self) -> None:
        """Close the underlying world."""
        self.world.close()

    # ------------------------------------------------------------------------------- variables
    def _build_variables(self) -> None:
        names = ["agent.x", "agent.y", "agent.rotation"]
        groups: dict[str, str] = {name: "agent" for name in names}
        self._vis_idx, self._dist_idx, self._held_idx, self._parent_idx, self._rec_idx = [], [], [], [], []
        self._held_owner = []
        self._open_idx, self._open_owner = [], []
        low, high = [0.0, 0.0, 0.0], [15.0, 15.0, 3.0]
        for obj in self.world.objects:
            own = [f"{obj.name}.visible", f"{obj.name}.distance"]
            self._vis_idx.append(len(names))
            self._dist_idx.append(len(names) + 1)
            low += [0.0, 0.0]
            high += [1.0, MAX_DISTANCE]
            if obj.pickupable:
                own += [f"{obj.name}.isPickedUp", f"{obj.name}.parentReceptacle"]
                self._held_idx.append(len(names) + 2)
                self._parent_idx.append(len(names) + 3)
                self._held_owner.append(self._pick_names[obj.name])
                low += [0.0, -1.0]
                high += [1.0, float(len(self.receptacles) - 1)]
            if obj.receptacle:
                own.append(f"{obj.name}.receptacle")
                self._rec_idx.append(len(names) + len(own) - 1)
                low.append(0.0)
                high.append(1.0)
            if obj.openable:
                own.append(f"{obj.name}.isOpen")
                self._open_idx.append(len(names) + len(own) - 1)
                self._open_owner.append(self._open_names[obj.name])
                low.append(0.0)
                high.append(1.0)
            names += own
            groups.update({name: obj.name for name in own})
        self.variable_names: tuple[str, ...] = tuple(names)
        #: Group label of every variable (``factoring.domain.Domain`` convention): ``"agent"`` for the
        #: agent's three, the object's name for each object's own.
        self.variable_groups: dict[str, str] = groups
        self.vector_low = np.array(low, dtype=np.float32)
        self.vector_high = np.array(high, dtype=np.float32)

    # ---------------------------------------------------------------------------------- states
    def initial_state(
        self, x: int | None = None, y: int | None = None, rotation: int | None = None
    ) -> KitchenState:
        """The layout's configuration with the agent at ``(x, y, rotation)`` (default: the layout start).

        Objects rest where the layout puts them; every door is closed.
        """
        start = self.layout.agent
        state = KitchenState(
            start.x if x is None else int(x),
            start.y if y is None else int(y),
            start.rotation if rotation is None else int(rotation),
            EMPTY_HAND,
            tuple(self.world.objects[self.world.index(name)].initial for name in self.pickupables),
            (0,) * len(self.openables),
        )
        self.check_state(state)
        return state

    def start_states(self) -> tuple[KitchenState, ...]:
        """Every valid start: each reachable cell, each rotation, objects where the layout puts them."""
        base = self.initial_state()
        return tuple(
            base._replace(x=x, y=y, rotation=r)
            for (x, y) in sorted(self._free, key=lambda c: (c[1], c[0]))
            for r in range(4)
        )

    def check_state(self, state: KitchenState) -> None:
        """Raise ``ValueError`` naming the problem unless ``state`` is a consistent state of this kitchen."""
        if not isinstance(state, tuple) or len(state) != 6:
            raise ValueError(f"a kitchen state is (x, y, rotation, held, placements, opened), not {state!r}")
        x, y, rotation, held, placements, opened = state
        if (x, y) not in self._free:
            raise ValueError(f"agent cell ({x}, {y}) is not reachable free floor")
        if rotation not in (0, 1, 2, 3):
            raise ValueError(f"rotation must be 0..3, not {rotation!r}")
        if len(placements) != len(self.pickupables):
            raise ValueError(f"need {len(self.pickupables)} placements, got {len(placements)}")
        if len(opened) != len(self.openables) or any(v not in (0, 1) for v in opened):
            raise ValueError(f"need {len(self.openables)} open flags (0 or 1), got {opened!r}")
        if not (held == EMPTY_HAND or 0 <= held < len(self.pickupables)):
            raise ValueError(f"held must be -1 or a pickupable index, not {held!r}")
        seen = set()
        for k, placement in enumerate(placements):
            if k == held:
                if tuple(placement) != HELD:
                    raise ValueError(f"held object {self.pickupables[k]} must have placement (-1, -1)")
                continue
            rec, slot = placement
            if not (0 <= rec < len(self.receptacles)) or not (0 <= slot < len(self.world.slots(rec))):
                raise ValueError(f"{self.pickupables[k]}: no slot {slot} on receptacle {rec}")
            if (rec, slot) in seen:
                raise ValueError(f"two objects on slot {slot} of {self.receptacles[rec]}")
            seen.add((rec, slot))

    def configure(self, state: KitchenState) -> None:
        """Pose the world as ``state`` says (only what differs from the current configuration moves)."""
        if self._configured == state:
            return
        world = self.world
        world.place_agent(state.x, state.y, state.rotation)
        for k, name in enumerate(self.pickupables):
            if k != state.held:
                rec, slot = state.placements[k]
                if world.placement(name) != (rec, slot):
                    world.place_object(name, rec, slot)
        if state.held != EMPTY_HAND:
            world.hold(self.pickupables[state.held])
        for k, name in enumerate(self.openables):
            world.set_open(name, bool(state.opened[k]))
        self._configured = state

    # --------------------------------------------------------------------------------- observe
    def _remember(self, store: dict, key, value) -> None:
        if not self.cache:
            return
        if len(store) >= self.cache_size:
            del store[next(iter(store))]
        store[key] = value

    def observe(self, state: KitchenState) -> _Observation:
        """Visibility, distances, centres and the state vector of ``state`` (memoised if caching)."""
        found = self._observations.get(state) if self.cache else None
        if found is not None:
            return found
        self.configure(state)
        world = self.world
        visible = world.visibility()
        centres = world.centres()
        distance = np.linalg.norm(centres - world.camera_position(), axis=1)
        vector = np.empty(len(self.variable_names), dtype=np.float32)
        vector[0:3] = (state.x, state.y, state.rotation)
        vector[self._vis_idx] = visible
        vector[self._dist_idx] = np.floor(distance / DISTANCE_STEP + 0.5) * DISTANCE_STEP
        held_flags = [1.0 if k == state.held else 0.0 for k in self._held_owner]
        vector[self._held_idx] = held_flags
        vector[self._parent_idx] = [state.placements[k][0] for k in self._held_owner]
        vector[self._rec_idx] = 1.0
        vector[self._open_idx] = [state.opened[k] for k in self._open_owner]
        pickups = self._pick_set
        for array in (visible, distance, centres, vector):
            array.setflags(write=False)
        observation = _Observation(
            visible,
            distance,
            centres,
            vector,
            visible.tolist(),
            vector[self._dist_idx].astype(float).tolist(),
            [tuple(row) for row in np.round(centres, 4).tolist()],
            [world.pose(i)[1] if i in pickups else None for i in range(len(self.names))],
        )
        self._remember(self._observations, state, observation)
        return observation

    def state_vector(self, state: KitchenState) -> np.ndarray:
        """The named state vector (float32, a fresh copy) of ``state``."""
        return self.observe(state).vector.copy()

    def metadata(self, state: KitchenState, thor: bool = False) -> dict:
        """AI2-THOR-like metadata of ``state`` (a fresh dict; see :func:`kitchen_sim.metadata.metadata`).

        ``thor=True`` gives AI2-THOR's conventions (y-up positions, rotations in degrees).
        """
        return metadata(self, state, self.observe(state), thor)

    # ------------------------------------------------------------------------------ transition
    def transition(self, state: KitchenState, action: int) -> KitchenState:
        """The state after ``action`` (an :class:`Action` or its index).

        An action that cannot apply changes nothing.
        """
        key = (state, int(action))
        if self.cache:
            found = self._next.get(key)
            if found is not None:
                return found
        nxt = self._apply(state, key[1])
        self._remember(self._next, key, nxt)
        return nxt

    def _apply(self, state: KitchenState, action: int) -> KitchenState:
        if action == Action.RotateRight:
            return state._replace(rotation=(state.rotation + 1) % 4)
        if action == Action.RotateLeft:
            return state._replace(rotation=(state.rotation + 3) % 4)
        if action == Action.MoveAhead:
            dx, dy = DIRECTIONS[state.rotation]
            cell = (state.x + dx, state.y + dy)
            return state._replace(x=cell[0], y=cell[1]) if cell in self._free else state
        if action not in _INTERACTIONS:
            raise ValueError(
                f"unknown action {action!r} ({', '.join(f'{a.value} {a.name}' for a in Action)})"
            )
        holding = state.held != EMPTY_HAND
        if (action == Action.PickupObject and holding) or (action == Action.PutObject and not holding):
            return state
        if action in (Action.OpenObject, Action.CloseObject) and not self.openables:
            return state
        obs = self.observe(state)
        self.configure(state)
        world = self.world
        placements = list(state.placements)
        if action == Action.PickupObject:
            name = world.pickup_target(obs.visible, obs.distance)
            if name is None:
                return state
            k = self._pick_names[name]
            placements[k] = HELD
            return state._replace(held=k, placements=tuple(placements))
        if action == Action.PutObject:
            target = world.put_target(obs.visible, obs.distance)
            if target is None:
                return state
            placements[state.held] = target
            return state._replace(held=EMPTY_HAND, placements=tuple(placements))
        name = world.openable_target(obs.visible, obs.distance)
        want = 1 if action == Action.OpenObject else 0
        if name is None or state.opened[self._open_names[name]] == want:
            return state
        opened = list(state.opened)
        opened[self._open_names[name]] = want
        return state._replace(opened=tuple(opened))


_INTERACTIONS = (Action.PickupObject, Action.PutObject, Action.OpenObject, Action.CloseObject)
