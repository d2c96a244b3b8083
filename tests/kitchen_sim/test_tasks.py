"""The task family: registry and gym ids, hosting splits, each task's options, and the new receptacles."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import kitchen_sim
from kitchen_sim.dynamics import KitchenDynamics
from kitchen_sim.env import KitchenEnv
from kitchen_sim.options import subgoal_outcomes
from kitchen_sim.planning import shortest_plan
from kitchen_sim.state import Action
from kitchen_sim.tasks import TASKS, get_task
from kitchen_sim.tasks.hosting import hosting_problem
from kitchen_sim.tasks.model import TaskModel
from scenes.kitchen_dataset import SPLITS, kitchen_task_split, kitchen_task_splits, load_kitchen_layout
from tests.kitchen_sim.conftest import stored_domain


def test_registry_and_gym_ids():
    assert list(TASKS) == ["PanToStove", "MugToSink", "BreadToToaster", "AppleInFridge"]
    assert len(TASKS) >= 4 and any(Action.OpenObject in t.actions for t in TASKS.values())
    for name, task in TASKS.items():
        assert get_task(name) is task and get_task(task) is task
        spec = gym.spec(task.gym_id)
        assert spec.max_episode_steps == task.max_episode_steps == 500 and spec.kwargs["task"] == name
        assert kitchen_sim.TASK_IDS[task.gym_id] == name
    with pytest.raises(ValueError, match="unknown kitchen task 'Soup'.*PanToStove"):
        get_task("Soup")


@pytest.mark.parametrize("name", [n for n in TASKS if n != "PanToStove"])  # PanToStove: test_env.py
def test_every_task_env_passes_check_env(name):
    made = gym.make(TASKS[name].gym_id, split="test", render_mode="rgb_array", frame_size=32)
    try:
        check_env(made.unwrapped, skip_render_check=False)
    finally:
        made.close()


def test_stored_splits_say_which_layouts_host_each_task():
    splits = kitchen_task_splits()
    assert set(splits) == set(TASKS)
    assert kitchen_task_split("PanToStove") == {split: list(range(n)) for split, n in SPLITS.items()}
    for name, entry in splits.items():
        task = get_task(name)
        hosted = {f"{split}/{i}" for split in SPLITS for i in entry[split]}
        assert entry["train"] and entry["test"], f"{name} needs train and test layouts"
        for split, count in SPLITS.items():
            for i in range(count):
                ref = f"{split}/{i}"
                assert (ref in hosted) != (ref in entry["excluded"])
                missing = task.missing(load_kitchen_layout(ref))
                if missing is not None:  # a missing type is checked without PyBullet
                    assert entry["excluded"][ref] == missing
    with pytest.raises(ValueError, match="no stored split for kitchen task"):
        kitchen_task_split("Soup")


@pytest.mark.parametrize("name", [n for n in TASKS if n != "PanToStove"])
def test_planning_agrees_with_the_stored_split(name):
    entry = kitchen_task_splits()[name]
    for split in SPLITS:  # the first hosted layout of each split, re-planned
        assert hosting_problem(name, load_kitchen_layout(f"{split}/{entry[split][0]}")) is None


@pytest.mark.parametrize("name", list(TASKS))
def test_each_tasks_options_reach_their_subgoals(name):
    ref = f"train/{kitchen_task_split(name)['train'][0]}"
    domain = stored_domain(ref, name)
    task = get_task(name)
    assert [o.name for o in domain.options()] == [s.name for s in task.skills()]
    report = subgoal_outcomes(domain.tables, domain.options())
    for skill in task.skills():
        outcome = report[skill.name]
        assert outcome["available"] == domain.tables.skills[skill.name][0].sum() > 0
        assert outcome["subgoal"] == outcome["available"], f"{skill.name} on {ref}: {outcome}"
    assert domain.tables.success.sum() > 0 and not domain.tables.success[domain.tables.start_indices].any()


def test_only_the_current_stages_object_moves():
    domain = stored_domain("train/0", "MugToSink")  # train/0 has a Mug, two Apples, a Pan, ...
    layout_placements = domain.states[0].placements
    for i, state in enumerate(domain.states):
        moved = [k for k, p in enumerate(state.placements) if k != state.held and p != layout_placements[k]]
        assert moved == [] or domain.tables.success[i]  # only the finishing put moves an object
    holding = np.array([s.held >= 0 for s in domain.states])
    mug_held = domain.observation_table()[:, domain.variable_names.index("Mug.isPickedUp")] == 1
    assert holding.any() and np.array_equal(holding, mug_held)  # whatever is held is the mug


def test_apple_in_fridge_needs_the_door_open():
    model = TaskModel.from_layout(get_task("AppleInFridge"), load_kitchen_layout("train/0"))
    try:
        dyn = model.dynamics
        fridge = dyn.world.index("Fridge")
        assert dyn.openables == ("Fridge",) and "Fridge.isOpen" in model.variable_names
        assert model.actions[5:] == (Action.OpenObject, Action.CloseObject)
        plan = shortest_plan(model)
        assert plan.index(Action.OpenObject) < plan.index(Action.PutObject)
        state = model.initial_state()
        for action in plan[:-1]:  # just before the put: holding an apple, the fridge open, in view
            state, _, _ = model.step(state, model.actions.index(action))
        assert state.opened == (1,) and dyn.observe(state).visible[fridge]
        closed = dyn.transition(state, Action.CloseObject)
        assert closed.opened == (0,)
        put = dyn.transition(closed, Action.PutObject)  # a closed fridge takes nothing (a counter may)
        assert put == closed or dyn.receptacles[put.placements[closed.held][0]] != "Fridge"
        assert model.step(closed, model.actions.index(Action.PutObject))[0] == closed
        done, reward, terminated = model.step(state, model.actions.index(Action.PutObject))
        assert terminated and reward == 100.0 and model.success(done)
        dyn.configure(done)
        assert dyn.world.resting_on(dyn.pickupables[state.held]) == "Fridge"
        apple = dyn.world.index(dyn.pickupables[state.held])
        assert dyn.observe(done).visible[apple]  # on the shelf, seen through the open door ...
        shut = done._replace(opened=(0,))
        assert not dyn.observe(shut).visible[apple]  # ... and hidden behind the closed door
    finally:
        model.close()


@pytest.mark.parametrize(("name", "receptacle"), [("MugToSink", "Sink"), ("BreadToToaster", "Toaster")])
def test_appliance_receptacles_hold_what_is_put_there(name, receptacle):
    ref = f"train/{kitchen_task_split(name)['train'][0]}"
    model = TaskModel.from_layout(get_task(name), load_kitchen_layout(ref))
    try:
        state = model.initial_state()
        plan = shortest_plan(model)
        for action in plan:
            state, _, _ = model.step(state, model.actions.index(action))
        assert model.success(state)
        dyn = model.dynamics
        moved = next(k for k, p in enumerate(state.placements) if p != model.initial_state().placements[k])
        dyn.configure(state)
        assert dyn.world.resting_on(dyn.pickupables[moved]) == receptacle
        assert dyn.receptacles[state.placements[moved][0]] == receptacle
    finally:
        model.close()


def test_pan_task_world_is_unchanged_by_the_family():
    """The pan task builds no extra receptacle: Sink, Toaster and a solid Fridge are scenery there."""
    dyn = KitchenDynamics.from_layout(load_kitchen_layout("train/1"))
    try:
        assert all(n.startswith(("CounterTop", "StoveBurner")) for n in dyn.receptacles)
        assert dyn.openables == () and "Sink.visible" not in dyn.variable_names
    finally:
        dyn.close()


def test_layouts_that_cannot_host_a_task_are_refused():
    with pytest.raises(ValueError, match="does not host BreadToToaster"):
        KitchenEnv(task="BreadToToaster", split="train", index=0)
    with pytest.raises(ValueError, match="cannot host BreadToToaster: no Toaster"):
        KitchenEnv(task="BreadToToaster", layout="train/0")
    env = KitchenEnv(task="BreadToToaster", split="test")  # index None: the first hosting layout
    try:
        assert env.layout.name == f"test/{kitchen_task_split('BreadToToaster')['test'][0]:02d}"
    finally:
        env.close()
