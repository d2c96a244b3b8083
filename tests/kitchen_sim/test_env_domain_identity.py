"""The gymnasium env is the task the experiments learn on: on every stored layout, env and tabulated
domain give identical transitions, observations and rewards (random steps, then a shortest way to the
goal, then a step after the end)."""

from __future__ import annotations

import numpy as np
import pytest

from kitchen_sim.env import KitchenEnv
from kitchen_sim.tasks import TASKS
from scenes.kitchen_dataset import SPLITS, kitchen_task_split
from tests.kitchen_sim.conftest import stored_domain

STORED = [f"{split}/{i}" for split, count in SPLITS.items() for i in range(count)]
OTHER_TASKS = [
    (name, f"{split}/{kitchen_task_split(name)[split][0]}")
    for name in TASKS
    if name != "PanToStove"
    for split in ("train", "test")
]


def _steps_to_goal(table, goal: np.ndarray) -> np.ndarray:
    """Fewest steps from every state to a goal state (backwards breadth-first search over the table)."""
    distance = np.where(goal, 0, -1)
    frontier = np.flatnonzero(goal)
    while frontier.size:
        reaches = np.isin(table.next_state, frontier).any(axis=1) & (distance < 0)
        distance[reaches] = distance[frontier[0]] + 1
        frontier = np.flatnonzero(reaches)
    return distance


def compare(task: str, ref: str, random_steps: int, seed: int) -> None:
    domain = stored_domain(ref, task)
    table, tables = domain.transition_table(), domain.tables
    observations = domain.observation_table()
    to_goal = _steps_to_goal(table, tables.success)
    env = KitchenEnv(task=task, layout=ref, observation="named")
    rng = np.random.default_rng(seed)
    try:
        assert env.variable_names == domain.variable_names and env.action_space.n == domain.n_actions
        assert env.get_action_meanings() == list(tables.actions)
        start = int(rng.choice(tables.start_indices))
        obs, info = env.reset(options={"start": domain.states[start]})
        assert np.array_equal(obs, observations[start].astype(np.float32)) and not info["success"]
        s = start
        for k in range(random_steps + int(to_goal.max()) + 2):
            if k < random_steps:
                action = int(rng.integers(env.action_space.n))
            else:  # a step that brings the goal one closer (or any action once there)
                closer = [a for a in range(table.n_actions) if to_goal[table.next_state[s, a]] < to_goal[s]]
                action = closer[0] if closer and not tables.success[s] else 0
            obs, reward, terminated, truncated, info = env.step(action)
            s, expected_reward, done = table.step(s, action)
            assert env.unwrapped.state == domain.states[s]
            assert np.array_equal(obs, observations[s].astype(np.float32))
            assert (reward, terminated, truncated) == (expected_reward, done, False)
            assert info["success"] == bool(tables.success[s])
            if k >= random_steps and tables.success[s] and reward == 0.0:
                break  # one step after the end: absorbing, reward 0 in both
        assert tables.success[s], f"{task} on {ref}: the goal was not reached"
    finally:
        env.close()


@pytest.mark.parametrize("ref", STORED)
def test_pan_to_stove_env_is_the_domain(ref):
    compare("PanToStove", ref, random_steps=12, seed=len(ref) + int(ref.split("/")[1]))


@pytest.mark.parametrize(("task", "ref"), OTHER_TASKS)
def test_every_task_env_is_its_domain(task, ref):
    compare(task, ref, random_steps=25, seed=3)
