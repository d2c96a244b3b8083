"""Optimal grid options: task-ordered sets (§3.1.1) and shortest-path policies."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

from factoring.execution import compile_options, option_outcomes
from factoring.stops import StopReason
from minigrid_like.domain import GridDomain
from minigrid_like.options import task_names, task_stage
from scenes.grid_sampler import suite_layout


@pytest.fixture(scope="module", params=[0, 7, 13])
def domain(request) -> GridDomain:
    return GridDomain(suite_layout(0, "train", request.param))


def bfs_lengths(domain: GridDomain, start_mask: np.ndarray, goal_mask: np.ndarray) -> dict[int, int]:
    """Plain BFS (no NetworkX) from every start state to the nearest goal state, moving within the start set."""
    table = domain.transition_table()
    lengths = {}
    for s in np.flatnonzero(start_mask):
        seen, queue = {int(s)}, deque([(int(s), 0)])
        while queue:
            u, d = queue.popleft()
            if goal_mask[u]:
                lengths[int(s)] = d
                break
            if not start_mask[u]:
                continue
            for a in range(table.n_actions):
                v = int(table.next_state[u, a])
                if v not in seen and not (table.done[u, a] and not goal_mask[v]):
                    seen.add(v)
                    queue.append((v, d + 1))
    return lengths


def test_names_follow_the_task_order_and_colours(domain):
    a, b = domain.colours
    assert [o.name for o in domain.options()] == list(task_names(a, b))
    assert task_names("red", "blue") == ("getRedKey", "openRedDoor", "getBlueKey", "openBlueDoor")


def test_initiation_and_termination_carry_the_task_order(domain):
    names = domain.variable_names
    flags = [names.index(n) for n in names[3:7]]
    for i, option in enumerate(domain.options()):
        first_i = tuple([1] * i + [0] * (4 - i))
        next_i = tuple([1] * (i + 1) + [0] * (3 - i))
        assert {tuple(s[j] for j in flags) for s in option.initiation_set} == {first_i}
        assert {tuple(s[j] for j in flags) for s in option.termination_set} == {next_i}
    # getKeyB needs the first pair done: not initiable in the start state.
    start = tuple(domain.observation_table()[0].tolist())
    assert start in domain.options()[0].initiation_set
    assert start not in domain.options()[2].initiation_set


def test_policies_are_shortest_paths_and_always_terminate(domain):
    table = domain.transition_table()
    compiled = compile_options(domain.options(), domain.variable_names, domain.observation_table())
    outcomes = option_outcomes(table, compiled, 0.9)
    stage = task_stage(domain.world)
    for i in range(4):
        starts = np.flatnonzero(compiled.available[i])
        assert starts.size == (stage == i).sum()  # every state of the stage can reach the next task
        assert (outcomes.reason[i, starts] == StopReason.TERMINATED).all()
        expected = bfs_lengths(domain, stage == i, stage == i + 1)
        assert {int(s): int(outcomes.length[i, s]) for s in starts} == expected


def test_options_are_deterministic():
    one = GridDomain(suite_layout(0, "train", 3)).options()
    two = GridDomain(suite_layout(0, "train", 3)).options()
    for a, b in zip(one, two):
        assert a.policy == b.policy and a.initiation_set == b.initiation_set


def test_door_options_initiable_a_stage_earlier_learn_the_key_as_a_precondition():
    """door_initiation='key_stage': open<C>Door also starts before its key is held (p. 20's (0, 0)), and
    its policy fetches the key on the way; the key options are unchanged."""
    layout = suite_layout(0, "train", 7)
    early = GridDomain(layout, policy_scope="stage", door_initiation="key_stage")
    held = GridDomain(layout, policy_scope="stage")
    flags = [early.variable_names.index(n) for n in early.variable_names[3:7]]
    for i, (option, usual) in enumerate(zip(early.options(), held.options())):
        stages = {tuple(s[j] for j in flags) for s in option.initiation_set}
        if i % 2 == 0:
            assert option.initiation_set == usual.initiation_set
            continue
        before = tuple([1] * (i - 1) + [0] * (5 - i))
        assert stages == {before, tuple([1] * i + [0] * (4 - i))}
        assert option.termination_set == usual.termination_set
        compiled = compile_options([option], early.variable_names, early.observation_table())
        outcomes = option_outcomes(early.transition_table(), compiled, 0.9)
        starts = np.flatnonzero(compiled.available[0] & (task_stage(early.world) == i - 1))
        assert starts.size and (outcomes.reason[0, starts] == StopReason.TERMINATED).all()
    with pytest.raises(ValueError, match="door_initiation"):
        GridDomain(layout, door_initiation="soon").options()
