"""Property tests of the grid env: over drawn domains, seeds and action sequences the agent never stands
where the rules forbid, and rewards follow the grid suite's rule (+100 on entering the goal, which ends
the episode, -1 for every other step; truncation only at the step cap).

Domains come from every registered id (suite layouts, and ``KeyDoorRandom-v0``'s fresh layout per reset)
and from :class:`KeyDoorEnv` on layouts sampled at other sizes with random observation variants.
"""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
from hypothesis import event, given, settings
from hypothesis import strategies as st

import minigrid_like
from minigrid_like.key_door_env import KeyDoorEnv
from scenes.grid_layout import GridLayout
from scenes.grid_rules import GOAL_REWARD, N_ACTIONS, STEP_REWARD
from scenes.grid_sampler import ThreeRoomSampler

PROPERTY = settings(max_examples=50, deadline=None, derandomize=True)

registered = st.builds(
    lambda env_id, split, index: (
        env_id,
        {} if env_id.endswith("Random-v0") else {"split": split, "index": index},
    ),
    st.sampled_from(sorted(minigrid_like.ENV_IDS)),
    st.sampled_from(["train", "test"]),
    st.integers(0, 19),
)
sampled = st.builds(
    lambda size, seed, variant: (size, seed, variant),
    st.sampled_from([(7, 4), (8, 3), (9, 6), (10, 10), (12, 8)]),
    st.integers(0, 2**32 - 1),
    st.fixed_dictionaries(
        {
            "view_size": st.sampled_from([None, 3, 5, 7]),
            "n_redundant": st.integers(0, 3),
            "n_noise": st.integers(0, 2),
            "max_steps": st.integers(1, 60) | st.just(500),
        }
    ),
)


def make(source) -> gym.Env:
    if len(source) == 2:
        env_id, kwargs = source
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # gymnasium's passive checker notes on observation dtypes
            return gym.make(env_id, **kwargs)
    (width, height), seed, variant = source
    layout = ThreeRoomSampler(width=width, height=height).sample(np.random.default_rng(seed))
    return KeyDoorEnv(layout, **variant)


def assert_allowed_cell(layout: GridLayout, state: tuple[int, ...]) -> None:
    """The agent is inside the grid, not in a wall, not in a locked door, not on a key still lying there."""
    x, y, direction, has_a, open_a, has_b, open_b = state
    cell = (x, y)
    assert 0 <= x < layout.width and 0 <= y < layout.height and direction in range(4)
    assert cell not in layout.walls, f"agent in a wall at {cell}"
    (a, b) = layout.pairs
    assert cell != a.door or open_a, f"agent in locked door {a.colour}"
    assert cell != b.door or open_b, f"agent in locked door {b.colour}"
    assert cell != a.key or has_a, f"agent on the {a.colour} key"
    assert cell != b.key or has_b, f"agent on the {b.colour} key"


class Episode:
    """Steps an env and checks every transition; resets (with the next seed) when an episode ends."""

    def __init__(self, env: gym.Env, seed: int) -> None:
        self.env, self.seed = env, seed
        self.base = env.unwrapped
        self.ended: str | None = None  # how the last step ended its episode: "goal", "cap" or None
        self.reset()

    def reset(self) -> None:
        obs, _ = self.env.reset(seed=self.seed)
        self.seed += 1
        self.steps = 0
        self.check(obs)

    def check(self, obs: np.ndarray) -> None:
        state = self.base.latent_state
        assert_allowed_cell(self.base.layout, state)
        assert tuple(int(v) for v in obs[:7]) == state  # the global named state leads the observation
        assert self.env.observation_space.contains(obs)

    def step(self, action: int) -> None:
        obs, reward, terminated, truncated, _ = self.env.step(action)
        self.steps += 1
        self.check(obs)
        assert reward in (STEP_REWARD, GOAL_REWARD)
        at_goal = self.base.latent_state[:2] == self.base.layout.goal
        assert terminated == (reward == GOAL_REWARD) == at_goal
        cap = self.base.max_steps if self.base.max_steps is not None else self.env.spec.max_episode_steps
        assert truncated == (self.steps >= cap and not terminated)
        self.ended = "goal" if terminated else "cap" if truncated else None
        if self.ended:
            self.reset()

    def finish(self) -> None:
        """Walk the optimal plan from the current state: -1 per step, then +100 on entering the goal
        (unless the step cap ends the episode first)."""
        plan = self.base.world.shortest_plan(self.base.latent_state)
        for k, action in enumerate(plan):  # noqa: B007 - k is read after the loop
            self.step(action)
            if self.ended:
                break
        assert self.ended == "goal" and k == len(plan) - 1 or self.ended == "cap"
        event(f"optimal plan ended at the {self.ended}")


@PROPERTY
@given(registered | sampled, st.integers(0, 2**16), st.lists(st.integers(0, N_ACTIONS - 1), max_size=150))
def test_the_agent_stays_on_allowed_cells_and_rewards_are_minus_one_or_goal(source, seed, actions):
    """Whatever the domain, seed and actions, the agent is never in a wall, a locked door or on a lying
    key, every reward is -1 except +100 exactly on entering the goal, and episodes end only there or at
    the step cap."""
    event("registered id" if len(source) == 2 else "sampled layout")
    env = make(source)
    try:
        episode = Episode(env, seed)
        for action in actions:
            episode.step(action)
        episode.finish()
    finally:
        env.close()
