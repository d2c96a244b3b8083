"""The conventions both suites share (``docs/conventions.md``), one test per row, on every registered id.

The ids are read from gymnasium's registry (everything the two packages register), so a new id is
checked without being listed here. Kitchen ids build a PyBullet world each (a few seconds).
"""

from __future__ import annotations

import re
import warnings

import gymnasium as gym
import numpy as np
import pytest

import kitchen_sim
import minigrid_like

# Minigrid's DIR_TO_VEC: the step of each direction in the shared frame (x east, y south).
DIR_TO_VEC = ((1, 0), (0, 1), (-1, 0), (0, -1))
CURRENT = sorted(
    i
    for i, spec in gym.registry.items()
    if str(spec.entry_point).startswith(("minigrid_like", "kitchen_sim"))
)
DEPRECATED = sorted(kitchen_sim.DEPRECATED_IDS)
ALL_IDS = sorted(
    i
    for i, spec in gym.registry.items()
    if i in DEPRECATED or str(spec.entry_point).startswith(("minigrid_like", "kitchen_sim"))
)
LAYOUT_NAME = re.compile(r"(train|fit|validation|test)/\d+")


def make(env_id: str, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        return gym.make(env_id, **kwargs)


def test_the_registry_holds_both_suites() -> None:
    assert set(minigrid_like.ENV_IDS) | set(minigrid_like.MINIGRID_IDS) | set(kitchen_sim.TASK_IDS) == set(
        CURRENT
    )
    # Counted from the suites' own tables, so that a task or grid variant added later is expected here too.
    from kitchen_sim.tasks import TASKS

    assert set(kitchen_sim.TASK_IDS.values()) == set(TASKS) and len(kitchen_sim.TASK_IDS) == len(TASKS)
    assert set(minigrid_like.MINIGRID_IDS.values()) == set(minigrid_like.ENV_IDS)
    assert set(ALL_IDS) == set(CURRENT) | set(DEPRECATED) and len(DEPRECATED) == len(TASKS)


@pytest.fixture(scope="module", params=ALL_IDS)
def env(request):
    made = make(request.param)
    yield made
    made.close()


def test_success_is_a_bool_on_every_step(env) -> None:
    _, info = env.reset(seed=0)
    assert type(info["success"]) is bool and not info["success"]
    rng = np.random.default_rng(0)
    for action in rng.integers(0, env.action_space.n, 30):
        *_, terminated, _, info = env.step(int(action))
        assert type(info["success"]) is bool and info["success"] == terminated


def test_action_meanings_name_every_action(env) -> None:
    meanings = env.unwrapped.get_action_meanings()
    assert len(meanings) == env.action_space.n and all(isinstance(m, str) and m for m in meanings)
    left, right, forward = (m.lower().replace(" ", "") for m in meanings[:3])
    assert "left" in left and "right" in right and ("forward" in forward or "ahead" in forward)


def test_left_right_forward_indices_and_the_shared_heading(env) -> None:
    """0 turns left (direction - 1), 1 right (direction + 1), 2 steps along DIR_TO_VEC[direction]."""
    env.reset(seed=0)
    moved = 0
    for _ in range(8):  # every direction, forward in each
        x, y, d = env.unwrapped.agent_pose
        env.step(0)
        assert env.unwrapped.agent_pose == (x, y, (d - 1) % 4)
        env.step(1)
        assert env.unwrapped.agent_pose == (x, y, d)
        env.step(2)
        nx, ny, nd = env.unwrapped.agent_pose
        assert nd == d and (nx, ny) in ((x, y), (x + DIR_TO_VEC[d][0], y + DIR_TO_VEC[d][1]))
        moved += (nx, ny) != (x, y)
        env.step(1)
        assert env.unwrapped.agent_pose[2] == (d + 1) % 4
    assert moved > 0


def test_one_id_style_and_deprecated_aliases_still_work() -> None:
    for env_id in CURRENT:
        assert re.fullmatch(r"FactoredSkills/[A-Z][A-Za-z0-9]+-v\d+", env_id), env_id
    for old, new in kitchen_sim.DEPRECATED_IDS.items():
        assert re.fullmatch(r"KitchenSim-[A-Za-z]+-v\d+", old) and new in CURRENT
        with pytest.warns(DeprecationWarning, match=re.escape(new)):
            made = gym.make(old)
        try:
            assert made.unwrapped.task == make(new).unwrapped.task
            assert made.spec.max_episode_steps == gym.spec(new).max_episode_steps
        finally:
            made.close()


def test_one_layout_name_form(env) -> None:
    env.reset(seed=0)
    name = env.unwrapped.layout_name
    if "Random" in env.spec.id:  # a freshly sampled layout has no stored name
        assert name is None
        return
    assert LAYOUT_NAME.fullmatch(name) and not re.search(r"/0\d", name), name  # no zero padding
    split, index = name.split("/")
    named = make(env.spec.id, layout=f"{split}/{int(index):02d}")  # a padded name is the same layout
    try:
        named.reset(seed=0)
        assert named.unwrapped.layout_name == name
        assert named.unwrapped.layout == env.unwrapped.layout
    finally:
        named.close()


def test_max_episode_steps_is_the_only_cap(env) -> None:
    """``gymnasium.make(id, max_episode_steps=N)`` truncates at exactly N (N above every registered cap)."""
    n = 2000
    capped = make(env.spec.id, max_episode_steps=n)
    try:
        capped.reset(seed=0)
        for step in range(1, n + 1):
            *_, terminated, truncated, _ = capped.step(0)  # turning in place never ends an episode
            assert not terminated
            assert truncated == (step == n), step
    finally:
        capped.close()


def test_a_layout_of_the_split_per_reset(env) -> None:
    """Different seeds, different stored layouts (the same seed, the same one); ``make_vec`` differs too."""
    if "Random" in env.spec.id:
        pytest.skip(
            "samples a fresh, unnamed layout at every reset (tests/minigrid_like/test_layouts_per_seed.py)"
        )
    names = []
    for seed in range(4):
        env.reset(seed=seed)
        names.append(env.unwrapped.layout_name)
    assert len(set(names)) == 4 and all(LAYOUT_NAME.fullmatch(name) for name in names), names
    env.reset(seed=2)
    assert env.unwrapped.layout_name == names[2]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        vec = gym.make_vec(env.spec.id, 4)
    try:
        vec.reset(seed=0)
        assert len({sub.unwrapped.layout_name for sub in vec.envs}) == 4
    finally:
        vec.close()
