"""Fixed-shape observations: one shape over all 30 layouts and every task; vector envs train on the train
split and evaluate on the test split."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import kitchen_sim  # noqa: F401  (registers the ids)
from kitchen_sim.dynamics import KitchenDynamics
from kitchen_sim.env import KitchenEnv
from kitchen_sim.slots import SLOT_CAPACITY, SLOT_FEATURES, SlotEncoder
from kitchen_sim.tasks import TASKS
from kitchen_sim.tasks.model import TaskModel
from scenes.kitchen_dataset import SPLITS, kitchen_task_split, load_kitchen_layout

WIDTH = len(SLOT_FEATURES)


def _column(kind: str, slot: int, feature: str) -> int:
    names = SlotEncoder.names()
    return names.index(f"{kind}[{slot}].{feature}")


def test_every_stored_layout_fits_the_same_table():
    names = SlotEncoder.names()
    assert len(names) == 3 + WIDTH * sum(SLOT_CAPACITY.values()) and len(set(names)) == len(names)
    low, high = SlotEncoder.bounds()
    assert low.shape == high.shape == (len(names),) and np.all(low <= high)
    for split, count in SPLITS.items():
        for i in range(count):
            dyn = KitchenDynamics.from_layout(load_kitchen_layout(f"{split}/{i}"))
            try:
                model = TaskModel(TASKS["PanToStove"], dyn)
                encoder = SlotEncoder(model.variable_names, {o.name: o.type for o in dyn.world.objects})
                obs = encoder.encode(model.observation(dyn.initial_state()))
                assert obs.shape == (len(names),) and np.all((low <= obs) & (obs <= high))
                assert encoder.presence().sum() == len(dyn.names)
            finally:
                dyn.close()


def test_slots_copy_the_named_vector_and_empty_slots_are_zero():
    env = KitchenEnv(layout="train/0")  # two Apples, no Egg
    try:
        obs, _ = env.reset(seed=2)
        named = dict(zip(env.variable_names, env.named_observation(), strict=True))
        assert obs[_column("Apple", 1, "present")] == 1 and obs[_column("Egg", 0, "present")] == 0
        for feature in ("visible", "distance", "bearing", "isPickedUp", "parentReceptacle"):
            assert obs[_column("Apple", 1, feature)] == named[f"Apple_2.{feature}"]
            assert obs[_column("Pan", 0, feature)] == named[f"Pan.{feature}"]
        assert obs[_column("CounterTop", 0, "receptacle")] == 1 == named["CounterTop_1.receptacle"]
        egg = _column("Egg", 0, "present")
        assert not obs[egg : egg + 3 * WIDTH].any()
        assert obs[_column("Sink", 0, "present")] == 0  # scenery in the pan task
        assert tuple(obs[:3]) == (env.state.x, env.state.y, env.state.rotation)
    finally:
        env.close()


def test_too_many_objects_of_a_type_is_a_clear_error():
    with pytest.raises(ValueError, match="4 objects of type Bowl: the fixed observation holds 3"):
        SlotEncoder(("agent.x", "agent.y", "agent.rotation"), {f"Bowl_{k}": "Bowl" for k in range(1, 5)})


@pytest.mark.parametrize("task", list(TASKS))
def test_vector_envs_train_on_train_layouts_and_evaluate_on_test_layouts(task):
    split = kitchen_task_split(task)
    env_id = TASKS[task].gym_id

    def vector(name: str, indices: list[int]) -> gym.vector.SyncVectorEnv:
        return gym.vector.SyncVectorEnv([lambda i=i: gym.make(env_id, split=name, index=i) for i in indices])

    train = vector("train", split["train"][:3])
    test = vector("test", split["test"][:2])
    rng = np.random.default_rng(0)
    try:
        assert train.single_observation_space == test.single_observation_space
        obs, _ = train.reset(seed=0)
        assert obs.shape == (len(split["train"][:3]), len(SlotEncoder.names()))
        for _ in range(5):
            obs, rewards, _, _, infos = train.step(
                rng.integers(train.single_action_space.n, size=train.num_envs)
            )
            assert np.all(rewards == -1.0) and not infos["success"].any()
        obs, _ = test.reset(seed=1)
        obs, *_ = test.step(np.zeros(test.num_envs, dtype=np.int64))
        assert obs in test.observation_space
    finally:
        train.close()
        test.close()


def test_make_vec_builds_a_batch_of_one_kitchen():
    envs = gym.make_vec(
        "FactoredSkills/KitchenPanToStove-v0", num_envs=2, vectorization_mode="sync", split="test", index=3
    )
    try:
        obs, _ = envs.reset(seed=[0, 1])
        assert obs.shape == (2, len(SlotEncoder.names())) and not np.array_equal(obs[0], obs[1])
    finally:
        envs.close()
