"""The grid suite as an OO-MDP for DOORMAX: the dissertation's Table 4.1, adapted to :mod:`factoring.doormax`.

Object classes (Table 4.1, plus Goal, and the §4.5 variables when asked for):

===============  ===================================  ==================================================
class            attributes                           notes
===============  ===================================  ==================================================
Agent            x, y, direction (0 E, 1 S, 2 W, 3 N)  learned
Key              x, y, colour, collected (0/1)        only ``collected`` is learned; one per pair
Door             x, y, colour, opened (0/1)           only ``opened`` is learned; one per pair
Wall             x, y                                 static: the layout's wall cells
Goal             x, y                                 static (an addition, see below)
Sensor           value                                learned; one per noisy variable ``noise<i>`` (§4.5)
WallDistance     x, y, value                          only with ``include_redundant``; ``value`` learned
===============  ===================================  ==================================================

Conditions. Global (one bit per state): ``direction=east/south/west/north``;
``touchingN/E/S/W(agent, wall)`` (a wall cell, or outside the grid, next to the agent on that side);
``touchingN/E/S/W(agent, key)`` (a key still lying on the floor there);
``touchingN/E/S/W(agent, lockedDoor)``; ``on(agent, goal)``. Per key: ``facing(agent, key)``,
``key.collected``. Per door: ``facing(agent, door)``, ``door.opened``, ``holdsKey(agent, door)`` (the key
of the door's colour is collected).

Choices, and why:

* The dissertation's conditions are ``touchingN/E/S/W(agent, object)`` and ``direction``; with them
  ``forward`` is one conjunction per direction (``x += 1`` under ``direction=east`` and not touching a
  wall, a key or a locked door on the east). Only *locked* doors and keys *on the floor* block, so those
  are the objects the touching terms look at: with any-door touching, an open and a locked door in front
  would give the same condition and DOORMAX would rightly declare ``forward`` unlearnable.
* ``facing(agent, o)`` is ``touching<direction>(agent, o)`` for the agent's own direction, folded into
  one per-object term: "pick up" changes the key in front, whichever side that is, and as a disjunction
  over four directions it would not be a conjunction DOORMAX can learn.
* **Goal** and ``on(agent, goal)`` are an addition to Table 4.1: DOORMAX here learns rewards too, and
  "+100 for entering the goal" is the literal ``on(agent, goal)`` of the next state.
* Noisy variables are objects of a Sensor class by default (``include_noise``): they are in every
  observation, so an OO-MDP of the observation carries them, and their random values make every
  (action, Sensor.value) unlearnable — the failure §4.5 describes. ``include_noise=False`` leaves them
  out, as a hand-made description that knows them to be noise would. Redundant wall distances are
  functions of the agent's and walls' positions the description already holds, so by default they are
  left out (a hand-made OO-MDP would not describe them); ``include_redundant=True`` adds them as
  WallDistance objects, which DOORMAX finds unlearnable (their change under a move depends on which side
  the wall cell lies, not a conjunction of the terms).
"""

from __future__ import annotations

from collections.abc import Callable

import gymnasium as gym
import numpy as np

from factoring.doormax.oomdp import EnvOODomain, ObjectClass, OOMDPDescription, OOObject, OOState, Term
from minigrid_like.key_door_env import KeyDoorEnv
from scenes.grid_layout import DIRECTION_NAMES, DIRECTIONS, GridLayout
from scenes.grid_rules import ACTION_NAMES, GOAL_REWARD, LatentState

__all__ = ["GridOODomain", "grid_description", "grid_oo_state", "latent_state"]

AGENT = ObjectClass("Agent", ("x", "y", "direction"))
KEY = ObjectClass("Key", ("x", "y", "colour", "collected"), static=frozenset({"x", "y", "colour"}))
DOOR = ObjectClass("Door", ("x", "y", "colour", "opened"), static=frozenset({"x", "y", "colour"}))
WALL = ObjectClass("Wall", ("x", "y"), static=frozenset({"x", "y"}))
GOAL = ObjectClass("Goal", ("x", "y"), static=frozenset({"x", "y"}))
SENSOR = ObjectClass("Sensor", ("value",))
WALL_DISTANCE = ObjectClass("WallDistance", ("x", "y", "value"), static=frozenset({"x", "y"}))

_SIDES = (("N", (0, -1)), ("E", (1, 0)), ("S", (0, 1)), ("W", (-1, 0)))


def _agent(state: OOState) -> tuple[int, int, int]:
    return state.of_class("Agent")[0].values  # type: ignore[return-value]


def _front(state: OOState) -> tuple[int, int]:
    x, y, d = _agent(state)
    dx, dy = DIRECTIONS[d]
    return x + dx, y + dy


def _cells(kind: str) -> Callable[[OOState], frozenset[tuple[int, int]]]:
    """The cells occupied by walls, keys on the floor or locked doors in a state (memoised per state)."""
    if kind == "wall":
        return lambda s: s.derived(kind, lambda t: frozenset(o.values[:2] for o in t.of_class("Wall")))
    if kind == "key":
        return lambda s: s.derived(
            kind, lambda t: frozenset(o.values[:2] for o in t.of_class("Key") if not o.values[3])
        )
    if kind == "lockedDoor":
        return lambda s: s.derived(
            kind, lambda t: frozenset(o.values[:2] for o in t.of_class("Door") if not o.values[3])
        )
    raise ValueError(kind)


def _touching(kind: str, dx: int, dy: int, width: int, height: int) -> Callable[[OOState], bool]:
    cells = _cells(kind)

    def holds(state: OOState) -> bool:
        x, y, _ = _agent(state)
        cell = (x + dx, y + dy)
        if kind == "wall" and not (0 <= cell[0] < width and 0 <= cell[1] < height):
            return True  # outside the grid counts as wall, as in the rules
        return cell in cells(state)

    return holds


def _direction_is(d: int) -> Callable[[OOState], bool]:
    return lambda state: _agent(state)[2] == d


def _on_goal(state: OOState) -> bool:
    x, y, _ = _agent(state)
    return any(o.values == (x, y) for o in state.of_class("Goal"))


def _facing(state: OOState, obj: OOObject) -> bool:
    return obj.values[:2] == _front(state)


def _flag(state: OOState, obj: OOObject) -> bool:
    return bool(obj.values[3])


def _holds_key(state: OOState, door: OOObject) -> bool:
    return any(k.values[2] == door.values[2] and k.values[3] for k in state.of_class("Key"))


def grid_description(width: int = 10, height: int = 10) -> OOMDPDescription:
    """The OO-MDP description of grid domains of ``width`` x ``height`` cells; R_max is the goal reward."""
    agent = ("Agent",)
    terms = [
        Term(f"direction={name}", _direction_is(d), reads=agent) for d, name in enumerate(DIRECTION_NAMES)
    ]
    for kind, cls in (("wall", "Wall"), ("key", "Key"), ("lockedDoor", "Door")):
        terms += [
            Term(
                f"touching{side}(agent, {kind})", _touching(kind, dx, dy, width, height), reads=(*agent, cls)
            )
            for side, (dx, dy) in _SIDES
        ]
    terms.append(Term("on(agent, goal)", _on_goal, reads=(*agent, "Goal")))
    terms += [
        Term("facing(agent, key)", _facing, "Key", reads=agent),
        Term("key.collected", _flag, "Key", reads=()),
        Term("facing(agent, door)", _facing, "Door", reads=agent),
        Term("door.opened", _flag, "Door", reads=()),
        Term("holdsKey(agent, door)", _holds_key, "Door", reads=("Key",)),
    ]
    return OOMDPDescription(
        classes=(AGENT, KEY, DOOR, WALL, GOAL, SENSOR, WALL_DISTANCE),
        terms=tuple(terms),
        actions=ACTION_NAMES,
        reward_max=GOAL_REWARD,
    )


def grid_oo_state(
    layout: GridLayout,
    latent: LatentState,
    *,
    noise: tuple[float, ...] = (),
    distances: tuple[tuple[tuple[int, int], int], ...] = (),
    walls: tuple[OOObject, ...] | None = None,
) -> OOState:
    """The OO-MDP state of ``layout`` in latent state ``(x, y, direction, hasKeyA, doorAOpen, ...)``.

    ``noise`` are the values of the noisy variables, ``distances`` the ``((wall x, wall y), value)`` of
    the redundant ones to include; ``walls`` may pass prebuilt Wall objects to share between states.
    """
    x, y, d, key_a, door_a, key_b, door_b = (int(v) for v in latent)
    objects = [OOObject("agent", AGENT, (x, y, d))]
    for pair, has_key, opened in zip(layout.pairs, (key_a, key_b), (door_a, door_b), strict=True):
        objects.append(OOObject(f"{pair.colour}Key", KEY, (*pair.key, pair.colour, has_key)))
        objects.append(OOObject(f"{pair.colour}Door", DOOR, (*pair.door, pair.colour, opened)))
    objects.append(OOObject("goal", GOAL, tuple(layout.goal)))
    objects += [OOObject(f"noise{i + 1}", SENSOR, (float(v),)) for i, v in enumerate(noise)]
    objects += [
        OOObject(f"wallDist{i + 1}", WALL_DISTANCE, (int(cx), int(cy), int(v)))
        for i, ((cx, cy), v) in enumerate(distances)
    ]
    if walls is None:
        walls = tuple(OOObject(f"wall{i}", WALL, cell) for i, cell in enumerate(sorted(layout.walls)))
    objects += walls
    return OOState(objects)


def latent_state(state: OOState) -> LatentState:
    """The latent state ``(x, y, direction, hasKeyA, doorAOpen, hasKeyB, doorBOpen)`` of an OO state."""
    x, y, d = _agent(state)
    keys, doors = state.of_class("Key"), state.of_class("Door")
    return (x, y, d, keys[0].values[3], doors[0].values[3], keys[1].values[3], doors[1].values[3])


class GridOODomain(EnvOODomain):
    """A :class:`~minigrid_like.key_door_env.KeyDoorEnv` seen as an OO-MDP (an ``OODomain`` for DOORMAX).

    Give an env (made with ``gymnasium.make`` or directly) or the keyword arguments of ``KeyDoorEnv``.
    The OO state is read from the env's latent state and layout; noisy variables from the observation;
    redundant ones (if ``include_redundant``) from the observation and ``env.unwrapped.wall_cells``.
    The local view cells are not described: they are functions of the objects already in the state.
    ``include_noise=False`` describes no Sensor: the noisy variables stay in the env's observation only.
    """

    def __init__(
        self,
        env: gym.Env | None = None,
        *,
        include_redundant: bool = False,
        include_noise: bool = True,
        **env_kwargs,
    ):
        if env is not None and env_kwargs:
            raise ValueError("give either an env or KeyDoorEnv keyword arguments, not both")
        self.env = env if env is not None else KeyDoorEnv(**env_kwargs)
        base = self.env.unwrapped
        if not isinstance(base, KeyDoorEnv):
            raise TypeError(f"GridOODomain needs a KeyDoorEnv, got {type(base).__name__}")
        self._base = base
        self.include_redundant = bool(include_redundant)
        self.include_noise = bool(include_noise)
        self.n_noise = base._noise.n
        self._sensor_names = tuple(f"noise{i + 1}" for i in range(self.n_noise))
        self.n_redundant = base.n_redundant
        self.description = grid_description(*self._dimensions())
        self._layout: GridLayout | None = None
        self._walls: tuple[OOObject, ...] = ()
        # latent state -> its OO state without noise: the objects are shared by every step that visits it
        self._states: dict[LatentState, OOState] = {}

    def _dimensions(self) -> tuple[int, int]:
        space = self.env.observation_space
        return int(space.high[0]) + 1, int(space.high[1]) + 1

    def oo_state(self, observation: np.ndarray) -> OOState:
        """The OO state of the env's current latent state, with the variables of ``observation``."""
        layout = self._base.layout
        if self._layout is not layout:
            self._walls = tuple(OOObject(f"wall{i}", WALL, c) for i, c in enumerate(sorted(layout.walls)))
            self._layout = layout
            self._states = {}
        latent = self._base.latent_state
        state = self._states.get(latent)
        if state is None:
            distances: tuple = ()
            if self.include_redundant and self.n_redundant:
                start = len(observation) - self.n_noise - self.n_redundant
                values = observation[start : start + self.n_redundant]
                distances = tuple(zip(self._base.wall_cells, (int(v) for v in values), strict=True))
            state = grid_oo_state(layout, latent, distances=distances, walls=self._walls)
            self._states[latent] = state
        if not (self.n_noise and self.include_noise):
            return state
        noise = observation[len(observation) - self.n_noise :].tolist()
        sensors = [OOObject(name, SENSOR, (v,)) for name, v in zip(self._sensor_names, noise)]
        # sensors sit after the agent, keys, doors and goal, before any distances and the walls
        head = 2 + 2 * len(layout.pairs)
        return OOState([*state.objects[:head], *sensors, *state.objects[head:]])
