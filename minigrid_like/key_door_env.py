"""The gymnasium environment of the grid suite: three rooms, two key-door pairs, one goal."""

from __future__ import annotations

import itertools
import os
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from minigrid_like.core import KeyDoorWorld
from minigrid_like.observations import (
    NoiseVariables,
    ObservationPart,
    global_state,
    local_view,
    wall_distances,
)
from minigrid_like.rendering import TileRenderer
from scenes.grid_files import load_layout
from scenes.grid_layout import GridLayout
from scenes.grid_rules import ACTION_NAMES, N_ACTIONS, LatentState
from scenes.grid_sampler import ThreeRoomSampler, sample_suite, suite_layout
from scenes.layout_names import parse_layout_name

__all__ = ["DEFAULT_MAX_STEPS", "MAX_NOISE", "KeyDoorEnv", "parse_layout_name"]

DEFAULT_MAX_STEPS = 500
"""The cap of a ``KeyDoorEnv`` made directly without ``max_steps`` (registered ids leave it to ``TimeLimit``)."""

# First unseeded reset of each env of a process: consecutive layouts from one random start, so the sub-envs
# of ``gymnasium.make_vec(id, n)`` (made and reset one after the other) get n different layouts.
_UNSEEDED_DRAWS = itertools.count(int(np.random.SeedSequence().entropy % 1_000_003))

MAX_NOISE = 10_000
"""Most noisy variables an env accepts (§4.5 uses up to a few dozen; each is a float per step)."""


class KeyDoorEnv(gym.Env):
    """
    ## Description

    The grid domain of the dissertation (§3.1.1, §4.1): a 10x10 grid with outer walls, three rooms in
    a row joined by two locked doors. The agent must pick up key A (room 1), open door A, pick up key
    B (room 2), open door B and walk to the green goal (room 3). Keys and doors carry colours drawn
    from red, blue, purple and yellow. The domain is one fixed layout (by default training domain 0 of
    suite seed 0), or a fresh sampled layout at every reset with ``resample=True``.

    Dynamics run on a transition table precomputed over every reachable latent state
    (:class:`minigrid_like.core.KeyDoorWorld`), so a step is a few list look-ups.

    ## Action Space

    | Num | Name       | Action                                                          |
    |-----|------------|-----------------------------------------------------------------|
    | 0   | turn left  | Turn 90 degrees counter-clockwise                               |
    | 1   | turn right | Turn 90 degrees clockwise                                       |
    | 2   | forward    | Move one cell ahead unless a wall, locked door or key is there  |
    | 3   | pick up    | Take the key in the front cell (keys are kept, several allowed) |
    | 4   | use        | Open the locked door in the front cell if its key is held       |

    ## Observation Space

    A 1-D ``Box``: int64 without noisy variables, float64 with them. Columns, in this order:

    | Variables                          | Group   | Range                     | When            |
    |------------------------------------|---------|---------------------------|-----------------|
    | ``x``, ``y``                       | agent   | 0 .. width-1, height-1    | always          |
    | ``direction`` (0 E, 1 S, 2 W, 3 N) | agent   | 0 .. 3                    | always          |
    | ``has<C>Key``, ``<c>DoorOpen``     | colour  | 0 .. 1 (pair A, pair B)   | always          |
    | ``v1 .. v(k*k)`` (egocentric view) | vision  | cell codes 0 .. 45        | ``view_size=k`` |
    | ``wallDist1 .. wallDistN``         | redundant | 0 .. width+height-2     | ``n_redundant`` |
    | ``noise1 .. noiseM``               | noise   | N(10, 10), 2 dp, -90..110 | ``n_noise``     |

    Cell codes are documented in :mod:`minigrid_like.observations`. The names and groups of the active
    variant are ``env.unwrapped.variable_names`` (tuple) and ``env.unwrapped.variable_groups``
    (name -> group), also returned in the ``info`` of ``reset()`` under the same keys. With
    ``resample=True`` they change with the colours of each new domain (and are ``None`` before the
    first reset); the shape of the observation never changes.

    ## Rewards

    +100 for the step that reaches the goal, -1 for every other step.

    ## Episode End

    Terminated when the agent enters the goal (``info["success"]`` is then True; it is on every
    step's info); truncated after ``max_steps`` steps (500 by default; ``None``: never). The
    registered ids set ``max_steps=None`` and leave the cap to ``gymnasium.make``'s
    ``max_episode_steps`` (500; 1000 for the redundant and noisy variants), so ``gymnasium.make(id,
    max_episode_steps=2000)`` runs 2000 steps, with no lower cap hidden inside.

    ## Arguments

    - ``layout``: a :class:`scenes.grid_layout.GridLayout`, a layout name ``"<split>/<index>"`` (the
      form both suites use, e.g. ``"test/3"``: domain 3 of that split of suite ``suite_seed``) or a path
      to a layout JSON file. ``None`` (default) takes domain ``index`` of ``split`` ('train', 'fit',
      'validation' or 'test') of suite ``suite_seed``; with ``index=None`` (the default) every reset
      draws a domain of the split: ``reset(seed=s)`` takes domain ``s % len(split)``, so different
      seeds give different layouts (and the n sub-envs of ``gymnasium.make_vec`` n different ones), a
      reset without a seed draws one from ``np_random``. Before the first reset the env holds domain 0.
      ``env.unwrapped.layout_name`` names the current one.
    - ``resample``: draw a new §4.1 layout from ``np_random`` at every reset (Minigrid style).
    - ``view_size``: ``None``, 3, 5 or 7 -- append the egocentric ``k x k`` view.
    - ``n_redundant``, ``redundant_seed``: append N wall distances; the wall cells are drawn per
      domain with ``numpy.random.default_rng(redundant_seed)`` (with ``np_random`` under ``resample``).
    - ``n_noise``: append M noisy variables redrawn from ``np_random`` every step.
    - ``max_steps``: episode cap (``None``: none of its own). ``render_mode``: ``None`` or ``'rgb_array'``; ``tile_size``: pixels
      per cell in pictures.

    Reset options: ``{"state": (x, y, direction, hasKeyA, doorAOpen, hasKeyB, doorBOpen)}`` starts the
    episode from any latent state reachable from the layout's start.

    ```python
    >>> import gymnasium as gym, minigrid_like
    >>> env = gym.make("FactoredSkills/KeyDoorLocal5x5-v0")
    >>> obs, info = env.reset(seed=0)
    >>> len(obs) == len(info["variable_names"]) == 7 + 25
    True

    ```
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 8}

    def __init__(
        self,
        layout: GridLayout | str | os.PathLike[str] | None = None,
        *,
        suite_seed: int = 0,
        split: str = "train",
        index: int | None = None,
        resample: bool = False,
        view_size: int | None = None,
        n_redundant: int = 0,
        redundant_seed: int = 0,
        n_noise: int = 0,
        max_steps: int | None = DEFAULT_MAX_STEPS,
        render_mode: str | None = None,
        tile_size: int = 32,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        if max_steps is not None and (
            not isinstance(max_steps, int) or isinstance(max_steps, bool) or max_steps < 1
        ):
            raise ValueError(f"max_steps must be a positive integer, got {max_steps!r}")
        if view_size is not None and view_size not in (3, 5, 7):
            raise ValueError(f"view_size must be None, 3, 5 or 7, got {view_size!r}")
        for name, value in (("n_redundant", n_redundant), ("n_noise", n_noise)):
            if not isinstance(value, int) or isinstance(value, bool) or value < 0:
                raise ValueError(f"{name} must be a non-negative integer, got {value!r}")
        if n_noise > MAX_NOISE:
            raise ValueError(f"n_noise must be at most {MAX_NOISE}, got {n_noise}")
        self.render_mode = render_mode
        self.max_steps = max_steps
        self.suite_seed = suite_seed
        self.split = split
        self._draw = False  # reset draws a domain of the split
        self._worlds: dict[int, KeyDoorWorld] = {}
        self.layout_name: str | None = None
        self._index: int | None = None
        self.view_size = view_size
        self.n_redundant = n_redundant
        self.redundant_seed = redundant_seed
        self.resample = bool(resample)
        self._noise = NoiseVariables(n_noise)
        self._renderer = TileRenderer(tile_size)
        self._sampler = ThreeRoomSampler()

        if self.resample:
            if layout is not None:
                raise ValueError("give either a layout or resample=True, not both")
            width, height = self._sampler.width, self._sampler.height
            _check_redundant(n_redundant, width, height)
            # Names depend on the colours of the domain, known only once reset() has drawn it.
            self.world: KeyDoorWorld | None = None
            self.variable_names: tuple[str, ...] | None = None  # type: ignore[no-redef]
            self.variable_groups: dict[str, str] | None = None  # type: ignore[no-redef]
            self.wall_cells: tuple[tuple[int, int], ...] = ()
        else:
            if isinstance(layout, str) and parse_layout_name(layout) and not os.path.exists(layout):
                split, index = parse_layout_name(layout)  # type: ignore[misc]
                self.split, layout = split, None
            if layout is None:
                self._draw = index is None
                index = 0 if index is None else index
                layout = suite_layout(suite_seed, split, index)
                self.layout_name = f"{split}/{index}"
                self._index = index
            elif isinstance(layout, (str, os.PathLike)):
                self.layout_name = os.fspath(layout)
                layout = load_layout(layout)
            elif not isinstance(layout, GridLayout):
                raise TypeError(f"layout must be a GridLayout, a path or None, got {type(layout).__name__}")
            width, height = layout.width, layout.height
            self._load_world(KeyDoorWorld(layout), np.random.default_rng(redundant_seed))

        self.action_space = spaces.Discrete(N_ACTIONS)
        self.observation_space = self._make_space(width, height)
        self._state_index = 0
        self._steps = 0

    # ------------------------------------------------------------------ building

    def get_action_meanings(self) -> list[str]:
        """Name of each action index (0 turn left, 1 turn right, 2 forward, 3 pick up, 4 use)."""
        return list(ACTION_NAMES)

    @property
    def agent_pose(self) -> tuple[int, int]:
        """``(x, y, direction)`` in the suites' shared frame (``docs/conventions.md``): Minigrid's, x east,
        y south, direction 0 east, 1 south, 2 west, 3 north -- here the latent state's own values."""
        x, y, direction = self.latent_state[:3]
        return (int(x), int(y), int(direction))  # type: ignore[return-value]

    def _draw_domain(self, seed: int | None, unseeded_first: bool) -> None:
        """Switch to a domain of the split for this reset (``index=None``; see the class docstring)."""
        n = len(sample_suite(self.suite_seed).split(self.split))
        if seed is not None:
            index = int(seed) % n
        elif unseeded_first:
            index = next(_UNSEEDED_DRAWS) % n
        else:
            index = int(self.np_random.integers(n))
        if index == self._index and self.world is not None:
            return
        world = self._worlds.get(index)
        if world is None:
            world = self._worlds[index] = KeyDoorWorld(suite_layout(self.suite_seed, self.split, index))
        self._index = index
        self.layout_name = f"{self.split}/{index}"
        self._load_world(world, np.random.default_rng(self.redundant_seed))

    def _load_world(self, world: KeyDoorWorld, redundant_rng: np.random.Generator) -> None:
        """Precompute everything a step needs for ``world`` (transition lists, observation rows)."""
        parts: list[ObservationPart] = [global_state(world)]
        if self.view_size:
            parts.append(local_view(world, self.view_size))
        redundant = wall_distances(world, self.n_redundant, redundant_rng) if self.n_redundant else None
        if redundant is not None:
            parts.append(redundant)
        self.world = world
        self.wall_cells: tuple[tuple[int, int], ...] = redundant.info["wall_cells"] if redundant else ()
        names: list[str] = []
        groups: dict[str, str] = {}
        for part in parts:
            names += part.names
            groups.update(part.groups)
        names += self._noise.names
        groups.update(self._noise.groups)
        self.variable_names: tuple[str, ...] = tuple(names)
        self.variable_groups: dict[str, str] = groups
        table = np.concatenate([part.table for part in parts], axis=1)
        dtype = np.float64 if self._noise.n else np.int64
        table = table.astype(dtype)
        table.setflags(write=False)
        self._table = table
        self._build_step_lists()

    def _build_step_lists(self) -> None:
        """Plain Python lists of the table: a step reads single elements, which a list returns as Python
        values without numpy's per-index overhead."""
        assert self.world is not None
        self._rows = list(self._table)  # one read-only row view per latent state index
        self._next = self.world.next_index.tolist()
        self._reward = self.world.reward.tolist()
        self._done = self.world.done.tolist()

    def __getstate__(self) -> dict[str, Any]:
        # The step lists are derived from the world; rebuilding them keeps pickles small.
        state = self.__dict__.copy()
        for name in ("_rows", "_next", "_reward", "_done"):
            state.pop(name, None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        if self.world is not None:
            self._build_step_lists()

    def _make_space(self, width: int, height: int) -> spaces.Box:
        k = self.view_size or 0
        low = [0] * (7 + k * k + self.n_redundant)
        high = [width - 1, height - 1, 3, 1, 1, 1, 1]
        high += [45] * (k * k) + [width + height - 2] * self.n_redundant
        if self._noise.n:
            low += [self._noise.low] * self._noise.n
            high += [self._noise.high] * self._noise.n
            return spaces.Box(
                np.array(low, dtype=np.float64), np.array(high, dtype=np.float64), dtype=np.float64
            )
        return spaces.Box(np.array(low, dtype=np.int64), np.array(high, dtype=np.int64), dtype=np.int64)

    # ------------------------------------------------------------------ gymnasium API

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        unseeded_first = seed is None and self._np_random is None
        super().reset(seed=seed)
        if self._draw and not (options and options.get("state") is not None):
            self._draw_domain(seed, unseeded_first)
        if self.resample:
            layout = self._sampler.sample(self.np_random)
            self._load_world(KeyDoorWorld(layout), self.np_random)
        assert self.world is not None
        self._state_index = self.world.initial_index
        if options and options.get("state") is not None:
            self._state_index = self.world.index(options["state"])
        self._steps = 0
        info = {
            "variable_names": self.variable_names,
            "variable_groups": dict(self.variable_groups),
            "success": bool(self.world.terminal[self._state_index]),
        }
        return self._observation(self._state_index), info

    def _observation(self, index: int) -> np.ndarray:
        if self._noise.n:
            return np.concatenate((self._rows[index], self._noise.sample(self.np_random)))
        return self._rows[index].copy()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self.world is None:  # a resampling env has no layout until its first reset
            raise RuntimeError("call reset() before step(): this environment draws its layout at reset")
        a = _action_index(action)
        s = self._state_index
        nxt = self._next[s][a]
        terminated = self._done[s][a]
        self._state_index = nxt
        self._steps += 1
        truncated = self.max_steps is not None and self._steps >= self.max_steps and not terminated
        if self._noise.n:
            obs = np.concatenate((self._rows[nxt], self._noise.sample(self.np_random)))
        else:
            obs = self._rows[nxt].copy()
        return obs, self._reward[s][a], terminated, truncated, {"success": terminated}

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        assert self.world is not None
        return self._renderer.render(self.world.layout, self.latent_state, self.view_size)

    # ------------------------------------------------------------------ introspection

    @property
    def latent_state(self) -> LatentState:
        """The current latent state ``(x, y, direction, hasKeyA, doorAOpen, hasKeyB, doorBOpen)``."""
        if self.world is None:
            raise RuntimeError("call reset() before reading the state")
        return self.world.states[self._state_index]

    @property
    def state_index(self) -> int:
        """Dense index of the current latent state in ``world.states`` (for table-based learners)."""
        return self._state_index

    @property
    def layout(self) -> GridLayout:
        """The layout of the current domain."""
        if self.world is None:
            raise RuntimeError("call reset() before reading the layout (resample=True)")
        return self.world.layout


def _check_redundant(n: int, width: int, height: int) -> None:
    """Redundant variables are distances to distinct wall cells: at most one per cell of the grid.

    (A fixed layout checks against its own walls; a resampled one can only be bounded by its size
    before the first reset draws it.)
    """
    if n > width * height:
        raise ValueError(
            f"n_redundant must be at most {width * height} (the cells of a {width}x{height} grid), got {n}"
        )


def _action_index(action: Any) -> int:
    """``action`` as an index 0..4; a float, string, bool or out-of-range value is a ``ValueError``.

    Python and numpy integers (also 0-d integer arrays, what ``action_space.sample()`` gives) are
    accepted; ``int(2.7)`` would silently act as 2, and ``True`` as 1.
    """
    integer = isinstance(action, (int, np.integer)) or (
        isinstance(action, np.ndarray) and action.shape == () and np.issubdtype(action.dtype, np.integer)
    )
    if integer and not isinstance(action, (bool, np.bool_)) and 0 <= int(action) < N_ACTIONS:
        return int(action)
    raise ValueError(f"action {action!r} is not one of 0..{N_ACTIONS - 1} ({', '.join(ACTION_NAMES)})")
