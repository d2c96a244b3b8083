"""The discrete kitchen: action semantics, metadata invariants, caching, determinism."""

from __future__ import annotations

import numpy as np
import pytest

from kitchen_sim.dynamics import KitchenDynamics
from kitchen_sim.geometry import DISTANCE_STEP
from kitchen_sim.planning import plan_pan_to_stove
from kitchen_sim.state import EMPTY_HAND, HELD, Action, KitchenState
from scenes.kitchen_dataset import load_kitchen_layout
from scenes.kitchen_layout import DIRECTIONS
from tests.kitchen_sim.conftest import north_counter_kitchen


def _objects(metadata):
    return {o["name"]: o for o in metadata["objects"]}


def _run(dyn, state, actions):
    for action in actions:
        state = dyn.transition(state, action)
    return state


def _holding_pan(dyn):
    plan = plan_pan_to_stove(dyn)
    state = dyn.initial_state()
    for action in plan:
        state = dyn.transition(state, action)
        if state.held == dyn.pickupables.index("Pan"):
            return state
    raise AssertionError("the plan never picks up the pan")


def test_variables_and_groups(dynamics):
    names = dynamics.variable_names
    assert names[:3] == ("agent.x", "agent.y", "agent.rotation")
    assert len(set(names)) == len(names)
    assert {"Pan.visible", "Pan.distance", "Pan.isPickedUp", "Pan.parentReceptacle"} <= set(names)
    assert {"CounterTop_1.receptacle", "StoveBurner_1.visible"} <= set(names)
    assert dynamics.variable_groups["agent.rotation"] == "agent"
    assert dynamics.variable_groups["Pan.isPickedUp"] == "Pan"
    assert set(dynamics.variable_groups) == set(names)
    assert "Fridge.isPickedUp" not in names and "Pan.receptacle" not in names
    vector = dynamics.state_vector(dynamics.initial_state())
    assert vector.shape == (len(names),) and vector.dtype == np.float32
    assert np.all(vector >= dynamics.vector_low) and np.all(vector <= dynamics.vector_high)


def test_state_vector_matches_metadata_and_distances_are_rounded(dynamics):
    rng = np.random.default_rng(3)
    state = dynamics.initial_state()
    index = {n: i for i, n in enumerate(dynamics.variable_names)}
    for _ in range(60):
        state = dynamics.transition(state, int(rng.integers(5)))
        vector = dynamics.state_vector(state)
        for obj in dynamics.metadata(state)["objects"]:
            name = obj["name"]
            assert vector[index[f"{name}.visible"]] == obj["visible"]
            assert vector[index[f"{name}.distance"]] == obj["distance"]
            assert obj["distance"] % DISTANCE_STEP == 0
            if obj["pickupable"]:
                assert vector[index[f"{name}.isPickedUp"]] == obj["isPickedUp"]
        assert tuple(vector[:3]) == (state.x, state.y, state.rotation)


def test_observations_do_not_share_memory(dynamics):
    state = dynamics.initial_state()
    first = dynamics.state_vector(state)
    first[:] = -7
    assert not np.array_equal(dynamics.state_vector(state), first)
    meta = dynamics.metadata(state)
    meta["objects"][0]["visible"] = "spoiled"
    assert dynamics.metadata(state)["objects"][0]["visible"] != "spoiled"


def test_rotations_and_moves(dynamics):
    s = dynamics.initial_state()
    assert dynamics.transition(s, Action.RotateRight).rotation == (s.rotation + 1) % 4
    assert dynamics.transition(s, Action.RotateLeft).rotation == (s.rotation + 3) % 4
    assert _run(dynamics, s, [Action.RotateRight] * 4) == s


def test_blocked_move_ahead_changes_nothing(dynamics):
    layout = dynamics.layout
    blocked = [
        st
        for st in dynamics.start_states()
        if not layout.is_free((st.x + DIRECTIONS[st.rotation][0], st.y + DIRECTIONS[st.rotation][1]))
    ]
    assert blocked  # facing a wall, a counter or an appliance
    for state in blocked[:40]:
        assert dynamics.transition(state, Action.MoveAhead) == state
        assert dynamics.metadata(dynamics.transition(state, Action.MoveAhead)) == dynamics.metadata(state)


def test_held_object_is_picked_up_and_moves_with_the_agent(dynamics):
    state = _holding_pan(dynamics)
    pan = _objects(dynamics.metadata(state))["Pan"]
    assert pan["isPickedUp"] and pan["visible"] and pan["parentReceptacles"] is None
    assert dynamics.metadata(state)["inventoryObjects"][0]["objectType"] == "Pan"
    # Walk wherever the floor allows; the pan keeps its place in front of the camera.
    moved = 0
    for rotation in range(4):
        turned = state._replace(rotation=rotation)
        ahead = dynamics.transition(turned, Action.MoveAhead)
        if ahead == turned:
            continue
        moved += 1
        before = _objects(dynamics.metadata(turned))["Pan"]["position"]
        after = _objects(dynamics.metadata(ahead))["Pan"]["position"]
        dx, dy = DIRECTIONS[rotation]
        assert after["x"] - before["x"] == pytest.approx(0.25 * dx)
        assert after["y"] - before["y"] == pytest.approx(0.25 * dy)
        assert after["z"] == before["z"]
        assert _objects(dynamics.metadata(ahead))["Pan"]["isPickedUp"]
    assert moved
    assert dynamics.transition(state, Action.PickupObject) == state  # hands are full


def test_put_object_without_a_receptacle_in_view_changes_nothing(dynamics):
    holding = _holding_pan(dynamics)
    receptacles = [dynamics.world.index(n) for n in dynamics.receptacles]
    blind = []
    for start in dynamics.start_states():
        state = holding._replace(x=start.x, y=start.y, rotation=start.rotation)
        if not dynamics.observe(state).visible[receptacles].any():
            blind.append(state)
    assert blind
    for state in blind[:20]:
        assert dynamics.transition(state, Action.PutObject) == state


def test_pickup_with_nothing_in_view_changes_nothing(dynamics):
    pick = [dynamics.world.index(n) for n in dynamics.pickupables]
    blind = [s for s in dynamics.start_states() if not dynamics.observe(s).visible[pick].any()]
    assert blind
    for state in blind[:20]:
        assert dynamics.transition(state, Action.PickupObject) == state


def test_pickup_takes_the_closest_visible_object_and_put_settles_on_a_receptacle(dynamics):
    rng = np.random.default_rng(0)
    picked = put = 0
    state = dynamics.initial_state()
    for _ in range(3000):
        action = int(rng.integers(5))
        nxt = dynamics.transition(state, action)
        if action == Action.PickupObject and nxt != state:
            obs = dynamics.observe(state)
            candidates = [
                (obs.distance[dynamics.world.index(n)], n)
                for n in dynamics.pickupables
                if obs.visible[dynamics.world.index(n)]
            ]
            assert dynamics.pickupables[nxt.held] == min(candidates)[1]
            picked += 1
        if action == Action.PutObject and nxt != state:
            name = dynamics.pickupables[state.held]
            rec, _ = nxt.placements[state.held]
            assert nxt.held == EMPTY_HAND
            assert dynamics.observe(state).visible[dynamics.world.index(dynamics.receptacles[rec])]
            dynamics.configure(nxt)
            assert dynamics.world.resting_on(name) == dynamics.receptacles[rec]  # physics agrees
            put += 1
        state = nxt
    assert picked > 5 and put > 5


def test_cached_and_uncached_metadata_are_identical_over_many_episodes():
    layout = load_kitchen_layout("test/3")
    cached = KitchenDynamics.from_layout(layout, cache=True)
    uncached = KitchenDynamics.from_layout(layout, cache=False)
    try:
        rng = np.random.default_rng(11)
        starts = cached.start_states()
        steps = 0
        for _ in range(25):
            state = starts[int(rng.integers(len(starts)))]
            for _ in range(120):
                action = int(rng.integers(5))
                a, b = cached.transition(state, action), uncached.transition(state, action)
                assert a == b
                assert np.array_equal(cached.state_vector(a), uncached.state_vector(a))
                assert cached.metadata(a) == uncached.metadata(a)
                state = a
                steps += 1
        assert steps == 3000 and len(cached._observations) > 100
    finally:
        cached.close()
        uncached.close()


def test_transitions_need_no_history(dynamics):
    # Ask about states in a scrambled order: the answers are those of a fresh kitchen.
    rng = np.random.default_rng(5)
    states = [dynamics.initial_state()]
    for _ in range(300):
        states.append(dynamics.transition(states[-1], int(rng.integers(5))))
    queries = [
        (states[i], int(a))
        for i, a in zip(rng.permutation(len(states))[:80], rng.integers(5, size=80), strict=True)
    ]
    fresh = KitchenDynamics.from_layout(dynamics.layout, cache=False)
    try:
        for state, action in queries:
            assert fresh.transition(state, action) == dynamics.transition(state, action)
            assert fresh.metadata(state) == dynamics.metadata(state)
    finally:
        fresh.close()


def test_check_state(dynamics):
    good = dynamics.initial_state()
    dynamics.check_state(good)
    with pytest.raises(ValueError, match="not reachable free floor"):
        dynamics.check_state(good._replace(x=0, y=15))
    with pytest.raises(ValueError, match="rotation must be 0..3"):
        dynamics.check_state(good._replace(rotation=4))
    with pytest.raises(ValueError, match="placement \\(-1, -1\\)"):
        dynamics.check_state(good._replace(held=0))
    two = list(good.placements)
    two[1] = two[0]
    with pytest.raises(ValueError, match="two objects on slot"):
        dynamics.check_state(good._replace(placements=tuple(two)))
    with pytest.raises(ValueError, match="open flags"):
        dynamics.check_state(good._replace(opened=(1,)))  # train/0's pan-task world opens nothing
    with pytest.raises(ValueError, match="unknown action 9"):
        dynamics.transition(good, 9)
    held = list(good.placements)
    held[0] = HELD
    dynamics.check_state(KitchenState(good.x, good.y, good.rotation, 0, tuple(held)))


def test_occlusion_shows_in_the_state_vector():
    for microwave, expected in ((False, 1.0), (True, 0.0)):
        dyn = KitchenDynamics.from_layout(north_counter_kitchen(microwave))
        try:
            vector = dyn.state_vector(dyn.initial_state())
            assert vector[dyn.variable_names.index("Apple.visible")] == expected
        finally:
            dyn.close()
