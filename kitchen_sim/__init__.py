"""The PyBullet kitchen (dissertation §4.6, replacing AI2-THOR): sampled layouts, tasks, metadata, frames.

Importing the package registers one gymnasium id per task of :mod:`kitchen_sim.tasks`
(``KitchenSim-PanToStove-v0``, ``KitchenSim-MugToSink-v0``, ``KitchenSim-BreadToToaster-v0``,
``KitchenSim-AppleInFridge-v0``), each with its ``max_episode_steps``; PyBullet itself is only imported
when an environment or world is made::

    import gymnasium as gym
    import kitchen_sim  # noqa: F401  (registers the envs)

    env = gym.make("KitchenSim-PanToStove-v0", split="train", index=0, render_mode="rgb_array")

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

from gymnasium.envs.registration import register, registry

from kitchen_sim.tasks import TASKS

PAN_TO_STOVE_ID = TASKS["PanToStove"].gym_id
#: Registered gymnasium id -> task name.
TASK_IDS: dict[str, str] = {task.gym_id: name for name, task in TASKS.items()}

for _task in TASKS.values():
    if _task.gym_id not in registry:
        register(
            id=_task.gym_id,
            entry_point="kitchen_sim.env:KitchenEnv",
            kwargs={"task": _task.name},
            max_episode_steps=_task.max_episode_steps,
        )

__all__ = ["PAN_TO_STOVE_ID", "TASK_IDS"]
