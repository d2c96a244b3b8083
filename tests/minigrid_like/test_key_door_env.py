"""The gymnasium env: every registered id passes check_env, is deterministic, pickles; rewards,
episode end, variable names and groups of each observation variant."""

from __future__ import annotations

import doctest
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import minigrid_like
import minigrid_like.key_door_env
from minigrid_like.core import KeyDoorWorld
from minigrid_like.observations import MAX_CELL_CODE, local_view
from scenes.grid_files import save_layout
from scenes.grid_layout import GridLayout
from scenes.grid_sampler import suite_layout

IDS = list(minigrid_like.ENV_IDS)


def rollout(env: gym.Env, seed: int, steps: int, action_seed: int = 0):
    """Observations, rewards and ends of ``steps`` random actions with resets at episode ends."""
    actions = np.random.default_rng(action_seed).integers(0, 5, steps)
    obs, _ = env.reset(seed=seed)
    record = [obs]
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a)
        record.append((obs, reward, terminated, truncated))
        if terminated or truncated:
            record.append(env.reset()[0])
    return record


def same(a, b) -> bool:
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.dtype == b.dtype and np.array_equal(a, b)
    if not isinstance(a, (list, tuple)):
        return type(a) is type(b) and a == b
    return (
        isinstance(b, (list, tuple))
        and len(a) == len(b)
        and all(same(x, y) for x, y in zip(a, b, strict=True))
    )


@pytest.mark.parametrize("env_id", IDS)
def test_every_registered_id_passes_check_env_without_warnings(env_id) -> None:
    for render_mode in (None, "rgb_array"):
        env = gym.make(env_id, render_mode=render_mode)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(env.unwrapped)
        assert [str(w.message) for w in caught] == []


@pytest.mark.parametrize("env_id", IDS)
def test_every_registered_id_is_deterministic_under_reset_seed(env_id) -> None:
    a = rollout(gym.make(env_id, max_steps=60), seed=5, steps=300)
    b = rollout(gym.make(env_id, max_steps=60), seed=5, steps=300)
    assert same(a, b)
    # Re-seeding the same env instance replays it too.
    env = gym.make(env_id, max_steps=60)
    rollout(env, seed=9, steps=50)
    assert same(rollout(env, seed=5, steps=300), a)


@pytest.mark.parametrize("env_id", IDS)
def test_every_registered_id_pickles_mid_episode(env_id) -> None:
    env = gym.make(env_id)
    env.reset(seed=3)
    for a in (1, 2, 2, 0, 3):
        env.step(a)
    clone = pickle.loads(pickle.dumps(env))
    actions = np.random.default_rng(1).integers(0, 5, 40)
    for a in actions:
        assert same(list(env.step(a)[:4]), list(clone.step(a)[:4]))


def test_seeds_matter_only_where_there_is_randomness() -> None:
    plain_a, plain_b = (
        rollout(gym.make("FactoredSkills/KeyDoor-v0", index=0), seed=s, steps=100) for s in (1, 2)
    )
    assert same(plain_a, plain_b)  # a fixed domain without noise is deterministic whatever the seed
    for env_id in ("FactoredSkills/KeyDoorNoisy-v0", "FactoredSkills/KeyDoorRandom-v0"):
        assert not same(
            rollout(gym.make(env_id), seed=1, steps=100), rollout(gym.make(env_id), seed=2, steps=100)
        )


def test_registered_variants_and_episode_caps() -> None:
    expected = {
        "FactoredSkills/KeyDoor-v0": (7, 500),
        "FactoredSkills/KeyDoorLocal3x3-v0": (7 + 9, 500),
        "FactoredSkills/KeyDoorLocal5x5-v0": (7 + 25, 500),
        "FactoredSkills/KeyDoorLocal7x7-v0": (7 + 49, 500),
        "FactoredSkills/KeyDoorRedundant-v0": (7 + 25 + 5, 1000),
        "FactoredSkills/KeyDoorNoisy-v0": (7 + 25 + 5, 1000),
        "FactoredSkills/KeyDoorRandom-v0": (7, 500),
    }
    assert set(expected) == set(IDS)
    for env_id, (size, cap) in expected.items():
        env = gym.make(env_id)
        # The registered ids have no cap of their own: TimeLimit (max_episode_steps) is the only one.
        assert env.observation_space.shape == (size,) and env.unwrapped.max_steps is None
        assert gym.spec(env_id).max_episode_steps == cap == env.spec.max_episode_steps
    assert gym.make("FactoredSkills/KeyDoorLocal5x5-v0", n_redundant=12).observation_space.shape == (
        7 + 25 + 12,
    )


def test_names_groups_and_ranges_of_each_variant() -> None:
    env = gym.make("FactoredSkills/KeyDoorLocal5x5-v0", n_redundant=3, n_noise=2, index=0)
    obs, info = env.reset(seed=0)
    names, groups = env.unwrapped.variable_names, env.unwrapped.variable_groups
    assert info["variable_names"] == names and info["variable_groups"] == groups
    layout = env.unwrapped.layout
    a, b = layout.colours
    assert names[:7] == (
        "x",
        "y",
        "direction",
        f"has{a.capitalize()}Key",
        f"{a}DoorOpen",
        f"has{b.capitalize()}Key",
        f"{b}DoorOpen",
    )
    assert names[7:32] == tuple(f"v{i}" for i in range(1, 26))
    assert names[32:] == ("wallDist1", "wallDist2", "wallDist3", "noise1", "noise2")
    assert [groups[n] for n in names] == ["agent"] * 3 + [a] * 2 + [b] * 2 + ["vision"] * 25 + [
        "redundant"
    ] * 3 + ["noise"] * 2
    assert obs.dtype == np.float64 and len(obs) == len(names)
    records = rollout(env, seed=0, steps=2000)
    observations = np.stack([r if isinstance(r, np.ndarray) else r[0] for r in records])
    assert all(env.observation_space.contains(o) for o in observations)
    assert observations[:, 2].min() == 0 and observations[:, 2].max() == 3
    assert observations[:, 7:32].max() <= MAX_CELL_CODE
    assert (observations[:, 32:35] == np.round(observations[:, 32:35])).all()
    # Wall distances are exact Manhattan distances to the chosen wall cells.
    for o in observations[:50]:
        assert [abs(o[0] - wx) + abs(o[1] - wy) for wx, wy in env.unwrapped.wall_cells] == list(o[32:35])
    # Noise changes every step; the deterministic part does not depend on it.
    assert (observations[1:, 35] != observations[:-1, 35]).mean() > 0.99
    plain = gym.make("FactoredSkills/KeyDoor-v0")
    assert plain.reset(seed=0)[0].dtype == np.int64


def test_local_view_observation_matches_the_view_table() -> None:
    env = gym.make("FactoredSkills/KeyDoorLocal3x3-v0")
    env.reset(seed=0)
    world = env.unwrapped.world
    table = local_view(world, 3).table
    for a in np.random.default_rng(0).integers(0, 5, 200):
        obs, *_ = env.step(a)
        assert (obs[7:] == table[env.unwrapped.state_index]).all()
        assert tuple(obs[:7]) == env.unwrapped.latent_state


def test_redundant_cells_are_fixed_per_domain() -> None:
    env = gym.make("FactoredSkills/KeyDoorRedundant-v0", index=0)
    env.reset(seed=0)
    cells = env.unwrapped.wall_cells
    env.reset(seed=1)
    assert env.unwrapped.wall_cells == cells and len(cells) == 5
    assert gym.make("FactoredSkills/KeyDoorRedundant-v0").unwrapped.wall_cells == cells
    assert gym.make("FactoredSkills/KeyDoorRedundant-v0", redundant_seed=1).unwrapped.wall_cells != cells
    drawing = gym.make("FactoredSkills/KeyDoorRedundant-v0")  # a domain per seed: its cells come back with it
    drawing.reset(seed=1)
    drawing.reset(seed=0)
    assert drawing.unwrapped.wall_cells == cells
    other = gym.make("FactoredSkills/KeyDoorRedundant-v0", index=1)
    assert set(other.unwrapped.wall_cells) <= other.unwrapped.layout.walls


def test_rewards_and_termination_on_the_shortest_path() -> None:
    env = gym.make("FactoredSkills/KeyDoor-v0", split="test", index=2)
    env.reset(seed=0)
    plan = env.unwrapped.world.shortest_plan()
    rewards, ends = [], []
    for a in plan:
        _, reward, terminated, truncated, info = env.step(a)
        rewards.append(reward)
        ends.append((terminated, truncated))
        assert info == {"success": terminated}
    assert rewards == [-1.0] * (len(plan) - 1) + [100.0]
    assert ends == [(False, False)] * (len(plan) - 1) + [(True, False)]
    assert env.unwrapped.layout == suite_layout(0, "test", 2)


def test_truncation_at_the_episode_cap() -> None:
    env = gym.make("FactoredSkills/KeyDoor-v0", max_steps=10)
    env.reset(seed=0)
    ends = [env.step(0)[2:4] for _ in range(10)]
    assert ends == [(False, False)] * 9 + [(False, True)]
    env.reset()
    assert env.step(0)[2:4] == (False, False)


def test_observations_do_not_share_memory() -> None:
    for env_id in ("FactoredSkills/KeyDoorLocal5x5-v0", "FactoredSkills/KeyDoorNoisy-v0"):
        env = gym.make(env_id)
        first, _ = env.reset(seed=0)
        kept = first.copy()
        second, *_ = env.step(0)
        third, *_ = env.step(1)  # back to the start state
        assert not np.shares_memory(first, third) and not np.shares_memory(second, third)
        first[:] = -5
        assert np.array_equal(env.reset(seed=0)[0], kept)


def test_reset_from_a_given_latent_state() -> None:
    env = gym.make("FactoredSkills/KeyDoor-v0")
    env.reset(seed=0)
    world: KeyDoorWorld = env.unwrapped.world
    state = world.states[len(world.states) // 2]
    obs, _ = env.reset(seed=0, options={"state": state})
    assert tuple(obs) == state and env.unwrapped.latent_state == state
    with pytest.raises(ValueError, match="is not reachable"):
        env.reset(options={"state": (0, 0, 0, 0, 0, 0, 0)})


def test_layout_from_an_object_or_a_json_file(tmp_path) -> None:
    layout = GridLayout.from_ascii("########\n#>aAbBG#\n########")
    env = gym.make("FactoredSkills/KeyDoor-v0", layout=layout)
    obs, _ = env.reset(seed=0)
    assert tuple(obs) == (1, 1, 0, 0, 0, 0, 0) and env.observation_space.shape == (7,)
    assert env.observation_space.high[:2].tolist() == [7, 2]
    assert env.unwrapped.world.shortest_plan() == [3, 2, 4, 2, 3, 2, 4, 2, 2]
    path = tmp_path / "domain.json"
    save_layout(suite_layout(0, "test", 0), path)
    assert gym.make("FactoredSkills/KeyDoor-v0", layout=str(path)).unwrapped.layout == suite_layout(
        0, "test", 0
    )


def test_resample_draws_a_new_domain_every_reset() -> None:
    env = gym.make("FactoredSkills/KeyDoorRandom-v0", view_size=3)
    assert env.unwrapped.variable_names is None
    env.reset(seed=0)
    layouts = {env.unwrapped.layout}
    colours = {env.unwrapped.layout.colours}
    for _ in range(15):
        _, info = env.reset()
        layouts.add(env.unwrapped.layout)
        colours.add(env.unwrapped.layout.colours)
        assert info["variable_names"][3] == f"has{env.unwrapped.layout.colours[0].capitalize()}Key"
    assert len(layouts) == 16 and len(colours) > 3
    again = gym.make("FactoredSkills/KeyDoorRandom-v0", view_size=3)
    again.reset(seed=0)
    env.reset(seed=0)
    assert again.unwrapped.layout == env.unwrapped.layout


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"view_size": 4}, "view_size must be None, 3, 5 or 7"),
        ({"max_steps": 0}, "max_steps must be a positive integer"),
        ({"n_noise": -1}, "n_noise must be a non-negative integer"),
        ({"n_redundant": 1.5}, "n_redundant must be a non-negative integer"),
        ({"render_mode": "ansi"}, "render_mode must be None or 'rgb_array'"),
        ({"split": "val"}, "unknown split 'val'"),
        ({"index": 20, "split": "test"}, "domain index 20 out of range"),
        ({"n_redundant": 500}, "only"),
        ({"n_redundant": 10**9}, "asked for but the layout has only 50 wall cells"),
        ({"n_noise": 10**9}, "n_noise must be at most 10000, got 1000000000"),
        (
            {"n_redundant": 10**9, "resample": True},
            r"n_redundant must be at most 100 \(the cells of a 10x10 grid\)",
        ),
    ],
)
@pytest.mark.filterwarnings("ignore:.*render_mode='ansi'")
def test_bad_arguments_raise_value_errors(kwargs, message) -> None:
    with pytest.raises(ValueError, match=message):
        gym.make("FactoredSkills/KeyDoor-v0", **kwargs)


def test_bad_layout_arguments() -> None:
    with pytest.raises(ValueError, match="either a layout or resample=True"):
        gym.make("FactoredSkills/KeyDoorRandom-v0", layout=suite_layout(0, "train", 0))
    with pytest.raises(TypeError, match="layout must be a GridLayout"):
        gym.make("FactoredSkills/KeyDoor-v0", layout=42)
    with pytest.raises(OSError):
        gym.make("FactoredSkills/KeyDoor-v0", layout="/nonexistent/domain.json")


def test_bad_actions_raise() -> None:
    env = gym.make("FactoredSkills/KeyDoor-v0").unwrapped
    env.reset(seed=0)
    state = env.latent_state
    for action in (5, -1, 2.7, 2.0, "2", True, np.bool_(False), None, [2], np.array([2]), np.float64(1)):
        with pytest.raises(ValueError, match="is not one of 0..4"):
            env.step(action)
    assert env.latent_state == state, "a refused action moved the agent"


def test_python_and_numpy_integer_actions_are_accepted() -> None:
    env = gym.make("FactoredSkills/KeyDoor-v0").unwrapped
    env.reset(seed=0)
    expected = env.step(2)[0]
    for action in (np.int64(2), np.uint8(2), np.array(2)):
        env.reset(seed=0)
        np.testing.assert_array_equal(env.step(action)[0], expected)


def test_render() -> None:
    env = gym.make("FactoredSkills/KeyDoorLocal5x5-v0", render_mode="rgb_array", tile_size=8)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (80, 80, 3) and frame.dtype == np.uint8
    env.step(1)
    assert not np.array_equal(env.render(), frame)  # the agent turned
    clone = pickle.loads(pickle.dumps(env))
    assert np.array_equal(clone.render(), env.render())
    quiet = gym.make("FactoredSkills/KeyDoor-v0")
    quiet.reset(seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert quiet.render() is None


def test_registration_is_idempotent() -> None:
    before = {env_id: gym.spec(env_id) for env_id in IDS}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        minigrid_like.register_envs()
    assert caught == [] and all(gym.spec(env_id) is before[env_id] for env_id in IDS)


def test_docstring_example_runs() -> None:
    result = doctest.testmod(minigrid_like.key_door_env)
    assert result.attempted > 0 and result.failed == 0


def test_stepping_a_resampling_env_before_reset_is_a_clear_error():
    env = minigrid_like.key_door_env.KeyDoorEnv(resample=True)
    with pytest.raises(RuntimeError, match=r"call reset\(\) before step\(\)"):
        env.step(0)
