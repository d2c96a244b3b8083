"""Kitchen ids draw a hosting layout of their split at each reset, as the grid ids do (the shared rule
and ``make_vec`` are checked on every id in ``tests/test_conventions.py``)."""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
import pytest

import kitchen_sim
from kitchen_sim.env import KEPT_KITCHENS, KitchenEnv
from scenes.kitchen_dataset import kitchen_task_split

IDS = sorted(kitchen_sim.TASK_IDS)


@pytest.mark.parametrize("env_id", IDS)
def test_seeds_draw_the_hosting_layouts_in_order(env_id) -> None:
    hosts = kitchen_task_split(kitchen_sim.TASK_IDS[env_id])["train"]
    env = gym.make(env_id)
    try:
        assert env.unwrapped.layout_name == f"train/{hosts[0]}"  # before the first reset
        for seed in (0, 1, len(hosts) + 1):
            env.reset(seed=seed)
            assert env.unwrapped.layout_name == f"train/{hosts[seed % len(hosts)]}"
    finally:
        env.close()


def test_a_drawn_kitchen_is_the_kitchen_made_directly() -> None:
    """Observations after a draw (also of a kitchen kept from an earlier draw) equal those of an env
    made on that layout, from the same seed."""
    drawing = gym.make("FactoredSkills/KitchenMugToSink-v0", split="test")
    try:
        for seed in (1, 2, 1 + len(kitchen_task_split("MugToSink")["test"])):
            obs, _ = drawing.reset(seed=seed)
            fixed = KitchenEnv(task="MugToSink", layout=drawing.unwrapped.layout_name)
            try:
                expected, _ = fixed.reset(seed=seed)
                assert np.array_equal(obs, expected)
                for action in (2, 1, 2, 0, 3):
                    assert np.array_equal(drawing.step(action)[0], fixed.step(action)[0])
            finally:
                fixed.close()
    finally:
        drawing.close()


def test_unseeded_resets_after_a_seeded_one_are_reproducible() -> None:
    drawn = []
    for _ in range(2):
        env = gym.make("FactoredSkills/KitchenPanToStove-v0")
        env.reset(seed=5)
        drawn.append([(env.reset()[0].tobytes(), env.unwrapped.layout_name) for _ in range(6)])
        env.close()
    assert drawn[0] == drawn[1] and len({name for _, name in drawn[0]}) > 1


def test_kept_kitchens_are_bounded() -> None:
    env = KitchenEnv()
    try:
        for seed in range(KEPT_KITCHENS + 3):
            env.reset(seed=seed)
        assert len(env._kitchens) == KEPT_KITCHENS
        assert env.layout_name in env._kitchens
    finally:
        env.close()


def test_a_copy_keeps_the_drawn_kitchen() -> None:
    env = KitchenEnv(task="PanToStove")
    try:
        env.reset(seed=3)
        twin = copy.deepcopy(env)
        try:
            assert twin.layout_name == env.layout_name == "train/3"
            assert np.array_equal(env.step(2)[0], twin.step(2)[0])
        finally:
            twin.close()
    finally:
        env.close()


def test_a_fixed_layout_is_never_redrawn() -> None:
    for kwargs in ({"split": "train", "index": 4}, {"layout": "train/4"}):
        env = KitchenEnv(**kwargs)
        try:
            assert {(env.reset(seed=seed), env.layout_name)[1] for seed in range(4)} == {"train/4"}
        finally:
            env.close()


def test_the_named_observation_needs_a_fixed_layout() -> None:
    with pytest.raises(ValueError, match="observation='named' .* needs one fixed layout"):
        KitchenEnv(observation="named")
    KitchenEnv(observation="named", index=0).close()
