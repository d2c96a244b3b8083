"""The kitchen as a factoring Domain: tabulation under the pan-only rules, observations, starts."""

from __future__ import annotations

import numpy as np
import pytest

from factoring.domain import Domain
from kitchen_sim.domain import KitchenDomain, tabulate_kitchen
from kitchen_sim.dynamics import KitchenDynamics
from kitchen_sim.state import BASE_ACTIONS, EMPTY_HAND, Action
from scenes.kitchen_dataset import load_kitchen_layout
from tests.kitchen_sim.conftest import north_counter_kitchen, stored_domain


@pytest.fixture(scope="module")
def domain():
    return stored_domain("train/0")


def pan_masks(tables):
    """(pan where the layout puts it and hand empty, pan held, pan on a burner) over the latent states."""
    return tables.skills["pickupPan"][0], tables.skills["pickupPan"][1], tables.success


def test_is_a_factoring_domain(domain):
    assert isinstance(domain, Domain)
    table = domain.transition_table()
    obs = domain.observation_table()
    assert obs.shape == (table.n_states, len(domain.variable_names))
    assert set(domain.variable_groups) == set(domain.variable_names)
    assert domain.variable_groups["Pan.bearing"] == "Pan"
    assert domain.variable_groups["agent.rotation"] == "agent"
    assert domain.n_actions == len(BASE_ACTIONS) == 5
    assert domain.task == "PanToStove" and domain.tables.actions[2] == "MoveAhead"
    np.testing.assert_array_equal(domain.observe(3, np.random.default_rng(0)), obs[3])


def test_state_space_is_the_pan_task(domain):
    tables = domain.tables
    pan = tables.states[0].placements  # where the layout puts everything
    for state in tables.states:
        assert state.held in (EMPTY_HAND, 4)  # only the Pan (pickupable index 4 in train/0) is ever held
        for k, placement in enumerate(state.placements):
            if k != 4:
                assert placement == pan[k]  # every other object stays where the layout puts it
    at_start, held, on_burner = pan_masks(tables)
    # the pan rests at its start, is held, or is on a burner: nothing else with put_pan_on="burner"
    assert np.all(at_start | held | on_burner)
    assert not np.any(at_start & held)
    assert on_burner.sum() > 0
    assert np.array_equal(tables.skills["placePan"][0], held) and np.array_equal(
        tables.skills["placePan"][1], on_burner
    )
    # every start pose (cell x rotation, objects in place) is a state
    free = len(load_kitchen_layout("train/0").reachable_cells())
    assert len(tables.start_indices) == 4 * free == len(set(tables.start_indices.tolist()))
    assert at_start[tables.start_indices].all()


def test_rewards_and_terminal_states(domain):
    table, tables = domain.transition_table(), domain.tables
    nxt = table.next_state
    goal = tables.success
    assert np.array_equal(table.done[~goal], goal[nxt[~goal]])  # done exactly when entering the goal
    assert np.all(table.reward[~goal][goal[nxt[~goal]]] == 100.0)
    assert np.all(table.reward[~goal][~goal[nxt[~goal]]] == -1.0)
    goals = np.flatnonzero(goal)
    assert np.all(nxt[goals] == goals[:, None]) and table.done[goals].all()  # absorbing


def test_transitions_follow_the_dynamics_except_the_pan_rules(domain):
    """Moves and turns are the dynamics' own; pickup/put differ only where the restriction says so."""
    dynamics = KitchenDynamics.from_layout(load_kitchen_layout("train/0"))
    try:
        rng = np.random.default_rng(5)
        tables = domain.tables
        pan = dynamics.pickupables.index("Pan")
        burners = {k for k, name in enumerate(dynamics.receptacles) if name.startswith("StoveBurner")}
        for s in rng.choice(np.flatnonzero(~tables.success), 150, replace=False):
            state = tables.states[s]
            for action in BASE_ACTIONS:
                ours = tables.states[tables.table.next_state[s, action]]
                real = dynamics.transition(state, action)
                if (
                    action == Action.PickupObject
                    and real.held not in (EMPTY_HAND, pan)
                    or action == Action.PutObject
                    and real != state
                    and real.placements[pan][0] not in burners
                ):
                    assert ours == state
                else:
                    assert ours == real
    finally:
        dynamics.close()


def test_parent_receptacle_is_coded_by_type(domain):
    column = domain.observation_table()[:, domain.variable_names.index("Pan.parentReceptacle")]
    tables = domain.tables
    assert set(np.unique(column)) == {-1.0, 0.0, 1.0}
    at_start, held, on_burner = pan_masks(tables)
    assert np.all(column[held] == -1) and np.all(column[on_burner] == 1)
    assert np.all(column[at_start] == 0)
    by_index = tabulate_kitchen(load_kitchen_layout("train/0"), receptacle_code="index", bearing=False)
    raw = by_index.observations[:, by_index.variable_names.index("Pan.parentReceptacle")]
    assert raw.max() >= 5  # burners come after the five counters of train/0
    assert "Pan.bearing" not in by_index.variable_names
    assert by_index.table.n_states == domain.transition_table().n_states


def test_bearing_is_where_the_object_lies_seen_from_the_agent():
    # Agent at (7, 10) facing north; Apple straight ahead at (7, 15); Pan at (12, 14): 5 east, 4 north.
    kitchen = KitchenDomain.from_layout(north_counter_kitchen(microwave=False), name="north")
    obs, names, states = kitchen.observation_table(), kitchen.variable_names, kitchen.states

    def bearing(name: str, x: int, y: int, rotation: int) -> float:
        s = next(i for i, st in enumerate(states) if st[:3] == (x, y, rotation) and st.held == EMPTY_HAND)
        return obs[s, names.index(f"{name}.bearing")]

    assert bearing("Apple", 7, 10, 0) == 0  # ahead
    assert bearing("Pan", 7, 10, 0) == 1  # right: more east than north
    assert bearing("Pan", 7, 10, 1) == 0  # facing east: ahead
    assert bearing("Apple", 7, 10, 1) == 3  # facing east, the Apple is to the left
    assert bearing("Apple", 7, 10, 2) == 2  # facing south: behind
    held = np.flatnonzero(pan_masks(kitchen.tables)[1])
    assert np.all(obs[held, names.index("Pan.bearing")] == 0)  # a held object is ahead


def test_with_start_shares_tables_and_checks_the_start(domain):
    starts = domain.tables.start_indices
    view = domain.with_start(int(starts[7]))
    assert view.transition_table().initial_state == starts[7]
    assert view.transition_table().next_state is domain.transition_table().next_state
    assert view.options() is domain.options()
    with pytest.raises(ValueError, match="terminal"):
        domain.with_start(int(np.flatnonzero(domain.tables.success)[0]))
    with pytest.raises(ValueError, match="outside"):
        domain.with_start(10**6)


def test_random_starts_are_distinct_and_reproducible(domain):
    first = [v.start for v in domain.random_starts(np.random.default_rng(3), 10)]
    again = [v.start for v in domain.random_starts(np.random.default_rng(3), 10)]
    assert first == again and len(set(first)) == 10
    assert set(first) <= set(domain.tables.start_indices.tolist())
    with pytest.raises(ValueError, match="count"):
        domain.random_starts(np.random.default_rng(0), 0)


def test_tabulation_is_deterministic(domain):
    again = tabulate_kitchen(load_kitchen_layout("train/0"), name="train/0")
    assert again.states == domain.tables.states
    np.testing.assert_array_equal(again.observations, domain.observation_table())
    np.testing.assert_array_equal(again.table.next_state, domain.transition_table().next_state)


def test_bad_arguments_and_the_state_cap():
    layout = load_kitchen_layout("train/1")
    with pytest.raises(ValueError, match="put_pan_on"):
        tabulate_kitchen(layout, put_pan_on="floor")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="receptacle_code"):
        tabulate_kitchen(layout, receptacle_code="name")  # type: ignore[arg-type]
    # Letting the pan go back onto counters multiplies the states: the cap stops the enumeration.
    with pytest.raises(ValueError, match="more than 2500 reachable states"):
        tabulate_kitchen(layout, put_pan_on="any", max_states=2500)


def test_receptacle_codes_name_the_receptacles_of_that_type(domain):
    referents = domain.value_referents()
    assert set(referents) == {v for v in domain.variable_names if v.endswith(".parentReceptacle")}
    pan = referents["Pan.parentReceptacle"]
    assert pan[1.0] and all(name.startswith("StoveBurner_") for name in pan[1.0])  # code 1: StoveBurner
    assert all(name.startswith("CounterTop_") for name in pan[0.0]) and -1.0 not in pan  # held names none
    assert domain.egocentric_attributes == ("distance", "visible", "bearing")
    for name in (*pan[0.0], *pan[1.0]):
        assert all(f"{name}.{a}" in domain.variable_names for a in domain.egocentric_attributes)
