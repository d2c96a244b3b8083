"""Property tests of ``FactoredSkills/KitchenPanToStove-v0``: over drawn kitchens, seeds and action sequences the
agent never stands in a counter or unit or off the floor, and rewards follow the kitchen's rule (+100
once the pan is on a burner, which ends the episode, -1 otherwise).

Kitchens are stored layouts and layouts sampled with the simulator's own solvability check as the
validator. Building a PyBullet world costs tens of milliseconds, so each kitchen's env is built once per
module and reused across examples (``reset(seed=...)`` makes every example independent of the last).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import kitchen_sim
from kitchen_sim.planning import check_solvable, plan_pan_to_stove
from kitchen_sim.state import BASE_ACTIONS, EMPTY_HAND
from kitchen_sim.tasks import PAN_TO_STOVE
from scenes.kitchen_layout import GRID_SIZE
from scenes.kitchen_sampler import KitchenLayoutSampler

GOAL_REWARD, STEP_REWARD = PAN_TO_STOVE.goal_reward, PAN_TO_STOVE.step_reward

PROPERTY = settings(
    max_examples=15,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)

kitchens = st.tuples(st.just("train"), st.integers(0, 19)) | st.tuples(st.just("test"), st.integers(0, 9))
kitchens |= st.tuples(st.just("sampled"), st.integers(0, 3))


@pytest.fixture(scope="module")
def envs():
    """Kitchen -> its env, built on first use and closed when the module is done."""
    made: dict[tuple[str, int], gym.Env] = {}

    def get(kitchen: tuple[str, int]) -> gym.Env:
        if kitchen not in made:
            kind, number = kitchen
            if kind == "sampled":
                sampler = KitchenLayoutSampler(validator=check_solvable)
                layout = sampler.sample(np.random.default_rng([7, number]), name=f"sampled/{number}")
                made[kitchen] = gym.make(kitchen_sim.PAN_TO_STOVE_ID, layout=layout)
            else:
                made[kitchen] = gym.make(kitchen_sim.PAN_TO_STOVE_ID, split=kind, index=number)
        return made[kitchen]

    yield get
    for env in made.values():
        env.close()


def check(env: gym.Env, obs: np.ndarray) -> None:
    """The agent is on reachable free floor inside the room, and the observation says where."""
    base = env.unwrapped
    state = base.state
    cell = (state.x, state.y)
    assert 0 <= state.x < GRID_SIZE and 0 <= state.y < GRID_SIZE and state.rotation in range(4)
    assert cell not in base.layout.blocked_cells(), f"agent inside a counter or unit at {cell}"
    assert cell in base.layout.reachable_cells()
    assert (obs[0], obs[1], obs[2]) == (state.x, state.y, state.rotation)
    assert env.observation_space.contains(obs)


def step(env: gym.Env, action: int) -> bool:
    """One checked step; returns whether the episode terminated."""
    obs, reward, terminated, truncated, _ = env.step(action)
    check(env, obs)
    assert reward in (STEP_REWARD, GOAL_REWARD)
    on_burner = env.unwrapped.model.success(env.unwrapped.state)
    assert terminated == (reward == GOAL_REWARD) == on_burner
    assert not truncated  # sequences stay far below the 500-step cap
    return terminated


@PROPERTY
@given(kitchens, st.integers(0, 2**16), st.lists(st.sampled_from(BASE_ACTIONS), max_size=60))
def test_the_agent_stays_on_free_floor_and_rewards_are_minus_one_or_goal(envs, kitchen, seed, actions):
    """Whatever the kitchen, seed and actions, the agent stays on reachable free floor, every reward is
    -1 except +100 exactly when the pan comes to rest on a burner, which ends the episode."""
    event(f"{kitchen[0]} kitchen")
    env = envs(kitchen)
    obs, _ = env.reset(seed=seed)
    check(env, obs)
    for action in actions:
        if step(env, int(action)):
            obs, _ = env.reset(seed=seed + 1)
            check(env, obs)
    # Then finish the task along a shortest plan (only the pan can be in hand).
    base = env.unwrapped
    assert base.state.held == EMPTY_HAND or base.dynamics.pickupables[base.state.held] == "Pan"
    plan = plan_pan_to_stove(base.dynamics, base.state)
    assert plan, f"{base.layout.name}: no plan to the stove from {base.state}"
    ends = [step(env, int(action)) for action in plan]
    assert ends == [False] * (len(plan) - 1) + [True]
    event("finished along the shortest plan")
