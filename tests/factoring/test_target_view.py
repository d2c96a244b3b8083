"""Portable options: targets read from logged executions, the nearest-target view, the pooled policy."""

from __future__ import annotations

import numpy as np

from factoring.domain import TabularDomain, TransitionTable
from factoring.options import Option, missing_variables
from factoring.target_view import (
    apply_portable,
    effect_variables,
    pooled_policy,
    target_groups,
    target_variables,
    with_target_view,
)
from factoring.trajectories import Trajectories

NAMES = ("obj.held", "obj.parent", "B_1.distance", "B_1.bearing", "B_2.distance", "B_2.bearing")
REFERENTS = {"obj.parent": {1.0: ("B_1", "B_2"), 0.0: ("Counter",)}}


def log(rows: list[tuple[str, tuple, tuple]], options=("pick", "place")) -> Trajectories:
    """A log of ``(option, start, end)`` rows over :data:`NAMES`."""
    return Trajectories(
        NAMES,
        options,
        np.array([r[1] for r in rows], dtype=float),
        np.array([options.index(r[0]) for r in rows]),
        np.array([r[2] for r in rows], dtype=float),
    )


PLACE = ("place", (1, -1, 2, 0, 3, 1), (0, 1, 1, 0, 3, 1))
PICK = ("pick", (0, 0, 2, 0, 3, 1), (1, -1, 2, 0, 3, 1))


def test_effect_variables_are_those_changed_in_at_least_half_the_executions():
    rows = [PLACE, PLACE, ("place", (1, -1, 2, 0, 3, 1), (1, -1, 1, 0, 3, 1))]  # one run changed no effect
    assert effect_variables(log(rows), "place", ["obj.held", "obj.parent", "B_1.distance"]) == (
        "B_1.distance",
        "obj.held",
        "obj.parent",
    )
    assert effect_variables(log(rows), "pick", NAMES) == ()  # never executed: no effects


def test_targets_are_the_objects_named_by_the_terminal_value_of_an_effect():
    logged = [(log([PLACE, PLACE, PICK]), REFERENTS)]
    assert target_groups(logged, "place", ["obj.held", "obj.parent"]) == ("B_1", "B_2")
    # pick ends with obj.parent = -1 (held), which names nothing; a variable not in phi is not read
    assert target_groups(logged, "pick", ["obj.held", "obj.parent"]) == ()
    assert target_groups(logged, "place", ["obj.held"]) == ()


def test_targets_read_each_domain_with_its_own_referents():
    elsewhere = {"obj.parent": {1.0: ("B_3",)}}
    logged = [(log([PLACE]), REFERENTS), (log([PLACE]), elsewhere)]
    assert target_groups(logged, "place", ["obj.parent"]) == ("B_1", "B_2", "B_3")


def tiny_domain(observations: np.ndarray, names=NAMES) -> TabularDomain:
    n = len(observations)
    return TabularDomain(
        variable_names=names,
        variable_groups={v: v.split(".")[0] for v in names},
        transitions=TransitionTable(
            np.zeros((n, 1), dtype=int), np.zeros((n, 1)), np.zeros((n, 1), dtype=bool), 0
        ),
        observations=observations,
    )


def test_target_view_reads_the_nearest_target_whatever_its_name():
    obs = np.array([[1, -1, 2, 0, 3, 1], [1, -1, 4, 2, 1, 3], [1, -1, 2, 2, 2, 3]], dtype=float)
    view = with_target_view(tiny_domain(obs), {"place": ("B_1", "B_2"), "pick": ()}, ("distance", "bearing"))
    added = target_variables("place", ("distance", "bearing"))
    assert view.variable_names == (*NAMES, *added)
    np.testing.assert_array_equal(view.observation_table()[:, -2:], [[2, 0], [1, 3], [2, 2]])  # tie: B_1
    assert view.variable_groups[added[0]] == "place.target"


def test_a_domain_without_a_target_object_gets_no_view_and_the_option_cannot_run_there():
    names = ("obj.held", "obj.parent")
    view = with_target_view(tiny_domain(np.zeros((2, 2)), names), {"place": ("B_1",)}, ("distance",))
    assert view.variable_names == names
    option = Option("place", names, {(1.0, -1.0)}, {(1.0, -1.0): 0}, {(0.0, 1.0)})
    portable, _ = apply_portable([option], {"place": names}, {"place": ("B_1",)}, ("distance",), [[option]])
    assert missing_variables(portable[0], view.variable_names) == target_variables("place", ("distance",))


def burner_option(policy: dict[tuple, int], names=NAMES) -> Option:
    return Option("place", names, set(policy), policy, {(0, 1, 1, 0, 3, 1)[: len(names)]})


def test_pooled_policy_votes_over_domains_on_the_portable_state():
    onto = ("obj.held", *target_variables("place", ("distance", "bearing")))
    first = burner_option({(1, -1, 2, 0, 3, 1): 2, (1, -1, 4, 1, 3, 3): 0})
    second = burner_option({(1, -1, 5, 0, 2, 0): 1, (1, -1, 3, 1, 4, 2): 0})  # B_2 nearer, then B_1
    third_names = ("obj.held", "obj.parent", "B_1.distance", "B_1.bearing")
    third = burner_option({(1, -1, 2, 0): 1}, third_names)
    policy = pooled_policy([first, second, third], onto, ("B_1", "B_2"), ("distance", "bearing"))
    # nearest target at distance 2, bearing 0: B_1 in the first (action 2), B_2 in the second and B_1 in
    # the third, which has one burner (action 1 twice): the majority is 1
    assert policy[(1.0, 2.0, 0.0)] == 1
    assert policy[(1.0, 3.0, 3.0)] == 0  # the first's B_2 (B_1 is farther)
    assert policy[(1.0, 3.0, 1.0)] == 0  # the second's B_1
    assert set(policy) == {(1.0, 2.0, 0.0), (1.0, 3.0, 1.0), (1.0, 3.0, 3.0)}
    tie = pooled_policy(
        [first, burner_option({(1, -1, 2, 0, 3, 1): 1})], onto, ("B_1", "B_2"), ("distance", "bearing")
    )
    assert tie[(1.0, 2.0, 0.0)] == 1  # one vote each: the lowest action


def test_apply_portable_keeps_sets_over_phi_and_gives_untargeted_options_a_pooled_phi_policy():
    phi = ("obj.held", "obj.parent")
    first = burner_option({(1, -1, 2, 0, 3, 1): 2})
    second = burner_option({(1, -1, 5, 0, 2, 0): 1, (1, -1, 6, 0, 2, 0): 1})
    portable, skipped = apply_portable(
        [first], {"place": phi}, {}, ("distance", "bearing"), [[first], [second]]
    )
    assert skipped == [] and portable[0].policy_variables == phi
    assert portable[0].policy == {(1.0, -1.0): 1}  # two votes of the second kitchen beat one of the first
    assert portable[0].initiation_set == frozenset({(1.0, -1.0)})
    targeted, _ = apply_portable([first], {"place": phi}, {"place": ("B_1", "B_2")}, ("distance",), [[first]])
    assert targeted[0].policy_variables == (*phi, "place.target.distance")
    assert targeted[0].set_variables == phi


def test_apply_portable_skips_what_apply_factoring_skips():
    option = burner_option({(1, -1, 2, 0, 3, 1): 2})
    portable, skipped = apply_portable([option], {}, {}, ("distance",), [[option]])
    assert portable == [] and [s.option for s in skipped] == ["place"]
