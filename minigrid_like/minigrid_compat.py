"""Farama Minigrid's interface on the grid suite: its action enum and its observation dict.

:class:`MinigridCompatEnv` wraps a :class:`~minigrid_like.key_door_env.KeyDoorEnv` (the same
dynamics, rewards, layouts and caps) so that an agent written against ``gym.make("MiniGrid-...")``
runs on it unchanged (registered as ``FactoredSkills/<Name>Minigrid-v0``, see :mod:`minigrid_like`):

- actions are Minigrid's ``Actions`` enum, also ``env.unwrapped.actions``: ``left`` 0, ``right`` 1,
  ``forward`` 2, ``pickup`` 3, ``drop`` 4, ``toggle`` 5, ``done`` 6. ``toggle`` is the suite's "use"
  (open the locked door ahead with its key); ``drop`` and ``done`` change nothing (a held key is never
  dropped in this suite) and cost a step like any other action;
- the observation is ``{"image", "direction", "mission"}``: ``image`` the ``k x k x 3`` uint8
  egocentric view (``k`` = the variant's ``view_size``, Minigrid's 7 otherwise), indexed
  ``image[column, row]`` as Minigrid's ``Grid.encode`` with the agent at ``(k // 2, k - 1)`` facing up,
  each cell ``(object, colour, state)`` coded with Minigrid's ``OBJECT_TO_IDX`` / ``COLOR_TO_IDX`` /
  ``STATE_TO_IDX`` (copied below: the package does not import ``minigrid``); ``direction`` the agent's
  direction (0 east, 1 south, 2 west, 3 north, Minigrid's); ``mission`` a sentence naming the colours.
  Cells outside the grid read as walls, as in Minigrid; walls do not hide what is behind them
  (Minigrid's ``see_through_walls=True``); the agent's own cell reads empty;
- ``agent_pos``, ``agent_dir``, ``width``, ``height``, ``max_steps`` and ``step_count`` attributes as
  Minigrid's ``MiniGridEnv`` has them; ``info["success"]`` on every step.

Rewards stay the suite's (+100 at the goal, -1 per step) rather than Minigrid's ``1 - 0.9 t / T``.
"""

from __future__ import annotations

from enum import IntEnum
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from minigrid_like.key_door_env import KeyDoorEnv
from minigrid_like.observations import view_offsets
from scenes.grid_rules import PICK_UP as _PICK_UP
from scenes.grid_rules import STEP_REWARD, USE

__all__ = [
    "COLOR_TO_IDX",
    "OBJECT_TO_IDX",
    "STATE_TO_IDX",
    "Actions",
    "MinigridCompatEnv",
    "make_minigrid_env",
]

#: Minigrid's tables (``minigrid.core.constants``), the values it encodes observations with.
OBJECT_TO_IDX = {
    "unseen": 0,
    "empty": 1,
    "wall": 2,
    "floor": 3,
    "door": 4,
    "key": 5,
    "ball": 6,
    "box": 7,
    "goal": 8,
    "lava": 9,
    "agent": 10,
}
COLOR_TO_IDX = {"red": 0, "green": 1, "blue": 2, "purple": 3, "yellow": 4, "grey": 5}
STATE_TO_IDX = {"open": 0, "closed": 1, "locked": 2}

_MISSION_CHARSET = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ ,."
_MISSION_LENGTH = 200


class Actions(IntEnum):
    """Minigrid's action enum (``minigrid.core.actions.Actions``), same names and numbers."""

    left = 0
    right = 1
    forward = 2
    pickup = 3
    drop = 4
    toggle = 5
    done = 6


# Minigrid action -> the suite's action (None: nothing happens).
_SUITE_ACTION = {0: 0, 1: 1, 2: 2, 3: _PICK_UP, 4: None, 5: USE, 6: None}


class MinigridCompatEnv(gym.Env):
    """A :class:`KeyDoorEnv` behind Minigrid's actions and observation dict (module docstring).

    Every keyword argument goes to :class:`KeyDoorEnv`; ``view_size`` (3, 5, 7; default 7) also sizes
    the image. ``env.base`` is the wrapped suite env.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 8}  # noqa: RUF012

    def __init__(self, view_size: int | None = None, **kwargs: Any) -> None:
        kwargs.pop("n_redundant", None)  # extra variables have no place in Minigrid's dict
        kwargs.pop("n_noise", None)
        self.base = KeyDoorEnv(**kwargs)
        self.agent_view_size = view_size or 7
        self._offsets = view_offsets(self.agent_view_size)
        self.actions = Actions
        self.action_space = spaces.Discrete(len(Actions))
        k = self.agent_view_size
        self.observation_space = spaces.Dict(
            {
                "image": spaces.Box(0, 255, (k, k, 3), dtype=np.uint8),
                "direction": spaces.Discrete(4),
                "mission": spaces.Text(_MISSION_LENGTH, charset=_MISSION_CHARSET),
            }
        )
        self.render_mode = self.base.render_mode
        self.step_count = 0

    # ------------------------------------------------------------------ Minigrid-style attributes
    @property
    def agent_pos(self) -> tuple[int, int]:
        x, y, _ = self.base.agent_pose
        return (x, y)

    @property
    def agent_dir(self) -> int:
        return self.base.agent_pose[2]

    @property
    def agent_pose(self) -> tuple[int, int, int]:
        """``(x, y, direction)`` in the suites' shared frame (Minigrid's; ``docs/conventions.md``)."""
        return self.base.agent_pose

    @property
    def layout_name(self) -> str | None:
        """The current layout's name, ``"<split>/<index>"`` (see :class:`KeyDoorEnv`)."""
        return self.base.layout_name

    @property
    def layout(self):
        """The current :class:`scenes.grid_layout.GridLayout`."""
        return self.base.layout

    @property
    def width(self) -> int:
        return self.base.layout.width

    @property
    def height(self) -> int:
        return self.base.layout.height

    @property
    def max_steps(self) -> int | None:
        return self.base.max_steps

    @property
    def mission(self) -> str:
        a, b = self.base.layout.colours
        return f"open the {a} door, then the {b} door, and get to the green goal square"

    def get_action_meanings(self) -> list[str]:
        """Minigrid's action names, in index order."""
        return [action.name for action in Actions]

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        _, info = self.base.reset(seed=seed, options=options)
        self.step_count = 0
        return self._observation(), info

    def step(self, action: Any):
        integer = isinstance(action, (int, np.integer)) or (
            isinstance(action, np.ndarray) and action.shape == () and np.issubdtype(action.dtype, np.integer)
        )
        index = int(action) if integer and not isinstance(action, (bool, np.bool_)) else -1
        if index not in _SUITE_ACTION:
            raise ValueError(
                f"action {action!r} is not one of Minigrid's 0..6 ({', '.join(self.get_action_meanings())})"
            )
        suite = _SUITE_ACTION[index]
        self.step_count += 1
        if suite is None:  # drop / done: a step that changes nothing
            terminated = bool(self.base.world.terminal[self.base.state_index])  # type: ignore[union-attr]
            reward = 0.0 if terminated else STEP_REWARD
            self.base._steps += 1
            cap = self.base.max_steps
            truncated = cap is not None and self.base._steps >= cap and not terminated
            return self._observation(), reward, terminated, truncated, {"success": terminated}
        _, reward, terminated, truncated, info = self.base.step(suite)
        return self._observation(), float(reward), bool(terminated), bool(truncated), info

    def render(self) -> np.ndarray | None:
        return self.base.render()

    def close(self) -> None:
        self.base.close()
        super().close()

    # ------------------------------------------------------------------ the observation
    def _observation(self) -> dict[str, Any]:
        return {"image": self.encode_view(), "direction": self.agent_dir, "mission": self.mission}

    def encode_view(self) -> np.ndarray:
        """The ``(k, k, 3)`` uint8 image of the current state (indexed ``[column, row]``)."""
        base = self.base
        layout = base.layout
        x, y, direction, key_a, door_a, key_b, door_b = (int(v) for v in base.latent_state)
        k = self.agent_view_size
        wall = (OBJECT_TO_IDX["wall"], COLOR_TO_IDX["grey"], 0)
        empty = (OBJECT_TO_IDX["empty"], 0, 0)
        cells: dict[tuple[int, int], tuple[int, int, int]] = {cell: wall for cell in layout.walls}
        cells[layout.goal] = (OBJECT_TO_IDX["goal"], COLOR_TO_IDX["green"], 0)
        for pair, held, opened in ((layout.pairs[0], key_a, door_a), (layout.pairs[1], key_b, door_b)):
            colour = COLOR_TO_IDX[pair.colour]
            if not held:
                cells[pair.key] = (OBJECT_TO_IDX["key"], colour, 0)
            state = STATE_TO_IDX["open" if opened else "locked"]
            cells[pair.door] = (OBJECT_TO_IDX["door"], colour, state)
        image = np.zeros((k, k, 3), dtype=np.uint8)
        for i, (dx, dy) in enumerate(self._offsets[direction]):
            row, column = divmod(i, k)
            cx, cy = x + int(dx), y + int(dy)
            if not (0 <= cx < layout.width and 0 <= cy < layout.height):
                image[column, row] = wall
            else:
                image[column, row] = cells.get((cx, cy), empty)
        image[k // 2, k - 1] = empty  # the agent's own cell (Minigrid shows what it carries, or empty)
        return image


def make_minigrid_env(**kwargs: Any) -> MinigridCompatEnv:
    """Entry point of the registered ``...Minigrid-v0`` ids."""
    return MinigridCompatEnv(**kwargs)
