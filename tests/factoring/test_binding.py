"""Learned binding: roles and signatures from executions, matching, the class swap and carrying."""

from __future__ import annotations

import numpy as np

from factoring.binding import (
    OBJECT,
    TARGET,
    ClassBinding,
    OptionRoles,
    carry_bound,
    match_roles,
    option_roles,
)
from factoring.options import FactoredOption

NAMES = ("agent.x", "Pan.distance", "Pan.isPickedUp", "Pan.on.CounterTop", "Pan.on.StoveBurner")
REFERENTS = {"Pan.on.CounterTop": {1.0: ("CounterTop",)}, "Pan.on.StoveBurner": {1.0: ("StoveBurner",)}}
CLASSES = frozenset({"Pan", "CounterTop", "StoveBurner"})


def roles(starts, ends):
    return option_roles(
        "o", np.array(starts, float), np.array(ends, float), NAMES, REFERENTS, ("distance",), CLASSES
    )


def test_a_place_skill_has_its_object_its_target_and_a_class_free_signature():
    found = roles([[0, 0.5, 1, 0, 0], [3, 0.5, 1, 0, 0]], [[5, 1.0, 0, 0, 1], [6, 1.5, 0, 0, 1]])
    assert (found.object_class, found.target_class) == ("Pan", "StoveBurner")
    assert found.signature == {(f"{OBJECT}.isPickedUp", 0.0), (f"{OBJECT}.on.{TARGET}", 1.0)}


def test_a_pick_up_has_no_target_and_the_agents_pose_and_egocentric_variables_are_nobodys_role():
    found = roles([[0, 2.0, 0, 1, 0], [1, 1.0, 0, 1, 0]], [[4, 0.5, 1, 0, 0], [5, 0.5, 1, 0, 0]])
    assert found.object_class == "Pan" and found.target_class is None
    assert found.signature == {(f"{OBJECT}.isPickedUp", 1.0), (f"{OBJECT}.on.CounterTop", 0.0)}


def test_a_variable_changed_in_fewer_than_half_of_the_executions_is_no_effect():
    found = roles([[0, 1, 0, 1, 0]] * 3, [[0, 1, 1, 1, 0], [0, 1, 1, 1, 0], [0, 1, 1, 0, 0]])
    assert found.signature == {(f"{OBJECT}.isPickedUp", 1.0)}


def test_carrying_renames_classes_relations_and_option_named_view_variables():
    binding = ClassBinding({"placePan": "placeMug"}, {"Pan": "Mug", "Mug": "Pan", "StoveBurner": "Sink"})
    option = FactoredOption(
        name="placePan",
        factored_state_set=("Pan.isPickedUp", "Pan.on.StoveBurner"),
        initiation_set=frozenset({(1.0, 0.0)}),
        policy={(1.0, 2.0): 4},
        termination_set=frozenset({(0.0, 1.0)}),
        policy_variables=("Pan.isPickedUp", "placePan.target.distance"),
    )
    other = FactoredOption(
        "pickupPan", ("Pan.isPickedUp",), frozenset(), {}, frozenset(), ("Pan.isPickedUp",)
    )
    carried, dropped = carry_bound([option, other], binding)
    assert dropped == {"pickupPan": "no option of the target binds to it (no matching effects)"}
    (place,) = carried
    assert place.name == "placeMug"
    assert place.factored_state_set == ("Mug.isPickedUp", "Mug.on.Sink")
    assert place.policy_variables == ("Mug.isPickedUp", "placeMug.target.distance")
    assert place.policy == {(1.0, 2.0): 4} and place.termination_set == {(0.0, 1.0)}


PICK = frozenset({(f"{OBJECT}.isPickedUp", 1.0)})
PLACE = frozenset({(f"{OBJECT}.isPickedUp", 0.0), (f"{OBJECT}.on.{TARGET}", 1.0)})


def test_matching_binds_options_by_signature_and_swaps_their_classes():
    source = [
        OptionRoles("pickupPan", "Pan", None, PICK),
        OptionRoles("placePan", "Pan", "StoveBurner", PLACE),
    ]
    target = [OptionRoles("placeMug", "Mug", "Sink", PLACE), OptionRoles("pickupMug", "Mug", None, PICK)]
    binding = match_roles(source, target)
    assert binding.options == {"pickupPan": "pickupMug", "placePan": "placeMug"}
    assert binding.classes == {"Pan": "Mug", "Mug": "Pan", "StoveBurner": "Sink", "Sink": "StoveBurner"}


def test_a_target_option_two_source_options_match_binds_neither():
    source = [OptionRoles("pickupPan", "Pan", None, PICK), OptionRoles("pickupPot", "Pot", None, PICK)]
    binding = match_roles(source, [OptionRoles("pickupMug", "Mug", None, PICK)])
    assert binding.options == {} and binding.classes == {}


def test_ties_and_disjoint_signatures_leave_an_option_unbound():
    source = [OptionRoles("pickupPan", "Pan", None, PICK)]
    tied = [OptionRoles("pickupMug", "Mug", None, PICK), OptionRoles("pickupCup", "Cup", None, PICK)]
    assert match_roles(source, tied).options == {}
    other = [OptionRoles("openFridge", "Fridge", None, frozenset({(f"{OBJECT}.isOpen", 1.0)}))]
    assert match_roles(source, other).options == {}


def test_a_match_that_would_send_one_class_to_two_or_two_to_one_is_left_unbound():
    opening = frozenset({(f"{OBJECT}.isOpen", 1.0)})
    source = [OptionRoles("pickupPan", "Pan", None, PICK), OptionRoles("openPan", "Pan", None, opening)]
    target = [OptionRoles("pickupMug", "Mug", None, PICK), OptionRoles("openFridge", "Fridge", None, opening)]
    binding = match_roles(source, target)  # openPan would send Pan to Fridge as well as to Mug
    assert binding.options == {"pickupPan": "pickupMug"} and binding.classes == {"Pan": "Mug", "Mug": "Pan"}
    source = [OptionRoles("pickupPan", "Pan", None, PICK), OptionRoles("openPot", "Pot", None, opening)]
    target = [OptionRoles("pickupMug", "Mug", None, PICK), OptionRoles("openMug", "Mug", None, opening)]
    binding = match_roles(source, target)  # openPot would send Pot to Mug, which Pan already takes
    assert binding.options == {"pickupPan": "pickupMug"}
