"""FactoredSkills/KitchenPanToStove-v0: gymnasium API, determinism, reward, random starts, frames, close()."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pybullet as p
import pytest
from gymnasium.utils.env_checker import check_env

import kitchen_sim
from kitchen_sim.env import PanToStoveEnv
from kitchen_sim.planning import plan_pan_to_stove
from kitchen_sim.state import Action
from kitchen_sim.tasks import PAN_TO_STOVE
from scenes.kitchen_dataset import kitchen_layout_path

GOAL_REWARD, STEP_REWARD = PAN_TO_STOVE.goal_reward, PAN_TO_STOVE.step_reward


@pytest.fixture(scope="module")
def env():
    environment = PanToStoveEnv(split="test", index=1, render_mode="rgb_array", frame_size=48)
    yield environment
    environment.close()


def test_passes_gymnasium_check_env():
    made = gym.make(
        "FactoredSkills/KitchenPanToStove-v0", split="test", index=1, render_mode="rgb_array", frame_size=48
    )
    try:
        check_env(made.unwrapped, skip_render_check=False)
    finally:
        made.close()


def test_registered_and_made_by_split_index_or_file():
    assert kitchen_sim.PAN_TO_STOVE_ID in gym.registry
    made = gym.make("FactoredSkills/KitchenPanToStove-v0", split="train", index=4)
    try:
        assert made.spec.max_episode_steps == 500
        assert made.unwrapped.layout.name == "train/04"
    finally:
        made.close()
    by_file = PanToStoveEnv(layout_path=kitchen_layout_path("test", 2))
    try:
        assert by_file.layout.name == "test/02"
    finally:
        by_file.close()


def test_reset_is_deterministic_and_starts_are_random(env):
    first, info = env.reset(seed=7)
    again, info_again = env.reset(seed=7)
    assert np.array_equal(first, again) and info["metadata"] == info_again["metadata"]
    starts = {env.reset(seed=s)[1]["state"][:3] for s in range(12)}
    assert len(starts) >= 6
    for x, y, rotation in starts:
        assert env.layout.is_free((x, y)) and rotation in range(4)


def test_reset_options(env):
    _, info = env.reset(options={"start": "layout"})
    a = env.layout.agent
    assert info["state"][:3] == (a.x, a.y, a.rotation)
    cell = env.layout.reachable_cells()[3]
    _, info = env.reset(options={"start": (cell[0], cell[1], 2)})
    assert info["state"][:3] == (cell[0], cell[1], 2)
    with pytest.raises(ValueError, match="options\\['start'\\] must be"):
        env.reset(options={"start": "anywhere"})
    with pytest.raises(ValueError, match="not reachable free floor"):
        env.reset(options={"start": (0, 0, 9)} if not env.layout.is_free((0, 0)) else {"start": (20, 20, 0)})


def test_rewards_along_a_shortest_plan(env):
    env.reset(seed=3)
    plan = plan_pan_to_stove(env.dynamics, env.state)
    assert plan and Action.PickupObject in plan and plan[-1] == Action.PutObject
    rewards = []
    for k, action in enumerate(plan):
        obs, reward, terminated, truncated, info = env.step(int(action))
        rewards.append(reward)
        assert terminated == (k == len(plan) - 1) and not truncated
        assert obs in env.observation_space
        assert info["success"] == terminated
    assert rewards == [STEP_REWARD] * (len(plan) - 1) + [GOAL_REWARD]
    pan = next(o for o in info["metadata"]["objects"] if o["name"] == "Pan")
    assert not pan["isPickedUp"] and pan["parentReceptacles"][0].startswith("StoveBurner|")
    assert info["lastAction"] == "PutObject" and info["lastActionSuccess"]


def test_failed_action_is_reported(env):
    env.reset(options={"start": "layout"})
    _, reward, _, _, info = env.step(int(Action.PutObject))  # nothing held
    assert reward == STEP_REWARD and not info["lastActionSuccess"]
    with pytest.raises(ValueError, match="action must be an index, Action or THOR action string"):
        env.step(5)
    for bad in (2.7, "2", True, "OpenObject", Action.OpenObject):
        with pytest.raises(ValueError, match="4 PutObject"):
            env.step(bad)


def test_same_seed_same_actions_same_metadata_and_frames():
    runs = []
    for _ in range(2):
        environment = PanToStoveEnv(split="train", index=2, render_mode="rgb_array", frame_size=40)
        try:
            environment.reset(seed=21)
            rng = np.random.default_rng(21)
            record = []
            for _ in range(40):
                obs, _, terminated, _, info = environment.step(int(rng.integers(5)))
                record.append((obs, info["metadata"], environment.render(), environment.render_topdown(48)))
                if terminated:
                    break
            runs.append(record)
        finally:
            environment.close()
    for (o1, m1, f1, t1), (o2, m2, f2, t2) in zip(*runs, strict=True):
        assert np.array_equal(o1, o2) and m1 == m2 and np.array_equal(f1, f2) and np.array_equal(t1, t2)


def test_render_modes_and_close():
    environment = PanToStoveEnv(split="test", index=0)
    environment.reset(seed=0)
    assert environment.render() is None  # no render_mode
    assert environment.render_agent_view(32).shape == (32, 32, 3)
    client = environment.world.client
    environment.close()
    assert not p.isConnected(physicsClientId=client)
    with pytest.raises(ValueError, match="render_mode must be None or 'rgb_array'"):
        PanToStoveEnv(render_mode="human")
    with pytest.raises(ValueError, match="frame_size"):
        PanToStoveEnv(frame_size=3)
