"""`kitchen run --policy-inputs portable` (the default): placePan's targets from the logs, its target view."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from factored_skills.experiments.args import config_of
from factored_skills.experiments.kitchen.evaluation import evaluated_views, transferred_options
from factored_skills.experiments.kitchen.settings import EvalUnit, KitchenArgs, kitchen_domain
from factored_skills.experiments.kitchen.training import train_seed
from factoring.domain import observation_matrix
from factoring.execution import compiled_outcomes
from factoring.ground_truth import completable
from factoring.options import missing_variables

PORTABLE = replace(
    KitchenArgs(),
    policy_inputs="portable",
    variables="instance",
    train_layouts=2,
    train_starts=2,
    train_episodes=20,
    seeds=1,
)
LIFTED = replace(PORTABLE, variables="lifted")


def test_the_defaults_are_portable_inputs_over_lifted_variables_and_always_recorded():
    assert KitchenArgs().policy_inputs == "portable" and KitchenArgs().variables == "lifted"
    config = config_of(KitchenArgs())
    assert config["policy_inputs"] == "portable" and config["variables"] == "lifted"
    assert config_of(PORTABLE)["variables"] == "instance"


def test_place_pan_targets_are_the_burners_and_pick_up_pan_has_none():
    training = train_seed(PORTABLE, 0)
    assert len(training.policy_targets) == 2
    for targets in training.policy_targets:
        assert targets["pickupPan"] == []  # it ends with the pan held: parentReceptacle -1 names nothing
        assert targets["placePan"] and all(name.startswith("StoveBurner_") for name in targets["placePan"])
    assert train_seed(replace(PORTABLE, policy_inputs="phi"), 0).policy_targets == []


def test_with_lifted_variables_place_pan_targets_the_burner_class():
    for targets in train_seed(LIFTED, 0).policy_targets:
        assert targets["pickupPan"] == [] and targets["placePan"] == ["StoveBurner"]


def completion_from_held_states(args: KitchenArgs, unit: EvalUnit, test_ref: str) -> float:
    """Share of the test kitchen's pan-held states from which the transferred placePan completes."""
    source = kitchen_domain(unit.source_ref, args)
    test = kitchen_domain(test_ref, args)
    options, _ = transferred_options(
        args, test, source, unit.factored_sets[-1], len(unit.factored_sets) - 1, unit
    )
    view = evaluated_views(args, [test], unit, len(unit.factored_sets) - 1)[0]
    place = [o for o in options if o.name == "placePan"]
    assert not missing_variables(place[0], view.variable_names)
    observations = observation_matrix(view)
    compiled, outcomes = compiled_outcomes(
        place, view.variable_names, observations, view.transition_table(), 0.9
    )
    held = observations[:, list(view.variable_names).index("Pan.isPickedUp")] == 1
    done = completable(compiled.available, compiled.terminates, outcomes.end)[0]
    return float((done & held).sum() / held.sum())


def test_the_target_view_lets_place_pan_reach_a_burner_in_a_held_out_kitchen():
    training = train_seed(PORTABLE, 0)
    unit = EvalUnit.of(training, 0, "test/2", [0])
    portable = completion_from_held_states(PORTABLE, unit, "test/2")
    projected = completion_from_held_states(replace(PORTABLE, policy_inputs="phi"), unit, "test/2")
    assert portable > 0.3 and portable > projected + 0.2
    assert np.isfinite(portable)
