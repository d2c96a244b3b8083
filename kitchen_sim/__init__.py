"""The PyBullet kitchen (dissertation §4.6, replacing AI2-THOR): sampled layouts, tasks, metadata, frames.

Importing the package registers one gymnasium id per task of :mod:`kitchen_sim.tasks`
(``FactoredSkills/KitchenPanToStove-v0``, ``FactoredSkills/KitchenMugToSink-v0``,
``FactoredSkills/KitchenBreadToToaster-v0``, ``FactoredSkills/KitchenAppleInFridge-v0``: the grid suite's
id style), each with its ``max_episode_steps``; the former ids ``KitchenSim-<Task>-v0`` stay registered as
deprecated aliases (same env, plus a ``DeprecationWarning``). PyBullet itself is only imported when an
environment or world is made::

    import gymnasium as gym
    import kitchen_sim  # noqa: F401  (registers the envs)

    env = gym.make("FactoredSkills/KitchenPanToStove-v0", split="train", index=0, render_mode="rgb_array")

The conventions shared with the grid suite (actions, headings, ids, ``info["success"]``) are in
``docs/conventions.md``.

Layers, bottom up: :mod:`kitchen_sim.meshes` (trimesh shapes), :mod:`kitchen_sim.bodies`,
:mod:`kitchen_sim.furniture` and :mod:`kitchen_sim.build` (bodies of a layout), :mod:`kitchen_sim.world`
(physics, with :mod:`kitchen_sim.queries` and :mod:`kitchen_sim.rendering`), :mod:`kitchen_sim.dynamics`
(discrete states, transitions, state vector; :mod:`kitchen_sim.metadata`), :mod:`kitchen_sim.tasks`
(what a task is, the tasks, :class:`~kitchen_sim.tasks.model.TaskModel`), then its two users:
:mod:`kitchen_sim.env` (gymnasium, with :mod:`kitchen_sim.slots`) and :mod:`kitchen_sim.domain`
(the factoring domain, via :mod:`kitchen_sim.tabulation` and :mod:`kitchen_sim.options`); plus
:mod:`kitchen_sim.planning` (shortest plans, solvability) and :mod:`kitchen_sim.video`.
"""

from __future__ import annotations

import warnings
from typing import Any

from gymnasium.envs.registration import register, registry

from kitchen_sim.tasks import TASKS

PAN_TO_STOVE_ID = TASKS["PanToStove"].gym_id
#: Registered gymnasium id -> task name.
TASK_IDS: dict[str, str] = {task.gym_id: name for name, task in TASKS.items()}
#: Deprecated alias -> the id it stands for.
DEPRECATED_IDS: dict[str, str] = {task.legacy_gym_id: task.gym_id for task in TASKS.values()}


class _DeprecatedAlias:
    """Entry point of a deprecated id: warns, then makes the env of the current id."""

    def __init__(self, old: str, new: str) -> None:
        self.old, self.new = old, new

    def __call__(self, **kwargs: Any):
        warnings.warn(
            f"{self.old} is deprecated; use {self.new} (the same environment)",
            DeprecationWarning,
            stacklevel=3,
        )
        from kitchen_sim.env import KitchenEnv

        return KitchenEnv(**kwargs)


for _task in TASKS.values():
    for _id, _entry in (
        (_task.gym_id, "kitchen_sim.env:KitchenEnv"),
        (_task.legacy_gym_id, _DeprecatedAlias(_task.legacy_gym_id, _task.gym_id)),
    ):
        if _id not in registry:
            register(
                id=_id,
                entry_point=_entry,
                kwargs={"task": _task.name},
                max_episode_steps=_task.max_episode_steps,
            )

__all__ = ["DEPRECATED_IDS", "PAN_TO_STOVE_ID", "TASK_IDS"]
