"""The ``...Minigrid-v0`` ids run code written against Farama Minigrid unchanged.

``minigrid_agent`` below is written for ``gym.make("MiniGrid-DoorKey-5x5-v0")`` (Minigrid's own
attributes, action enum and observation dict); the test runs the same function on the real Minigrid
env and on every compatible id. ``minigrid`` is a test dependency only: the package never imports it.
"""

from __future__ import annotations

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import minigrid_like

minigrid = pytest.importorskip("minigrid")
from minigrid.core.constants import COLOR_TO_IDX, DIR_TO_VEC, OBJECT_TO_IDX, STATE_TO_IDX  # noqa: E402

from minigrid_like import minigrid_compat  # noqa: E402

COMPATIBLE = sorted(minigrid_like.MINIGRID_IDS)


def minigrid_agent(env: gym.Env, seed: int, steps: int = 60) -> dict:
    """A Minigrid agent loop: look ahead in the image, pick up keys, open doors, walk, turn otherwise."""
    obs, _ = env.reset(seed=seed)
    actions = env.unwrapped.actions
    rng = np.random.default_rng(seed)
    seen: set[int] = set()
    total = 0.0
    for _ in range(steps):
        image, direction, mission = obs["image"], obs["direction"], obs["mission"]
        assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
        assert isinstance(mission, str) and 0 <= direction < 4
        assert env.observation_space.contains(obs)
        k = image.shape[0]
        ahead = image[k // 2, k - 2]  # the cell in front of the agent
        seen.update(int(v) for v in np.unique(image[:, :, 0]))
        if ahead[0] == OBJECT_TO_IDX["key"]:
            action = actions.pickup
        elif ahead[0] == OBJECT_TO_IDX["door"] and ahead[2] == STATE_TO_IDX["locked"]:
            action = actions.toggle
        elif ahead[0] in (OBJECT_TO_IDX["empty"], OBJECT_TO_IDX["goal"]) and rng.random() < 0.7:
            action = actions.forward
        else:
            action = rng.choice([actions.left, actions.right])
        before = tuple(env.unwrapped.agent_pos), env.unwrapped.agent_dir
        obs, reward, terminated, truncated, _ = env.step(action)
        total += float(reward)
        if action == actions.forward and tuple(env.unwrapped.agent_pos) != before[0]:
            assert tuple(env.unwrapped.agent_pos) == tuple(np.add(before[0], DIR_TO_VEC[before[1]]))
        if action == actions.left:
            assert env.unwrapped.agent_dir == (before[1] - 1) % 4
        if action == actions.right:
            assert env.unwrapped.agent_dir == (before[1] + 1) % 4
        if terminated or truncated:
            obs, _ = env.reset()
    return {"seen": seen, "return": total}


def test_the_same_agent_code_runs_on_minigrid_and_on_every_compatible_id() -> None:
    real = gym.make("MiniGrid-DoorKey-5x5-v0")
    assert minigrid_agent(real, seed=0)["seen"] >= {OBJECT_TO_IDX["wall"]}
    for env_id in COMPATIBLE:
        env = gym.make(env_id)
        result = minigrid_agent(env, seed=0)
        assert OBJECT_TO_IDX["wall"] in result["seen"], env_id
        assert [a.name for a in env.unwrapped.actions] == [a.name for a in real.unwrapped.actions]
        assert [int(a) for a in env.unwrapped.actions] == [int(a) for a in real.unwrapped.actions]
        assert set(env.observation_space.spaces) == set(real.observation_space.spaces)
        assert env.observation_space["image"].dtype == real.observation_space["image"].dtype


@pytest.mark.parametrize("env_id", ["MiniGrid-DoorKey-5x5-v0", *COMPATIBLE])
def test_gymnasium_check_env(env_id) -> None:
    check_env(gym.make(env_id).unwrapped, skip_render_check=True)


def test_the_tables_are_minigrids() -> None:
    assert minigrid_compat.OBJECT_TO_IDX == OBJECT_TO_IDX
    assert minigrid_compat.COLOR_TO_IDX == COLOR_TO_IDX
    assert minigrid_compat.STATE_TO_IDX == STATE_TO_IDX


def test_the_image_encodes_the_layout_as_minigrid_would() -> None:
    env = gym.make("FactoredSkills/KeyDoorLocal5x5Minigrid-v0", index=0)
    obs, _ = env.reset(seed=0)
    base = env.unwrapped.base
    plan = base.world.shortest_plan()
    seen_key = seen_open = False
    for action in plan:
        image = obs["image"]
        x, y, d = env.unwrapped.agent_pose
        k = image.shape[0]
        assert image.shape == (5, 5, 3) and obs["direction"] == d
        front = image[k // 2, k - 2]
        fx, fy = x + DIR_TO_VEC[d][0], y + DIR_TO_VEC[d][1]
        layout = base.layout
        if (fx, fy) in layout.walls:
            assert tuple(front) == (OBJECT_TO_IDX["wall"], COLOR_TO_IDX["grey"], 0)
        for pair, held, opened in zip(
            layout.pairs, base.latent_state[3::2], base.latent_state[4::2], strict=True
        ):
            if (fx, fy) == pair.key and not held:
                assert tuple(front) == (OBJECT_TO_IDX["key"], COLOR_TO_IDX[pair.colour], 0)
                seen_key = True
            if (fx, fy) == pair.door:
                state = STATE_TO_IDX["open" if opened else "locked"]
                assert tuple(front) == (OBJECT_TO_IDX["door"], COLOR_TO_IDX[pair.colour], state)
                seen_open |= bool(opened)
        suite_to_minigrid = {0: 0, 1: 1, 2: 2, 3: 3, 4: 5}  # "use" is Minigrid's toggle
        obs, reward, terminated, _, info = env.step(suite_to_minigrid[action])
    assert terminated and info["success"] and seen_key


def test_drop_and_done_change_nothing_but_cost_a_step() -> None:
    env = gym.make("FactoredSkills/KeyDoorMinigrid-v0")
    obs, _ = env.reset(seed=0)
    for action in (env.unwrapped.actions.drop, env.unwrapped.actions.done):
        nxt, reward, terminated, truncated, info = env.step(action)
        assert reward == -1.0 and not terminated and not truncated and not info["success"]
        assert (nxt["image"] == obs["image"]).all() and nxt["direction"] == obs["direction"]
    with pytest.raises(ValueError):
        env.step(7)


def test_the_package_does_not_import_minigrid() -> None:
    code = "import sys, minigrid_like, minigrid_like.minigrid_compat, gymnasium as g; g.make('FactoredSkills/KeyDoorMinigrid-v0').reset(seed=0); assert 'minigrid' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)
