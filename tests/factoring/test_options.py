"""Options, projection onto φ, mapping to other domains by name, and the stuck rules."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from factoring.execution import compile_options, option_outcomes
from factoring.options import (
    Option,
    apply_factoring,
    factor_option,
    missing_variables,
    on_shared_variables,
    project_policy,
    project_states,
    unfactored,
)
from factoring.smdp import SMDPConfig, smdp_q_learning
from factoring.stops import StopReason
from tests.factoring.toy_domains import corridor

VARIABLES = ("x", "y", "hasBlueKey", "blueDoorOpen", "hasYellowKey")


def blue_key_option() -> Option:
    """getBlueKey as in §3.1.1: initiable only once the yellow key is held (task order)."""
    initiation = {(x, y, 0, 0, 1) for x in range(3) for y in range(2)}
    termination = {(x, y, 1, 0, 1) for x in range(3) for y in range(2)}
    policy = {state: (0 if state[0] < 2 else 3) for state in initiation}
    return Option("getBlueKey", VARIABLES, frozenset(initiation), policy, frozenset(termination))


def test_projection_onto_phi_by_name():
    option = blue_key_option()
    factored = factor_option(option, ["hasBlueKey"])
    assert factored.factored_state_set == ("hasBlueKey",)
    assert factored.initiation_set == {(0,)}
    assert factored.termination_set == {(1,)}
    assert factored.policy is option.policy  # the source policy over the full state
    assert project_states({(1, 2, 3)}, ("a", "b", "c"), ("c", "a")) == {(3, 1)}
    with pytest.raises(ValueError, match="absent"):
        project_states({(1,)}, ("a",), ("b",))


def test_phi_is_canonical_whatever_the_order_given():
    option = blue_key_option()
    one = factor_option(option, ["x", "hasBlueKey"])
    two = factor_option(option, ["hasBlueKey", "x", "x"])
    assert one.factored_state_set == two.factored_state_set == ("hasBlueKey", "x")
    assert one.initiation_set == two.initiation_set


def test_projected_policy_is_a_majority_vote_with_low_action_ties():
    option = blue_key_option()
    policy = project_policy(option, ["x"])
    assert policy == {(0,): 0, (1,): 0, (2,): 3}
    tied = Option("t", ("a", "b"), frozenset({(0, 0), (0, 1)}), {(0, 0): 4, (0, 1): 2}, frozenset())
    assert project_policy(tied, ["a"]) == {(0,): 2}
    factored = factor_option(option, ["x"], "projected")
    assert factored.policy_variables == ("x",)


def test_apply_factoring_skips_options_without_phi_or_with_absent_variables():
    option = blue_key_option()
    other = Option("openRedDoor", ("x", "hasRedKey"), frozenset({(0, 1)}), {(0, 1): 4}, frozenset())
    factored, skipped = apply_factoring([option, other], {"getBlueKey": {"hasBlueKey", "yellowDoorOpen"}})
    assert factored == []
    reasons = {s.option: s.reason for s in skipped}
    assert "yellowDoorOpen" in reasons["getBlueKey"]
    assert "no factored state set" in reasons["openRedDoor"]


def test_unfactored_option_needs_every_source_variable():
    option = blue_key_option()
    plain = unfactored(option)
    assert set(plain.factored_state_set) == set(VARIABLES)
    assert missing_variables(plain, ("x", "y", "hasBlueKey", "blueDoorOpen")) == ("hasYellowKey",)
    assert missing_variables(factor_option(option, ["hasBlueKey"]), ("hasBlueKey", "zzz")) == (
        "x",
        "y",
        "blueDoorOpen",
        "hasYellowKey",
    )
    projected = factor_option(option, ["hasBlueKey"], "projected")
    assert missing_variables(projected, ("hasBlueKey", "zzz")) == ()


def test_option_rejects_states_of_the_wrong_width():
    with pytest.raises(ValueError, match="does not have 2 values"):
        Option("bad", ("a", "b"), frozenset({(1,)}), {}, frozenset())


@settings(max_examples=40, deadline=None)
@given(
    permutation=st.permutations(list(range(3))),
    extras=st.lists(st.integers(0, 5), max_size=4),
    seed=st.integers(0, 1000),
)
def test_mapping_ignores_position_and_number_of_variables(permutation, extras, seed):
    """A factored option is available where the projected state is in I*, wherever its variables sit."""
    domain = corridor()
    option = domain.options()[0]
    factored = factor_option(option, ["hasRedKey", "x"], "projected")
    base = compile_options([factored], domain.variable_names, domain.observations)
    rng = np.random.default_rng(seed)
    names = [domain.variable_names[i] for i in permutation]
    observations = domain.observations[:, permutation]
    for k, position in enumerate(extras):
        position = min(position, len(names))
        names.insert(position, f"unrelated{k}")
        # Unrelated variables vary from state to state: they must not matter either.
        observations = np.insert(observations, position, rng.integers(0, 9, len(observations)), axis=1)
    moved = compile_options([factored], names, observations)
    np.testing.assert_array_equal(moved.available, base.available)
    np.testing.assert_array_equal(moved.action, base.action)
    np.testing.assert_array_equal(moved.terminates, base.terminates)


def test_option_not_executable_where_a_variable_of_phi_is_absent():
    red = corridor(colour="red")
    blue = corridor(colour="blue")
    factored = factor_option(red.options()[0], ["hasRedKey"])
    compiled = compile_options([factored], blue.variable_names, blue.observations)
    assert not compiled.available.any()
    assert compiled.missing == {"getRedKey": ("hasRedKey", "redDoorOpen")}  # the source policy reads them


def test_projected_policy_transfers_to_a_new_layout_and_counts_stuck_runs():
    source = corridor(length=7, key=1, door=3)
    target = corridor(length=9, key=4, door=6, start=2)
    get_key = factor_option(source.options()[0], ["hasRedKey", "x"], "projected")
    compiled = compile_options([get_key], target.variable_names, target.observations)
    outcomes = option_outcomes(target.transitions, compiled, 0.9)
    states = target.extra["states"]
    reasons = {
        states[s]: StopReason(int(outcomes.reason[0, s])) for s in np.flatnonzero(compiled.available[0])
    }
    # The source policy knows x = 0..2 only (its key is at 1): from x = 2 it walks left to x = 1 and
    # picks up nothing there, so it loops; at unseen x it is not available at all.
    assert set(reasons) == {(0, 0, 0), (1, 0, 0), (2, 0, 0)}
    assert reasons[(2, 0, 0)] == StopReason.LOOP
    result = smdp_q_learning(
        target, [get_key], np.random.default_rng(0), SMDPConfig(n_episodes=30, max_steps=40)
    )
    assert result.stuck_counts()["getRedKey"] == result.stop_counts[0].sum() > 0


def test_apply_factoring_leaves_out_options_with_an_empty_phi():
    factored, skipped = apply_factoring([blue_key_option()], {"getBlueKey": set()})
    assert factored == [] and skipped[0].reason == "empty factored state set"


def test_on_shared_variables_projects_the_sets_and_votes_the_policy():
    option = unfactored(
        Option(
            "go",
            ("x", "wall"),
            frozenset({(0, 1), (0, 2), (1, 2)}),
            {(0, 1): 3, (0, 2): 1, (1, 2): 1, (2, 2): 0},
            frozenset({(2, 2)}),
        )
    )
    assert on_shared_variables(option, ("x", "wall", "extra")) is option
    shared = on_shared_variables(option, ("x", "extra"))
    assert shared.factored_state_set == ("x",) and shared.policy_variables == ("x",)
    assert shared.initiation_set == {(0,), (1,)} and shared.termination_set == {(2,)}
    assert shared.policy == {(0,): 1, (1,): 1, (2,): 0}  # x = 0: actions 3 and 1 tie, the lowest wins
    assert on_shared_variables(option, ("extra",)) is None
