"""Portable options: their variables, the target-in-view gate, and the mapping by role."""

from __future__ import annotations

import pytest

from factoring.options import FactoredOption, FactoringSkip, Option
from factoring.portable import PortableFrame, PortableSetting, effects, portable_option, portable_options

VARIABLES = ("x", "hasBlueKey", "blueKeyCell", "blueDoorCell")
HIDDEN = 0


def blue_key_option() -> Option:
    """getBlueKey over an absolute x, the key flag and where key and door sit in view (0 = not in view)."""
    initiation = {(x, 0, cell, door) for x in range(3) for cell in (0, 1, 2) for door in (0, 5)}
    termination = {(x, 1, -1, door) for x in range(3) for door in (0, 5)}
    policy = {state: (3 if state[2] == 2 else 2) for state in initiation}
    return Option("getBlueKey", VARIABLES, frozenset(initiation), policy, frozenset(termination))


def frame(colour: str) -> PortableFrame:
    return PortableFrame(
        portable=frozenset({f"has{colour.capitalize()}Key", f"{colour}KeyCell", f"{colour}DoorCell"}),
        egocentric={f"{colour}KeyCell": f"has{colour.capitalize()}Key", f"{colour}DoorCell": "doorOpen"},
        unseen=frozenset({HIDDEN, -1}),
        roles={
            f"has{colour.capitalize()}Key": "hasKeyB",
            f"{colour}KeyCell": "keyBCell",
            f"{colour}DoorCell": "doorBCell",
            f"get{colour.capitalize()}Key": "getKeyB",
        },
    )


def test_effects_are_the_variables_set_from_one_value_to_another():
    assert effects(blue_key_option()) == ("hasBlueKey",)


def test_portable_option_keeps_portable_variables_and_only_its_target_among_egocentric_ones():
    made = portable_option(blue_key_option(), frozenset(VARIABLES), frame("blue"), "projected")
    assert isinstance(made, FactoredOption)
    assert made.factored_state_set == ("blueKeyCell", "hasBlueKey")  # not x, not the door's cell
    assert made.policy_variables == made.factored_state_set
    assert made.initiation_set == {(0, 0), (1, 0), (2, 0)}
    assert made.termination_set == {(-1, 1)}
    assert made.policy[(2, 0)] == 3 and made.policy[(1, 0)] == 2


def test_gate_keeps_only_initiation_states_with_the_target_in_view():
    made = portable_option(blue_key_option(), frozenset(VARIABLES), frame("blue"), "gate")
    assert isinstance(made, FactoredOption)
    assert made.initiation_set == {(1, 0), (2, 0)}


def test_no_target_in_phi_is_a_skip():
    made = portable_option(blue_key_option(), frozenset({"x", "hasBlueKey"}), frame("blue"))
    assert isinstance(made, FactoringSkip) and made.reason.startswith("no target")


def test_mapping_by_role_renames_the_option_for_another_colour():
    phi = {"getBlueKey": frozenset(VARIABLES)}
    by_name, _ = portable_options([blue_key_option()], phi, frame("blue"), frame("red"), PortableSetting())
    by_role, skips = portable_options(
        [blue_key_option()], phi, frame("blue"), frame("red"), PortableSetting(mapping="role")
    )
    assert not skips
    assert by_name[0].name == "getBlueKey" and by_name[0].factored_state_set == ("blueKeyCell", "hasBlueKey")
    assert by_role[0].name == "getRedKey"
    assert by_role[0].factored_state_set == ("hasRedKey", "redKeyCell")
    # the order of the variables changed, so every state's values are reordered with them
    assert by_role[0].initiation_set == {(0, 1), (0, 2)}
    assert by_role[0].policy[(0, 2)] == 3


def test_options_without_phi_are_skipped_and_bad_settings_fail():
    options, skips = portable_options([blue_key_option()], {}, frame("blue"), frame("blue"), PortableSetting())
    assert options == [] and skips[0].reason.startswith("no factored state set")
    with pytest.raises(ValueError, match="initiation"):
        PortableSetting(initiation="classifier")  # type: ignore[arg-type]
