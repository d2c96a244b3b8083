"""Portable options: their variables, the target-in-view gate, and the mapping by role."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from factoring.domain import TabularDomain, TransitionTable
from factoring.options import FactoredOption, FactoringSkip, Option
from factoring.portable import (
    PortableFrame,
    PortableSetting,
    carried,
    classified_initiation,
    effects,
    portable_option,
    portable_options,
)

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
    made = portable_option(blue_key_option(), frozenset(VARIABLES), frame("blue"))
    assert isinstance(made, FactoredOption)
    by_name = carried([made], frame("blue"), frame("red"), PortableSetting())
    by_role = carried([made], frame("blue"), frame("red"), PortableSetting(mapping="role"))
    assert by_name[0].name == "getBlueKey" and by_name[0].factored_state_set == ("blueKeyCell", "hasBlueKey")
    assert by_role[0].name == "getRedKey"
    assert by_role[0].factored_state_set == ("hasRedKey", "redKeyCell")
    # the order of the variables changed, so every state's values are reordered with them
    assert by_role[0].initiation_set == {(0, 1), (0, 2)}
    assert by_role[0].policy[(0, 2)] == 3


@dataclass(frozen=True, eq=False)
class FramedDomain(TabularDomain):
    """A tabular domain that states its portable frame."""

    def portable_frame(self) -> PortableFrame:
        return frame("blue")


def corridor_to_a_key() -> tuple[FramedDomain, Option]:
    """x = 0..3, the key right of x = 3; moving right from x = 2 is blocked. The key is seen two cells
    ahead (cell 2) from x = 2 and one ahead (cell 1) from x = 3; from x < 2 it is out of view (0)."""
    right = [1, 2, 2, 4, 4]
    left = [0, 0, 1, 2, 4]
    table = TransitionTable(np.array([right, left]).T, np.full((5, 2), -1.0), np.zeros((5, 2), bool), 0)
    observations = np.array([[0, 0, 0, 0], [1, 0, 0, 0], [2, 0, 2, 0], [3, 0, 1, 0], [3, 1, -1, 0]])
    groups = {"x": "agent", "hasBlueKey": "blue", "blueKeyCell": "blue", "blueDoorCell": "blue"}
    start, end = [tuple(o) for o in observations[:4]], [tuple(observations[4])]
    option = Option("getBlueKey", VARIABLES, frozenset(start), {s: 0 for s in start}, frozenset(end))
    domain = FramedDomain(VARIABLES, groups, table, observations, (option,), (option,))
    return domain, option


def test_classifier_keeps_the_projected_states_whose_executions_succeed():
    domain, option = corridor_to_a_key()
    made = portable_option(option, frozenset(VARIABLES), frame("blue"), "projected")
    assert isinstance(made, FactoredOption) and made.initiation_set == {(0, 0), (1, 0), (2, 0)}
    # from x = 0, 1 (key unseen) and x = 2 (seen, but blocked) the execution loops; from x = 3 it succeeds
    assert classified_initiation(made, domain, 0.9).initiation_set == {(1, 0)}
    gated = portable_option(option, frozenset(VARIABLES), frame("blue"), "gate")
    assert gated.initiation_set == {(1, 0), (2, 0)}  # type: ignore[union-attr]
    options, skips = portable_options(
        [option], {"getBlueKey": frozenset(VARIABLES)}, domain, PortableSetting(initiation="classifier"), 0.9
    )
    assert not skips and options[0].initiation_set == {(1, 0)}


def test_options_without_phi_are_skipped_and_bad_settings_fail():
    domain, option = corridor_to_a_key()
    options, skips = portable_options([option], {}, domain, PortableSetting(), 0.9)
    assert options == [] and skips[0].reason.startswith("no factored state set")
    with pytest.raises(ValueError, match="initiation"):
        PortableSetting(initiation="learned")  # type: ignore[arg-type]
