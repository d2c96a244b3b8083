"""A kitchen task as a gymnasium env that steps through its tabulated transitions, observed as the slots table.

``FactoredSkills/KitchenPanToStove-v0`` computes each new state with PyBullet (visibility, put-down) the
first time it meets it, in every copy of the env; PPO needs tens of thousands of steps in several copies.
The tabulated kitchen (:class:`kitchen_sim.domain.KitchenDomain`) holds those same transitions — the
same :class:`kitchen_sim.tasks.model.TaskModel` steps, over every reachable state — and the factored
learners run on it. :class:`TabulatedKitchen` serves them to PPO: the observation of a state is the
gymnasium env's ``slots`` observation of it (:mod:`kitchen_sim.slots`, encoded by that env's own
:class:`~kitchen_sim.slots.SlotEncoder`), rewards and termination are the table's (+100 on the step
that completes the task, -1 otherwise). Resets draw a start state uniformly from the kitchen's starts
(the gymnasium env's random starts) with the env's ``np_random``, or return to one fixed state.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from factoring.domain import observation_matrix
from kitchen_sim.slots import SlotEncoder

__all__ = ["TabulatedKitchen", "slot_table"]


def slot_table(domain: Any, ref: str, task: str) -> np.ndarray:
    """``(states, 411)`` float32: the slots observation of every latent state of ``domain`` (a tabulated
    kitchen of the stored layout ``ref``), encoded by the gymnasium env of ``ref`` and ``task``."""
    from kitchen_sim.env import KitchenEnv

    env = KitchenEnv(task=task, layout=ref)
    try:
        named_like_env = _named_like(env, domain, ref, task)
        encoder: SlotEncoder = env.slots
    finally:
        env.close()
    named = observation_matrix(named_like_env)
    return np.stack([encoder.encode(row) for row in named])


def _named_like(env: Any, domain: Any, ref: str, task: str) -> Any:
    """``domain``, or where it names objects by class (``variables="lifted"``) the same kitchen tabulated with
    the env's per-instance names: the same latent states and transitions (checked), named as the env's
    vector is, which the slots encoder reads."""
    if tuple(env.variable_names) == tuple(domain.variable_names):
        return domain
    from kitchen_sim.domain import KitchenDomain
    from scenes.kitchen_dataset import load_kitchen_layout

    instance = KitchenDomain.from_layout(
        load_kitchen_layout(ref), name=ref, bearing=True, task=task, variables="instance"
    )
    ours, theirs = domain.transition_table(), instance.transition_table()
    if tuple(env.variable_names) != tuple(instance.variable_names) or not (
        np.array_equal(ours.next_state, theirs.next_state) and np.array_equal(ours.reward, theirs.reward)
    ):
        raise ValueError(f"{ref}: the env's named vector differs from the tabulated kitchen's")
    return instance


class TabulatedKitchen(gym.Env):
    """The tabulated kitchen ``domain`` with observations ``slots`` (:func:`slot_table`); ``start``: the
    latent state every episode starts in (None: a random start state per reset)."""

    metadata = {"render_modes": []}  # noqa: RUF012 (gymnasium convention)

    def __init__(self, domain: Any, slots: np.ndarray, start: int | None = None):
        table = domain.transition_table()
        self._next, self._reward, self._done = table.next_state, table.reward, table.done
        self._slots = slots
        self._starts = np.asarray(domain.tables.start_indices, dtype=np.int64)
        self._start = start
        self._state = -1
        self.observation_space = gym.spaces.Box(*SlotEncoder.bounds(), dtype=np.float32)
        self.action_space = gym.spaces.Discrete(table.next_state.shape[1])

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if self._start is None:
            self._state = int(self._starts[int(self.np_random.integers(len(self._starts)))])
        else:
            self._state = int(self._start)
        return self._slots[self._state].copy(), {"success": False}

    def step(self, action):
        if self._state < 0:
            raise RuntimeError("call reset() before step()")
        state, action = self._state, int(action)
        self._state = int(self._next[state, action])
        done = bool(self._done[state, action])
        return (
            self._slots[self._state].copy(),
            float(self._reward[state, action]),
            done,
            False,
            {"success": done},
        )
