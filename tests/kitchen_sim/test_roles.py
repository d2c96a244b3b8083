"""Carrying factored skills from one kitchen task to another by role (kitchen_sim.tasks.roles)."""

from __future__ import annotations

from factoring.options import FactoredOption
from kitchen_sim.tasks.roles import role_map


def _option(name: str, phi: tuple[str, ...], initiation, termination, policy) -> FactoredOption:
    return FactoredOption(name, phi, frozenset(initiation), policy, frozenset(termination), phi, phi)


def test_pan_to_mug_maps_skills_types_and_receptacle_codes():
    roles = role_map("PanToStove", "MugToSink")
    assert roles.skills == {"pickupPan": "pickupMug", "placePan": "placeMug"}
    assert roles.types == {"Pan": "Mug", "Mug": "Pan", "StoveBurner": "Sink", "Sink": "StoveBurner"}
    assert roles.codes == {1: 2, 2: 1}  # StoveBurner <-> Sink in RECEPTACLE_TYPES


def test_renaming_matches_the_target_kitchens_instances():
    roles = role_map("PanToStove", "MugToSink")
    groups = {"Mug_1", "Mug_2", "Sink", "Pan", "agent"}
    assert roles.rename("Pan.visible", groups) == "Mug_1.visible"  # unsuffixed -> the first instance
    assert roles.rename("StoveBurner_1.visible", groups) == "Sink.visible"  # suffix absent -> the one sink
    assert roles.rename("Mug_2.distance", {"Pan_2"}) == "Pan_2.distance"  # the swap goes both ways
    assert (
        roles.rename("agent.x", groups) == "agent.x"
        and roles.rename("Bread.visible", groups) == "Bread.visible"
    )


def test_carry_renames_reorders_and_recodes_the_sets_and_policy():
    roles = role_map("PanToStove", "MugToSink")
    phi = ("Pan.parentReceptacle", "Pan.visible", "agent.rotation")  # canonical (sorted) order
    place = _option("placePan", phi, [(-1.0, 1.0, 0.0)], [(1.0, 1.0, 0.0)], {(-1.0, 1.0, 0.0): 4})
    carried, dropped = roles.carry([place], ["Mug.parentReceptacle", "Mug.visible", "agent.rotation"])
    assert dropped == {} and len(carried) == 1
    mug = carried[0]
    assert mug.name == "placeMug"
    assert mug.factored_state_set == ("Mug.parentReceptacle", "Mug.visible", "agent.rotation")
    assert mug.termination_set == frozenset({(2.0, 1.0, 0.0)})  # on a burner (1) -> in the sink (2)
    assert mug.initiation_set == frozenset({(-1.0, 1.0, 0.0)})  # held stays held
    assert mug.policy == {(-1.0, 1.0, 0.0): 4}


def test_carry_sorts_renamed_variables_into_canonical_order():
    roles = role_map("MugToSink", "BreadToToaster")
    phi = ("Mug.visible", "Pan.visible")  # Mug -> Bread sorts first; Pan is not renamed
    option = _option("pickupMug", phi, [(1.0, 0.0)], [(0.0, 1.0)], {(1.0, 0.0): 2})
    (bread,), _ = roles.carry([option], ["Bread.visible", "Pan.visible"])
    assert bread.factored_state_set == ("Bread.visible", "Pan.visible")
    assert bread.initiation_set == frozenset({(1.0, 0.0)}) and bread.termination_set == frozenset(
        {(0.0, 1.0)}
    )


def test_colliding_names_and_skills_without_a_role_are_left_out_with_the_reason():
    roles = role_map("PanToStove", "MugToSink")
    phi = ("StoveBurner_1.visible", "StoveBurner_2.visible")
    option = _option("placePan", phi, [(1.0, 0.0)], [(0.0, 1.0)], {(1.0, 0.0): 0})
    carried, dropped = roles.carry([option], ["Sink.visible"])
    assert carried == [] and "merges variables" in dropped["placeMug"]
    back = role_map("AppleInFridge", "PanToStove")
    assert "openFridge" not in back.skills and back.skills == {
        "pickupApple": "pickupPan",
        "placeApple": "placePan",
    }
    opener = _option("openFridge", ("Fridge.isOpen",), [(0.0,)], [(1.0,)], {(0.0,): 5})
    carried, dropped = back.carry([opener], ["StoveBurner_1.isOpen"])
    assert carried == [] and "no skill of its role" in dropped["openFridge"]
