"""GridDomain: the factoring protocol on the grid, consistent with the gymnasium env."""

from __future__ import annotations

import numpy as np
import pytest

from factoring.domain import Domain
from factoring.smdp import SMDPConfig, smdp_q_learning
from minigrid_like.domain import GridDomain
from minigrid_like.key_door_env import KeyDoorEnv
from scenes.grid_sampler import suite_layout


@pytest.mark.parametrize("view_size,n_redundant", [(None, 0), (5, 0), (3, 4)])
def test_observations_match_the_gymnasium_env(view_size, n_redundant):
    layout = suite_layout(0, "train", 2)
    domain = GridDomain(
        layout, view_size=view_size, n_redundant=n_redundant, redundant_rng=np.random.default_rng(5)
    )
    assert isinstance(domain, Domain)
    env = KeyDoorEnv(layout=layout, view_size=view_size, n_redundant=n_redundant, redundant_seed=5)
    obs, info = env.reset(seed=0)
    assert tuple(info["variable_names"]) == domain.variable_names
    assert dict(info["variable_groups"]) == dict(domain.variable_groups)
    table = domain.observation_table()
    rng = np.random.default_rng(1)
    for _ in range(200):
        np.testing.assert_array_equal(obs, table[env.unwrapped.state_index])
        obs, _, terminated, truncated, _ = env.step(int(rng.integers(5)))
        if terminated or truncated:
            obs, _ = env.reset()
    np.testing.assert_array_equal(domain.transition_table().next_state, env.unwrapped.world.next_index)


def test_noisy_domain_has_no_table_and_options_over_noise_free_variables():
    domain = GridDomain(suite_layout(0, "train", 1), view_size=5, n_noise=3)
    assert domain.observation_table() is None
    assert domain.variable_names[-3:] == ("noise1", "noise2", "noise3")
    assert domain.variable_groups["noise2"] == "noise"
    a = domain.observe(0, np.random.default_rng(0))
    b = domain.observe(0, np.random.default_rng(1))
    np.testing.assert_array_equal(a[:-3], b[:-3])
    assert not np.array_equal(a[-3:], b[-3:])
    assert all("noise1" not in o.variables for o in domain.options())


def test_optimal_options_speed_up_learning_over_primitives():
    domain = GridDomain(suite_layout(0, "train", 4))
    config = SMDPConfig(n_episodes=150)
    none = smdp_q_learning(domain, [], np.random.default_rng(0), config)
    with_options = smdp_q_learning(domain, domain.options(), np.random.default_rng(0), config)
    assert with_options.episode_rewards.sum() > none.episode_rewards.sum()
    assert with_options.episode_rewards[-20:].mean() > 0  # reaches the goal quickly by the end
    assert len(with_options.trajectories) > 0 and len(none.trajectories) == 0


def test_egocentric_state_and_its_portable_frame():
    plain = GridDomain(suite_layout(0, "train", 0), view_size=5)
    domain = GridDomain(suite_layout(0, "train", 0), view_size=5, egocentric=True)
    a, b = domain.colours
    assert domain.variable_names[: len(plain.variable_names)] == plain.variable_names
    assert domain.variable_names[len(plain.variable_names) :] == (
        f"{a}KeyCell",
        f"{a}DoorCell",
        f"{b}KeyCell",
        f"{b}DoorCell",
    )
    frame = domain.portable_frame()
    assert "x" not in frame.portable and "v1" not in frame.portable and f"{b}KeyCell" in frame.portable
    assert frame.egocentric[f"{b}DoorCell"] == f"{b}DoorOpen"
    assert frame.roles[f"get{b.capitalize()}Key"] == "getKeyB" and frame.roles[f"{a}DoorCell"] == "doorACell"
    with pytest.raises(ValueError, match="view_size"):
        GridDomain(suite_layout(0, "train", 0), egocentric=True)
