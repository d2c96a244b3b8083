"""Shortest pan-to-stove plans and the simulator's solvability check; all 30 stored layouts are valid."""

from __future__ import annotations

import pytest

from kitchen_sim.dynamics import KitchenDynamics
from kitchen_sim.planning import check_solvable, plan_pan_to_stove
from kitchen_sim.regenerate_layouts import regenerate, stored_differences
from kitchen_sim.state import BASE_ACTIONS, Action
from scenes.errors import UnsolvableLayoutError
from scenes.kitchen_dataset import load_kitchen_split
from tests.kitchen_layouts import BOX, EAST_STOVE, NORTH_COUNTER, kitchen


def pan_on_burner(dyn: KitchenDynamics, state) -> bool:
    rec = state.placements[dyn.pickupables.index("Pan")][0]
    return rec >= 0 and dyn.receptacles[rec].startswith("StoveBurner")


def test_every_stored_layout_is_solvable_and_its_plan_works():
    for layout in load_kitchen_split("train") + load_kitchen_split("test"):
        check_solvable(layout)
        dyn = KitchenDynamics.from_layout(layout)
        try:
            state = dyn.initial_state()
            plan = plan_pan_to_stove(dyn, state)
            for action in plan:
                state = dyn.transition(state, action)
            assert pan_on_burner(dyn, state)
            assert plan.count(Action.PickupObject) == 1 and plan.count(Action.PutObject) == 1
        finally:
            dyn.close()


def test_plan_is_shortest_for_a_hand_checked_kitchen():
    # Pan on the north counter right above the agent's column; burners on the east wall.
    layout = kitchen([NORTH_COUNTER], [EAST_STOVE], [("Pan", (7, 14))], agent=(7, 11, 0))
    dyn = KitchenDynamics.from_layout(layout)
    try:
        plan = plan_pan_to_stove(dyn)
        # Pick up straight ahead (the pan is in view 0.75 m away), then walk towards the stove.
        assert plan[0] == Action.PickupObject
        assert plan_pan_to_stove(dyn, dyn.initial_state(7, 11, 1))[0] == Action.RotateLeft
        # An unrestricted breadth-first search over all five actions finds no shorter way.
        frontier, seen, depth = {dyn.initial_state()}, {dyn.initial_state()}, 0
        while not any(pan_on_burner(dyn, s) for s in frontier):
            frontier = {dyn.transition(s, a) for s in frontier for a in BASE_ACTIONS} - seen
            seen |= frontier
            depth += 1
        assert depth == len(plan)
    finally:
        dyn.close()


def test_unsolvable_layouts_are_named():
    boxed_in = kitchen([NORTH_COUNTER, *BOX], [EAST_STOVE], [("Pan", (7, 14))], agent=(3, 3, 0))
    with pytest.raises(UnsolvableLayoutError, match="cannot be picked up"):
        check_solvable(boxed_in)
    # A 1 m thick block of counter keeps the agent 1.75 m from the nearest burner.
    walled_stove = kitchen([NORTH_COUNTER, (8, 0, 4, 14)], [EAST_STOVE], [("Pan", (5, 14))], agent=(5, 11, 0))
    with pytest.raises(UnsolvableLayoutError, match="put on no stove burner"):
        check_solvable(walled_stove)


def test_regenerating_reproduces_the_stored_layouts():
    assert stored_differences(regenerate()) == []
