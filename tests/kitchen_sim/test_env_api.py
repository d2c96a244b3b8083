"""The kitchen env's API beyond the basics: action names, the end of an episode, copies, THOR metadata."""

from __future__ import annotations

import copy
import pickle

import gymnasium as gym
import numpy as np
import pybullet as p
import pytest

import kitchen_sim  # noqa: F401  (registers the ids)
from kitchen_sim.env import KitchenEnv, PanToStoveEnv
from kitchen_sim.planning import shortest_plan


@pytest.fixture(scope="module")
def env():
    environment = PanToStoveEnv(split="test", index=2)
    yield environment
    environment.close()


def test_action_meanings_and_thor_action_strings():
    made = gym.make("FactoredSkills/KitchenAppleInFridge-v0", split="test")
    try:
        meanings = made.unwrapped.get_action_meanings()
        assert meanings == [
            "RotateLeft",
            "RotateRight",
            "MoveAhead",
            "PickupObject",
            "PutObject",
            "OpenObject",
            "CloseObject",
        ]
        made.reset(seed=1)
        by_name = [made.step(name)[4]["state"] for name in ("RotateLeft", "MoveAhead", "RotateRight")]
        made.reset(seed=1)
        by_index = [
            made.step(meanings.index(name))[4]["state"] for name in ("RotateLeft", "MoveAhead", "RotateRight")
        ]
        assert by_name == by_index
        assert made.step("OpenObject")[4]["lastAction"] == "OpenObject"
    finally:
        made.close()


def test_step_after_the_end_pays_nothing_and_changes_nothing(env):
    env.reset(seed=4)
    for action in shortest_plan(env.model, env.state):
        obs, reward, terminated, _, info = env.step(action.name)
    assert terminated and reward == 100.0 and info["success"]
    done = env.state
    for action in ("PickupObject", "PutObject", "MoveAhead"):  # no second +100 for re-placing the pan
        again, reward, terminated, truncated, info = env.step(action)
        assert (reward, terminated, truncated) == (0.0, True, False)
        assert env.state == done and np.array_equal(again, obs) and info["success"]
        assert not info["lastActionSuccess"]
    _, info = env.reset(seed=4)
    assert not info["success"] and env.state != done


@pytest.mark.parametrize("how", ["deepcopy", "pickle"])
def test_copies_rebuild_their_own_client(env, how):
    env.reset(seed=9)
    for action in ("RotateLeft", "MoveAhead", "MoveAhead"):
        env.step(action)
    twin = copy.deepcopy(env) if how == "deepcopy" else pickle.loads(pickle.dumps(env))
    try:
        assert twin.world.client != env.world.client and twin.state == env.state
        assert twin.np_random.bit_generator.state == env.np_random.bit_generator.state
        for action in (0, 2, 3, 2, 1):
            ours, theirs = env.step(action), twin.step(action)
            assert np.array_equal(ours[0], theirs[0]) and ours[1:4] == theirs[1:4]
            assert ours[4]["metadata"] == theirs[4]["metadata"]
        assert np.array_equal(env.reset()[0], twin.reset()[0])  # the same generator draws the same start
        assert np.array_equal(env.render_agent_view(32), twin.render_agent_view(32))
    finally:
        twin.close()
    assert p.isConnected(physicsClientId=env.world.client)  # closing the copy left the original alone


def test_a_world_refuses_to_be_copied(env):
    for attempt in (copy.copy, copy.deepcopy, pickle.dumps):
        with pytest.raises(TypeError, match="owns a PyBullet client"):
            attempt(env.world)


def test_gym_made_env_copies_through_its_wrappers():
    made = gym.make("FactoredSkills/KitchenMugToSink-v0", split="train")
    try:
        made.reset(seed=0)
        twin = copy.deepcopy(made)
        assert twin.unwrapped.world.client != made.unwrapped.world.client
        assert np.array_equal(made.step(2)[0], twin.step(2)[0])
        twin.close()
    finally:
        made.close()


def test_thor_metadata_is_y_up_with_degrees():
    native = KitchenEnv(layout="test/0", metadata_format="native")
    thor = KitchenEnv(layout="test/0", metadata_format="thor")
    try:
        a, b = native.reset(seed=3)[1]["metadata"], thor.reset(seed=3)[1]["metadata"]
        for ours, theirs in zip(a["objects"], b["objects"], strict=True):
            position, thor_position = ours["position"], theirs["position"]
            assert (thor_position["x"], thor_position["y"], thor_position["z"]) == (
                position["x"],
                position["z"],
                position["y"],
            )
            assert set(theirs["rotation"]) == {"x", "y", "z"} and 0 <= theirs["rotation"]["y"] < 360
            kind, x, y, z = ours["objectId"].split("|")
            assert theirs["objectId"] == f"{kind}|{x}|{z}|{y}"
        pan = next(o for o in b["objects"] if o["objectType"] == "Pan")
        assert pan["parentReceptacles"][0].startswith("CounterTop|")
        assert b["agent"]["rotation"] == {"x": 0.0, "y": float(a["agent"]["rotation"]), "z": 0.0}
        assert (
            b["cameraPosition"]["y"] == a["agent"]["position"]["z"] == 1.5
            and b["agent"]["position"]["y"] == 0
        )
        with pytest.raises(ValueError, match="metadata_format"):
            KitchenEnv(layout="test/0", metadata_format="unity")
    finally:
        native.close()
        thor.close()


def test_docstring_examples_run():
    import doctest

    import kitchen_sim.domain
    import kitchen_sim.env

    for module in (kitchen_sim.env, kitchen_sim.domain):
        result = doctest.testmod(module)
        assert result.attempted > 0 and result.failed == 0


def test_bad_constructor_arguments_are_one_clear_error():
    with pytest.raises(ValueError, match="visibility_distance must be a number of metres"):
        gym.make("FactoredSkills/KitchenPanToStove-v0", visibility_distance=1e300)
    with pytest.raises(ValueError, match="random_start must be True or False, not 'no'"):
        KitchenEnv(layout="test/0", random_start="no")


def test_a_non_integral_start_is_refused_and_a_closed_env_cannot_be_reset():
    env = KitchenEnv(layout="test/0")
    try:
        with pytest.raises(ValueError, match="whole numbers"):
            env.reset(options={"start": (1.5, 2, 0)})
        env.reset(seed=0)
    finally:
        env.close()
    with pytest.raises(RuntimeError, match="closed"):
        env.reset()
    with pytest.raises(RuntimeError, match="closed"):
        env.step(0)
