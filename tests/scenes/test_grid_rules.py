"""The dynamics of the grid suite: turning, blocked moves, pick-up, use, goal, and the BFS solver."""

from __future__ import annotations

import pytest

from scenes.errors import UnsolvableLayoutError
from scenes.grid_layout import GridLayout
from scenes.grid_rules import (
    FORWARD,
    GOAL_REWARD,
    PICK_UP,
    STEP_REWARD,
    TURN_LEFT,
    TURN_RIGHT,
    USE,
    GridRules,
    check_solvable,
    shortest_plan,
)

# x:        0123456789A
CORRIDOR = """
###########
#>a.A.b.B.G
###########
"""
# Key B lies in room 1 next to the agent, so the agent can hold the *wrong* key in front of door A.
WRONG_KEY = """
##########
#b<A.a.BG#
##########
"""


def rules_of(text: str) -> GridRules:
    return GridRules(GridLayout.from_ascii(text))


def run(rules: GridRules, actions, state=None):
    state = rules.initial_state() if state is None else state
    total, done = 0.0, False
    for action in actions:
        state, reward, done = rules.step(state, action)
        total += reward
    return state, total, done


def test_initial_state() -> None:
    assert rules_of(CORRIDOR).initial_state() == (1, 1, 0, 0, 0, 0, 0)


def test_turning_cycles_the_direction() -> None:
    rules = rules_of(CORRIDOR)
    s = rules.initial_state()
    seen = []
    for _ in range(4):
        s, reward, done = rules.step(s, TURN_RIGHT)
        seen.append(s[2])
        assert reward == STEP_REWARD and not done
    assert seen == [1, 2, 3, 0]
    assert run(rules, [TURN_LEFT])[0][2] == 3
    assert run(rules, [TURN_LEFT, TURN_RIGHT])[0] == rules.initial_state()


def test_forward_is_blocked_by_walls_locked_doors_and_keys_on_the_floor() -> None:
    rules = rules_of(CORRIDOR)
    start = rules.initial_state()
    # A key lying in front blocks the move.
    assert rules.step(start, FORWARD) == (start, STEP_REWARD, False)
    # A wall (north) blocks it; the step still costs -1.
    north = run(rules, [TURN_LEFT])[0]
    assert rules.step(north, FORWARD) == (north, STEP_REWARD, False)
    # The locked door blocks it even with its key held.
    at_door = run(rules, [PICK_UP, FORWARD, FORWARD])[0]
    assert at_door == (3, 1, 0, 1, 0, 0, 0)
    assert rules.step(at_door, FORWARD)[0] == at_door


def test_pick_up_takes_the_key_and_frees_its_cell() -> None:
    rules = rules_of(CORRIDOR)
    s, total, _ = run(rules, [PICK_UP])
    assert s == (1, 1, 0, 1, 0, 0, 0) and total == STEP_REWARD
    # Picking up again (now facing an empty cell) changes nothing.
    assert rules.step(s, PICK_UP)[0] == s
    # The key's cell is now floor: the agent walks onto it.
    assert rules.step(s, FORWARD)[0] == (2, 1, 0, 1, 0, 0, 0)


def test_pick_up_facing_nothing_or_a_wall_or_a_door_changes_nothing() -> None:
    rules = rules_of(CORRIDOR)
    facing_wall = run(rules, [TURN_RIGHT])[0]
    assert rules.step(facing_wall, PICK_UP) == (facing_wall, STEP_REWARD, False)
    facing_floor = run(rules, [PICK_UP, FORWARD])[0]  # at (2, 1), (3, 1) is floor
    assert rules.step(facing_floor, PICK_UP)[0] == facing_floor
    facing_door = run(rules, [PICK_UP, FORWARD, FORWARD])[0]
    assert rules.step(facing_door, PICK_UP)[0] == facing_door


def test_use_opens_the_door_only_with_its_key() -> None:
    rules = rules_of(CORRIDOR)
    # Without a key: nothing.
    no_key = run(rules, [PICK_UP, FORWARD, FORWARD])[0]
    no_key = (no_key[0], no_key[1], no_key[2], 0, 0, 0, 0)
    assert rules.step(no_key, USE) == (no_key, STEP_REWARD, False)
    # With the key: the door opens, the key is kept, the door becomes passable.
    opened = run(rules, [PICK_UP, FORWARD, FORWARD, USE])[0]
    assert opened == (3, 1, 0, 1, 1, 0, 0)
    assert rules.step(opened, FORWARD)[0] == (4, 1, 0, 1, 1, 0, 0)
    # Using an open door again changes nothing (doors never close).
    assert rules.step(opened, USE)[0] == opened
    # Use facing a wall or floor changes nothing.
    assert rules.step(run(rules, [TURN_LEFT])[0], USE)[0] == run(rules, [TURN_LEFT])[0]


def test_use_with_the_wrong_key_changes_nothing() -> None:
    rules = rules_of(WRONG_KEY)
    holding_b = run(rules, [PICK_UP])[0]
    assert holding_b == (2, 1, 2, 0, 0, 1, 0)
    facing_door_a = run(rules, [TURN_RIGHT, TURN_RIGHT], holding_b)[0]
    assert facing_door_a == (2, 1, 0, 0, 0, 1, 0)
    assert rules.step(facing_door_a, USE) == (facing_door_a, STEP_REWARD, False)
    assert rules.step(facing_door_a, FORWARD)[0] == facing_door_a
    with pytest.raises(UnsolvableLayoutError, match=r"\(key 'red' can never be picked up\)"):
        check_solvable(GridLayout.from_ascii(WRONG_KEY))


def test_both_keys_can_be_held_and_the_goal_ends_the_episode() -> None:
    rules = rules_of(CORRIDOR)
    plan = [PICK_UP, FORWARD, FORWARD, USE, FORWARD, FORWARD] * 2  # per pair: key, walk, door, walk on
    before_goal, total, done = run(rules, plan)
    assert before_goal == (9, 1, 0, 1, 1, 1, 1) and not done and total == len(plan) * STEP_REWARD
    goal_state, reward, done = rules.step(before_goal, FORWARD)
    assert goal_state == (10, 1, 0, 1, 1, 1, 1) and reward == GOAL_REWARD and done


def test_cells_outside_the_grid_are_walls() -> None:
    rules = rules_of(">aAbBG")  # one row, no outer walls at all
    start = rules.initial_state()
    for turns in ([TURN_LEFT], [TURN_RIGHT], [TURN_LEFT, TURN_LEFT]):
        facing_out = run(rules, turns)[0]
        assert rules.step(facing_out, FORWARD)[0] == facing_out
    assert start == (0, 0, 0, 0, 0, 0, 0)


def test_bad_action_raises() -> None:
    rules = rules_of(CORRIDOR)
    for action in (-1, 5, 99):
        with pytest.raises(ValueError, match="is not one of 0..4"):
            rules.step(rules.initial_state(), action)


def test_shortest_plan_on_the_corridor() -> None:
    layout = GridLayout.from_ascii(CORRIDOR)
    expected = [3, 2, 2, 4, 2, 2, 3, 2, 2, 4, 2, 2, 2]
    assert shortest_plan(layout) == expected
    assert check_solvable(layout) == len(expected)
    state, total, done = run(GridRules(layout), expected)
    assert done and total == GOAL_REWARD + (len(expected) - 1) * STEP_REWARD


def test_shortest_plan_from_a_given_state() -> None:
    layout = GridLayout.from_ascii(CORRIDOR)
    assert shortest_plan(layout, (9, 1, 0, 1, 1, 1, 1)) == [FORWARD]
    assert shortest_plan(layout, (9, 1, 2, 1, 1, 1, 1)) == [TURN_LEFT, TURN_LEFT, FORWARD]


@pytest.mark.parametrize(
    ("text", "reason"),
    [
        ("#>#aAbBG#", "key 'red' can never be picked up"),
        ("#>aA#bBG#", "key 'blue' can never be picked up"),
        ("#>aAbB#G#", "the goal cell cannot be entered"),
        ("#>a#AbBG#", "door 'red' can never be opened"),
        ("#>abA#BG#", "door 'blue' can never be opened"),
    ],
)
def test_unsolvable_reason_names_the_first_stage_that_fails(text, reason) -> None:
    with pytest.raises(UnsolvableLayoutError) as info:
        check_solvable(GridLayout.from_ascii(text))
    assert str(info.value) == f"layout unsolvable: goal not reachable ({reason})"
    assert shortest_plan(GridLayout.from_ascii(text)) is None
