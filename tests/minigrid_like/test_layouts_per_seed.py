"""Grid ids draw a domain of their split at each reset: different seeds, different layouts."""

from __future__ import annotations

import gymnasium as gym
import pytest

import minigrid_like

DRAWING = sorted(i for i in (*minigrid_like.ENV_IDS, *minigrid_like.MINIGRID_IDS) if "Random" not in i)
RESAMPLING = ["FactoredSkills/KeyDoorRandom-v0", "FactoredSkills/KeyDoorRandomMinigrid-v0"]


@pytest.mark.parametrize("env_id", DRAWING + RESAMPLING)
def test_different_seeds_give_different_layouts(env_id) -> None:
    env = gym.make(env_id)
    layouts = []
    for seed in range(4):
        env.reset(seed=seed)
        layouts.append(env.unwrapped.layout)
    assert len(set(layouts)) == 4
    env.reset(seed=2)
    assert env.unwrapped.layout == layouts[2]  # the same seed, the same layout
    if env_id in DRAWING:
        env.reset(seed=7)
        assert env.unwrapped.layout_name == "train/7"


@pytest.mark.parametrize("env_id", DRAWING + RESAMPLING)
def test_make_vec_gives_different_layouts_by_default(env_id) -> None:
    vec = gym.make_vec(env_id, 4)
    vec.reset()
    assert len({env.unwrapped.layout for env in vec.envs}) == 4
    vec.reset(seed=0)
    assert len({env.unwrapped.layout for env in vec.envs}) == 4
    vec.close()


def test_unseeded_resets_after_a_seeded_one_are_reproducible() -> None:
    names = []
    for _ in range(2):
        env = gym.make("FactoredSkills/KeyDoor-v0")
        env.reset(seed=3)
        drawn = []
        for _ in range(5):
            env.reset()
            drawn.append(env.unwrapped.layout_name)
        names.append(drawn)
    assert names[0] == names[1] and len(set(names[0])) > 1


def test_a_fixed_index_or_layout_name_keeps_one_layout() -> None:
    for kwargs in ({"index": 4}, {"layout": "train/4"}):
        env = gym.make("FactoredSkills/KeyDoor-v0", **kwargs)
        drawn = set()
        for seed in range(5):
            env.reset(seed=seed)
            drawn.add(env.unwrapped.layout_name)
        assert drawn == {"train/4"}
    test = gym.make("FactoredSkills/KeyDoor-v0", split="test")
    test.reset(seed=21)
    assert test.unwrapped.layout_name == "test/1"  # 20 test domains


def test_a_state_option_keeps_the_current_layout() -> None:
    env = gym.make("FactoredSkills/KeyDoor-v0")
    env.reset(seed=5)
    state = env.unwrapped.latent_state
    env.reset(options={"state": state})
    assert env.unwrapped.layout_name == "train/5" and env.unwrapped.latent_state == state
