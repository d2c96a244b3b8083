"""Greedy rollouts: every stop rule by hand, and options ending where the learner's outcomes say."""

from __future__ import annotations

import numpy as np
import pytest

from factoring.domain import TabularDomain, TransitionTable
from factoring.execution import compile_options, option_outcomes
from factoring.options import Option
from factoring.rollout import greedy_rollout, shortest_steps
from factoring.stops import StopReason
from tests.factoring.test_smdp import chain_domain, random_domain, random_options

LEFT, RIGHT = 0, 1


def line_domain() -> TabularDomain:
    """States 0..3 on a line: left (clamped at 0) and right; entering 3 gives +10 and ends the episode.

    Options: ``half`` steps right from 0 and has no action at 1 (stuck: unknown state); ``wall`` walks
    left from 1 and, at 0, into the wall (stuck: loop); ``dash`` runs right from 1 to the goal.
    """
    next_state = np.array([[0, 1], [0, 2], [1, 3], [3, 3]])
    reward = np.where(next_state == 3, 10.0, -1.0)
    done = next_state == 3

    def option(name: str, start: int, policy: dict[int, int]) -> Option:
        return Option(name, ("x",), frozenset({(start,)}), {(s,): a for s, a in policy.items()}, frozenset())

    return TabularDomain(
        variable_names=("x",),
        variable_groups={"x": "agent"},
        transitions=TransitionTable(next_state, reward, done, 0),
        observations=np.arange(4).reshape(4, 1),
        domain_options=(
            option("half", 0, {0: RIGHT}),
            option("wall", 1, {1: LEFT, 0: LEFT}),
            option("dash", 1, {1: RIGHT, 2: RIGHT}),
        ),
    )


def prefer(choices: dict[int, int], width: int = 5) -> dict[tuple, np.ndarray]:
    """Q-values making ``choices[x]`` (a choice index) the best in state ``x``."""
    q = {}
    for x, c in choices.items():
        q[(x,)] = np.zeros(width)
        q[(x,)][c] = 1.0
    return q


HALF, WALL, DASH = 2, 3, 4  # choice indices: two primitives, then the options in order


def test_stuck_at_an_unknown_state_then_running_to_the_goal():
    domain = line_domain()
    rollout = greedy_rollout(domain, domain.options(), prefer({0: HALF, 1: DASH}), 20, ("left", "right"))
    assert rollout.states == [0, 1, 2, 3] and rollout.actions == [RIGHT, RIGHT, RIGHT]
    assert rollout.choices == ["half", "dash", "dash"]
    assert rollout.option_stops == [("half", "UNKNOWN_STATE"), ("dash", "EPISODE_END")]
    assert rollout.reward == 8.0 and rollout.reached_goal and rollout.primitive_choices == 0


def test_a_loop_and_the_step_cap_inside_an_option():
    domain = line_domain()
    rollout = greedy_rollout(domain, domain.options(), prefer({0: HALF, 1: WALL}), 5)
    assert rollout.states == [0, 1, 0, 0, 1, 0]
    assert rollout.option_stops == [
        ("half", "UNKNOWN_STATE"),
        ("wall", "LOOP"),
        ("half", "UNKNOWN_STATE"),
        ("wall", "TRUNCATED"),
    ]
    assert rollout.reward == -5.0 and not rollout.reached_goal
    assert rollout.summary() == {
        "steps": 5,
        "reward": -5.0,
        "reached_goal": False,
        "primitive_choices": 0,
        "option_stops": {"half": {"UNKNOWN_STATE": 2}, "wall": {"LOOP": 1, "TRUNCATED": 1}},
    }


def test_termination_and_unseen_states_tying_to_the_first_primitive():
    domain = chain_domain()  # one action, right; the option runs 0 -> 2 and terminates there
    rollout = greedy_rollout(domain, domain.options(), {(0,): np.array([0.0, 1.0])})
    assert rollout.choices == ["run", "run", "0"] and rollout.primitive_choices == 1
    assert rollout.option_stops == [("run", "TERMINATED")]
    assert rollout.reached_goal and rollout.reward == 8.0
    assert greedy_rollout(domain, [], {}).choices == ["0", "0", "0"]


def test_an_option_in_a_rollout_ends_where_the_learner_precomputed():
    rng = np.random.default_rng(3)
    base = random_domain(rng)
    options = random_options(rng, base, 4)
    table = base.transition_table()
    compiled = compile_options(options, base.variable_names, base.observations)
    outcomes = option_outcomes(table, compiled, 0.9)
    checked = 0
    for o, s in zip(*np.nonzero(compiled.available), strict=True):
        start = TransitionTable(table.next_state, table.reward, table.done, int(s))
        domain = TabularDomain(base.variable_names, base.variable_groups, start, base.observations)
        values = np.zeros(table.n_actions + len(options))
        values[table.n_actions + o] = 1.0
        rollout = greedy_rollout(domain, options, {tuple(base.observations[s].tolist()): values}, 100)
        k = int(outcomes.length[o, s])
        assert rollout.states[k] == outcomes.end[o, s]
        assert rollout.option_stops[0] == (compiled.names[o], StopReason(outcomes.reason[o, s]).name)
        checked += 1
    assert checked > 20


def test_shortest_steps_and_bad_input():
    assert shortest_steps(line_domain()) == 3
    dead_end = TabularDomain(("x",), {"x": "agent"}, TransitionTable([[0]], [[0.0]], [[False]], 0), [[0]])
    with pytest.raises(ValueError, match="cannot be reached"):
        shortest_steps(dead_end)
    with pytest.raises(ValueError, match="2 action names for 1 actions"):
        greedy_rollout(chain_domain(), [], {}, 5, ("a", "b"))
    with pytest.raises(ValueError, match="max_steps"):
        greedy_rollout(chain_domain(), [], {}, 0)
