"""Ground truth of φ on hand-checked toy domains: effects, incidental changes, the intervention tiers."""

from __future__ import annotations

import numpy as np
import pytest

from factoring.domain import TabularDomain, TransitionTable
from factoring.ground_truth import COUPLED, EXACT, INCIDENTAL, GroundTruth, ground_truth
from factoring.options import Option
from tests.factoring.toy_domains import corridor


def chain(
    names: tuple[str, ...],
    rows: dict[str, tuple[int, ...]],
    moves: dict[str, str],
    start: tuple[str, ...],
    goal: str,
    ends_episode: tuple[str, ...] = (),
) -> TabularDomain:
    """A one-action domain over named latent states: ``moves[a] = b`` steps a to b (others stay put).

    The option ``o`` starts in ``start`` (its policy has the action there), ends in ``goal``'s
    observation; a move out of a state of ``ends_episode`` ends the episode.
    """
    labels = list(rows)
    index = {label: i for i, label in enumerate(labels)}
    next_state = np.array([[index[moves.get(label, label)]] for label in labels])
    done = np.array([[label in ends_episode] for label in labels])
    table = TransitionTable(next_state, np.full(next_state.shape, -1.0), done, 0)
    option = Option(
        name="o",
        variables=names,
        initiation_set=frozenset(rows[s] for s in start),
        policy={rows[s]: 0 for s in start},
        termination_set=frozenset({rows[goal]}),
    )
    return TabularDomain(
        variable_names=names,
        variable_groups={n: "g" for n in names},
        transitions=table,
        observations=np.array([rows[label] for label in labels]),
        domain_optimal_options=(option,),
    )


def test_corridor_get_key_changes_the_key_and_needs_it_missing():
    truth = ground_truth(corridor())["getRedKey"]
    assert truth.effects == {"hasRedKey"}
    assert truth.incidental == {"x"}  # from x = 1 the key is picked up without moving
    assert truth.preconditions == {"hasRedKey"}  # initiable only without the key
    assert truth.evidence == {"hasRedKey": EXACT}
    assert truth.relevant == {"hasRedKey"}
    assert (truth.initiable, truth.completed) == (3, 3)  # x = 0, 1, 2 before the door


def test_corridor_open_door_needs_the_key():
    truth = ground_truth(corridor())["openRedDoor"]
    assert truth.effects == {"redDoorOpen"}
    assert truth.incidental == {"x"}
    assert truth.preconditions == {"hasRedKey", "redDoorOpen"}
    assert truth.evidence == {"hasRedKey": EXACT, "redDoorOpen": EXACT}


def test_constant_variables_are_never_effects_or_preconditions():
    truths = ground_truth(corridor(extras={"lamp": 3}))
    for truth in truths.values():
        assert "lamp" not in truth.effects | truth.incidental | truth.preconditions


def test_variable_order_does_not_matter():
    plain = ground_truth(corridor())
    permuted = ground_truth(corridor(order=["redDoorOpen", "x", "hasRedKey"], extras={}))
    assert plain == permuted


def test_incidental_tier_when_no_state_differs_in_the_variable_alone():
    # A -> B -> G completes (pos moves from A, not from B: incidental). C has flag = 1 and sits elsewhere:
    # no state differs from A or B in flag alone, but C differs in flag and pos only.
    names = ("pos", "flag", "goal")
    rows = {"A": (0, 0, 0), "B": (1, 0, 0), "G": (1, 0, 1), "C": (2, 1, 0)}
    domain = chain(names, rows, {"A": "B", "B": "G"}, start=("A", "B"), goal="G")
    truth = ground_truth(domain)["o"]
    assert truth.effects == {"goal"} and truth.incidental == {"pos"}
    assert truth.evidence == {"flag": INCIDENTAL, "goal": EXACT}  # goal: B and G differ in it alone


def test_coupled_variables_are_blamed_together():
    # Picking the key up sets hasKey and keyAt together; nothing separates them.
    names = ("pos", "hasKey", "keyAt")
    rows = {"A": (0, 0, 5), "B": (1, 0, 5), "G": (1, 1, -1), "H": (0, 1, -1)}
    domain = chain(names, rows, {"A": "B", "B": "G"}, start=("A", "B"), goal="G")
    truth = ground_truth(domain)["o"]
    assert truth.effects == {"hasKey", "keyAt"}
    assert truth.evidence == {"hasKey": COUPLED, "keyAt": COUPLED}


def test_a_passenger_of_a_cause_that_changes_alone_is_not_blamed():
    # b only ever changes together with a, but a changing alone (P) already stops the option: b is a
    # passenger (like blueDoorOpen for getBlueKey, which cannot open without the blue key taken).
    names = ("pos", "a", "b", "g")
    rows = {"A": (0, 0, 0, 0), "B": (1, 0, 0, 0), "G": (1, 0, 0, 1), "P": (0, 1, 0, 0), "Q": (0, 1, 1, 0)}
    domain = chain(names, rows, {"A": "B", "B": "G"}, start=("A", "B"), goal="G")
    truth = ground_truth(domain)["o"]
    assert truth.evidence == {"a": EXACT, "g": EXACT}
    assert "b" not in truth.relevant


def test_reaching_beta_on_the_step_that_ends_the_episode_is_a_completion():
    names = ("pos", "done")
    rows = {"A": (0, 0), "B": (1, 0), "G": (1, 1)}
    domain = chain(names, rows, {"A": "B", "B": "G"}, start=("A", "B"), goal="G", ends_episode=("B",))
    truth = ground_truth(domain)["o"]
    assert truth.completed == 2
    assert truth.effects == {"done"} and truth.incidental == {"pos"}


def test_stuck_and_goal_ending_executions_are_not_completions():
    names = ("pos", "done")
    rows = {"A": (0, 0), "B": (1, 0), "G": (1, 1), "X": (2, 0)}
    # From B the episode ends in X, outside beta; from A the option walks into B and then X.
    domain = chain(names, rows, {"A": "B", "B": "X"}, start=("A", "B"), goal="G", ends_episode=("B",))
    truth = ground_truth(domain)["o"]
    assert (truth.initiable, truth.completed) == (2, 0)
    assert truth == GroundTruth("o", frozenset(), frozenset(), frozenset(), 2, 0)


def test_explicit_options_and_an_option_not_executable_here():
    domain = corridor()
    stranger = Option("getBlueKey", ("x", "hasBlueKey"), frozenset({(0, 0)}), {(0, 0): 1}, frozenset())
    truths = ground_truth(domain, [*domain.optimal_options(), stranger])
    assert truths["getBlueKey"] == GroundTruth("getBlueKey", frozenset(), frozenset(), frozenset())
    assert truths["getRedKey"] == ground_truth(domain)["getRedKey"]


def test_as_dict_is_sorted_plain_data():
    data = ground_truth(corridor())["openRedDoor"].as_dict()
    assert data["preconditions"] == ["hasRedKey", "redDoorOpen"]
    assert data["relevant"] == ["hasRedKey", "redDoorOpen"]
    assert data["evidence"] == {"hasRedKey": "exact", "redDoorOpen": "exact"}


def test_a_domain_with_noisy_observations_is_refused():
    base = corridor()
    noisy = TabularDomain(
        variable_names=base.variable_names,
        variable_groups=base.variable_groups,
        transitions=base.transitions,
        observations=None,
        observe_fn=lambda state, rng: base.observations[state] + rng.normal(),
    )
    with pytest.raises(ValueError, match="not a function of its latent state"):
        ground_truth(noisy, base.optimal_options())
