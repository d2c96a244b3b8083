"""pickupPan and placePan: shortest-path options that reach their subgoals in every training kitchen."""

from __future__ import annotations

import numpy as np
import pytest

from factoring.options import Option
from kitchen_sim.domain import KitchenDomain
from kitchen_sim.options import subgoal_outcomes, task_options
from scenes.kitchen_dataset import SPLITS, load_kitchen_layout
from tests.kitchen_sim.conftest import stored_domain

PICKUP_PAN, PLACE_PAN = "pickupPan", "placePan"


def _distances_to(table, targets: np.ndarray) -> np.ndarray:
    """Steps from every state to the nearest target state (breadth-first, backwards)."""
    distance = np.full(table.n_states, -1)
    distance[targets] = 0
    frontier = list(np.flatnonzero(targets))
    predecessors = [[] for _ in range(table.n_states)]
    for s in range(table.n_states):
        for a in range(table.n_actions):
            predecessors[int(table.next_state[s, a])].append(s)
    while frontier:
        following = []
        for s in frontier:
            for p in predecessors[s]:
                if distance[p] < 0:
                    distance[p] = distance[s] + 1
                    following.append(p)
        frontier = following
    return distance


@pytest.mark.parametrize("index", range(SPLITS["train"]))
def test_options_reach_their_subgoals_in_every_training_kitchen(index):
    domain = stored_domain(f"train/{index}")
    tables = domain.tables
    report = subgoal_outcomes(tables, domain.options())
    pickup, place = report[PICKUP_PAN], report[PLACE_PAN]
    # pickupPan runs from every state with the pan where the layout puts it, and always ends holding it
    assert pickup["available"] == tables.skills[PICKUP_PAN][0].sum()
    assert pickup["subgoal"] == pickup["available"]
    assert pickup["reasons"] == {"TERMINATED": pickup["available"]}
    # placePan runs from every state holding the pan and always ends the episode with the pan on a burner
    assert place["available"] == tables.skills[PLACE_PAN][0].sum()
    assert place["subgoal"] == place["available"]
    assert place["reasons"] == {"EPISODE_END": place["available"]}
    assert 0 < pickup["max_length"] <= 40 and 0 < place["max_length"] <= 40


def test_option_policies_are_shortest_paths():
    domain = stored_domain("train/3")
    table, tables = domain.transition_table(), domain.tables
    from factoring.execution import compile_options, option_outcomes

    compiled = compile_options(domain.options(), domain.variable_names, domain.observation_table())
    outcomes = option_outcomes(table, compiled, 0.9)
    to_held = _distances_to(table, tables.skills[PICKUP_PAN][1])
    starts = np.flatnonzero(tables.skills[PICKUP_PAN][0])
    np.testing.assert_array_equal(outcomes.length[0, starts], to_held[starts])
    # placePan: the shortest way to a put-down on a burner, i.e. to a step that ends the episode
    held = np.flatnonzero(tables.skills[PLACE_PAN][0])
    to_goal = _distances_to(table, tables.success)
    np.testing.assert_array_equal(outcomes.length[1, held], to_goal[held])


def test_sets_are_written_over_the_named_state():
    domain = stored_domain("train/0")
    pickup, place = domain.options()
    assert isinstance(pickup, Option) and (pickup.name, place.name) == (PICKUP_PAN, PLACE_PAN)
    assert pickup.variables == domain.variable_names
    held = domain.variable_names.index("Pan.isPickedUp")
    parent = domain.variable_names.index("Pan.parentReceptacle")
    assert {s[held] for s in pickup.initiation_set} == {0.0}
    assert {s[held] for s in pickup.termination_set} == {1.0}
    assert {s[held] for s in place.initiation_set} == {1.0}
    assert {(s[held], s[parent]) for s in place.termination_set} == {(0.0, 1.0)}  # on a burner
    assert set(pickup.policy) == set(pickup.initiation_set)  # one action per initiation state
    assert set(place.policy.values()) <= {0, 1, 2, 4}  # placePan never picks anything up
    assert (
        len(pickup.initiation_set) == domain.tables.skills[PICKUP_PAN][0].sum()
    )  # one observation per state


def test_options_are_deterministic():
    layout = load_kitchen_layout("train/5")
    first = task_options(KitchenDomain.from_layout(layout).tables)
    again = task_options(KitchenDomain.from_layout(layout).tables)
    for a, b in zip(first, again):
        assert a.policy == b.policy and a.initiation_set == b.initiation_set
        assert a.termination_set == b.termination_set
