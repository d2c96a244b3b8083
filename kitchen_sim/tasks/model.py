"""A task applied to one kitchen: restricted transitions, reward, success, observations, skill sets.

:class:`TaskModel` joins a :class:`kitchen_sim.tasks.base.KitchenTask` and the
:class:`kitchen_sim.dynamics.KitchenDynamics` of one layout. Both the gymnasium env
(:mod:`kitchen_sim.env`) and the tabulation behind the factoring domain (:mod:`kitchen_sim.tabulation`)
call :meth:`TaskModel.step` and :meth:`TaskModel.observation`, so the env is exactly the task the
experiments learn on.

Observation (the named vector the factoring reads)
    The dynamics' state vector with two changes, both so that a value means the same in every kitchen
    (factored options carry values from one kitchen to another by variable *name*):

    - ``receptacle_code="type"`` (default): ``<Name>.parentReceptacle`` holds the *type* of the
      receptacle the object rests on — its position in :data:`~kitchen_sim.tasks.base.RECEPTACLE_TYPES`
      (``0`` CounterTop, ``1`` StoveBurner, ``2`` Sink, ``3`` Toaster, ``4`` Fridge), ``-1`` while held —
      instead of its index in this layout's receptacle list. ``"index"`` keeps the dynamics' value.
    - ``bearing=True`` (default) appends ``<Name>.bearing`` for every object (group: the object): the
      quarter of the floor plane its centre lies in relative to the agent's heading — ``0`` ahead,
      ``1`` right, ``2`` behind, ``3`` left (ties go ahead/behind; a held object is ahead). AI2-THOR
      reports locations in world coordinates, which differ from kitchen to kitchen; in the agent's frame
      they carry over, as the grid's egocentric view does in §4.4. Without it a policy acting on an
      object's ``visible`` and ``distance`` alone cannot tell which way to turn.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from kitchen_sim.dynamics import KitchenDynamics
from kitchen_sim.geometry import VISIBILITY_DISTANCE, cell_centre
from kitchen_sim.state import EMPTY_HAND, Action, KitchenState
from kitchen_sim.tasks.base import RECEPTACLE_TYPES, KitchenTask
from scenes.kitchen_layout import DIRECTIONS, KitchenLayout

__all__ = ["RECEPTACLE_CODINGS", "TaskModel"]

RECEPTACLE_CODINGS = ("type", "index")
_BEARING_AHEAD, _BEARING_RIGHT, _BEARING_BEHIND, _BEARING_LEFT = 0.0, 1.0, 2.0, 3.0


class TaskModel:
    """One task in one kitchen (module docstring). Owns ``dynamics`` when built by :meth:`from_layout`.

    Raises ``ValueError`` if the kitchen lacks an object or receptacle type the task needs.
    """

    def __init__(
        self,
        task: KitchenTask,
        dynamics: KitchenDynamics,
        *,
        receptacle_code: str = "type",
        bearing: bool = True,
    ):
        if receptacle_code not in RECEPTACLE_CODINGS:
            raise ValueError(f"receptacle_code must be one of {RECEPTACLE_CODINGS}, got {receptacle_code!r}")
        missing = task.missing(dynamics.layout)
        if missing:
            raise ValueError(f"layout {dynamics.layout.name or '?'} cannot host {task.name}: {missing}")
        self.task = task
        self.dynamics = dynamics
        self.receptacle_code = receptacle_code
        self.bearing = bool(bearing)
        self.actions = task.actions
        world = dynamics.world
        types = {name: world.objects[world.index(name)].type for name in world.names}
        self.object_types: dict[str, str] = {name: types[name] for name in dynamics.names}
        """Every object group of the observation -> its class (AI2-THOR type): ``Mug_2`` -> ``Mug``."""
        self.pick_types = tuple(types[name] for name in dynamics.pickupables)
        self.receptacle_types = tuple(types[name] for name in dynamics.receptacles)
        self._stage_objects = [
            tuple(k for k, t in enumerate(self.pick_types) if t == stage.obj) for stage in task.stages
        ]
        self._stage_targets = [
            frozenset(r for r, t in enumerate(self.receptacle_types) if t == stage.target)
            for stage in task.stages
        ]
        self._stage_doors = [
            tuple(k for k, name in enumerate(dynamics.openables) if types[name] == stage.target)
            for stage in task.stages
        ]
        self._n_stages = len(task.stages)
        self._build_variables()
        self._cache: dict[KitchenState, np.ndarray] = {}

    @classmethod
    def from_layout(
        cls,
        task: KitchenTask,
        layout: KitchenLayout,
        *,
        visibility_distance: float = VISIBILITY_DISTANCE,
        renderer: str = "tiny",
        cache: bool = True,
        receptacle_code: str = "type",
        bearing: bool = True,
    ) -> TaskModel:
        """Build the world the task needs (its receptacles) for ``layout``; :meth:`close` closes it."""
        missing = task.missing(layout)
        if missing:  # before PyBullet is touched
            raise ValueError(f"layout {layout.name or '?'} cannot host {task.name}: {missing}")
        dynamics = KitchenDynamics.from_layout(
            layout,
            cache=cache,
            visibility_distance=visibility_distance,
            renderer=renderer,
            receptacles=task.receptacles,
        )
        try:
            return cls(task, dynamics, receptacle_code=receptacle_code, bearing=bearing)
        except BaseException:
            dynamics.close()
            raise

    def close(self) -> None:
        """Close the dynamics' world."""
        self.dynamics.close()

    # ------------------------------------------------------------------------------ variables
    def _build_variables(self) -> None:
        dyn = self.dynamics
        names = list(dyn.variable_names)
        groups = dict(dyn.variable_groups)
        low, high = list(dyn.vector_low), list(dyn.vector_high)
        self._parent_columns = np.array([j for j, n in enumerate(names) if n.endswith(".parentReceptacle")])
        codes = [RECEPTACLE_TYPES.index(t) for t in self.receptacle_types]
        self._codes = np.array(codes, dtype=np.float64)
        if self.receptacle_code == "type":
            for j in self._parent_columns:
                high[j] = float(len(RECEPTACLE_TYPES) - 1)
        if self.bearing:
            bearings = [f"{name}.bearing" for name in dyn.names]
            names += bearings
            groups.update({variable: variable.rsplit(".", 1)[0] for variable in bearings})
            low += [0.0] * len(bearings)
            high += [3.0] * len(bearings)
        self.variable_names: tuple[str, ...] = tuple(names)
        self.variable_groups: dict[str, str] = groups
        self.low = np.array(low, dtype=np.float32)
        self.high = np.array(high, dtype=np.float32)

    # --------------------------------------------------------------------------------- states
    def start_states(self) -> tuple[KitchenState, ...]:
        """The task's start distribution (uniform over these): every reachable pose, the layout's objects."""
        return self.dynamics.start_states()

    def initial_state(
        self, x: int | None = None, y: int | None = None, rotation: int | None = None
    ) -> KitchenState:
        """The layout's configuration with the agent at ``(x, y, rotation)`` (default: the layout start)."""
        return self.dynamics.initial_state(x, y, rotation)

    def stage_done(self, state: KitchenState, stage: int) -> bool:
        """Whether an object of stage ``stage``'s type rests on a receptacle of its target type."""
        targets, placements = self._stage_targets[stage], state.placements
        for k in self._stage_objects[stage]:  # a plain loop: this runs for every step of every search
            if placements[k][0] in targets:
                return True
        return False

    def current_stage(self, state: KitchenState) -> int:
        """The first stage not done (``len(task.stages)`` when the task is done)."""
        for k in range(self._n_stages):
            if not self.stage_done(state, k):
                return k
        return self._n_stages

    def success(self, state: KitchenState) -> bool:
        """Whether every stage is done (the task's goal; terminal)."""
        return self.current_stage(state) == self._n_stages

    def step(self, state: KitchenState, action: int) -> tuple[KitchenState, float, bool]:
        """``(next state, reward, terminated)`` of action index ``action`` (into :attr:`actions`).

        A done state is absorbing (reward 0, terminated). Otherwise the dynamics' transition, except
        that picking up an object that is not the current stage's, or a put-down that does not complete
        the current stage (unless ``put_anywhere``), changes nothing.
        """
        if self.success(state):
            return state, 0.0, True
        act = self.actions[action]
        successor = self.dynamics.transition(state, act)
        if successor != state and act in (Action.PickupObject, Action.PutObject):
            k = self.current_stage(state)
            if act == Action.PickupObject:
                if successor.held not in self._stage_objects[k]:
                    successor = state
            elif not self.task.put_anywhere and not self.stage_done(successor, k):
                successor = state
        done = self.success(successor)
        return successor, self.task.goal_reward if done else self.task.step_reward, done

    def value_referents(self) -> dict[str, dict[float, tuple[str, ...]]]:
        """Per ``<Name>.parentReceptacle`` variable, per value: the receptacle objects that value names.

        Under ``receptacle_code="type"`` a code names every receptacle of that type in this kitchen
        (``1`` → both ``StoveBurner`` s), under ``"index"`` the one receptacle at that index; ``-1``
        (held) names none. The portable-option reading (:mod:`factoring.target_view`) reads it.
        """
        receptacles = self.dynamics.receptacles
        if self.receptacle_code == "type":
            named: dict[float, tuple[str, ...]] = {}
            for name, kind in zip(receptacles, self.receptacle_types):
                code = float(RECEPTACLE_TYPES.index(kind))
                named[code] = (*named.get(code, ()), name)
        else:
            named = {float(k): (name,) for k, name in enumerate(receptacles)}
        return {self.variable_names[j]: dict(named) for j in self._parent_columns}

    # ---------------------------------------------------------------------------- observation
    def observation(self, state: KitchenState) -> np.ndarray:
        """The named vector of ``state`` (float64, read-only; see the module docstring)."""
        found = self._cache.get(state)
        if found is not None:
            return found
        obs = self.dynamics.observe(state)
        row = obs.vector.astype(np.float64)
        if self.receptacle_code == "type" and len(self._parent_columns):
            column = row[self._parent_columns]
            resting = column >= 0
            column[resting] = self._codes[column[resting].astype(np.int64)]
            row[self._parent_columns] = column
        if self.bearing:
            row = np.concatenate([row, _bearings(obs.centres, state)])
        row.setflags(write=False)
        if self.dynamics.cache:
            if len(self._cache) >= self.dynamics.cache_size:
                del self._cache[next(iter(self._cache))]
            self._cache[state] = row
        return row

    # --------------------------------------------------------------------------------- skills
    def skill_masks(self, states: Sequence[KitchenState]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """``{skill name: (initiation mask, termination mask)}`` over ``states`` (see :class:`Skill`)."""
        initial = self.initial_state().placements
        stage = np.array([self.current_stage(s) for s in states])
        empty = np.array([s.held == EMPTY_HAND for s in states])
        masks: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        for skill in self.task.skills():
            k = skill.stage
            objects, doors = self._stage_objects[k], self._stage_doors[k]
            holding = np.array([s.held in objects for s in states])
            door_open = np.array([any(s.opened[d] for d in doors) for s in states]) if doors else None
            if skill.kind == "open":
                masks[skill.name] = ((stage == k) & ~door_open, door_open.copy())
            elif skill.kind == "pickup":
                in_place = np.array([any(s.placements[j] == initial[j] for j in objects) for s in states])
                masks[skill.name] = ((stage == k) & empty & in_place, holding)
            else:
                ready = holding & (stage == k) if door_open is None else holding & (stage == k) & door_open
                masks[skill.name] = (ready, np.array([self.stage_done(s, k) for s in states]))
        for initiation, termination in masks.values():
            initiation.setflags(write=False)
            termination.setflags(write=False)
        return masks


def _bearings(centres: np.ndarray, state: KitchenState) -> np.ndarray:
    """``<Name>.bearing`` of every object in ``state`` (module docstring)."""
    cx, cy = cell_centre(state.x, state.y)
    dx, dy = DIRECTIONS[state.rotation]
    rel_x, rel_y = centres[:, 0] - cx, centres[:, 1] - cy
    ahead = rel_x * dx + rel_y * dy
    right = rel_x * dy - rel_y * dx
    return np.where(
        np.abs(ahead) >= np.abs(right),
        np.where(ahead >= 0, _BEARING_AHEAD, _BEARING_BEHIND),
        np.where(right > 0, _BEARING_RIGHT, _BEARING_LEFT),
    )
