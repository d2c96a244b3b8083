"""The hand-given agent space as φ and the policy truth of portable options (factoring.agent_space), and the
hand-frame control of the method registry: absent where no frame exists, deterministic where one does."""

from __future__ import annotations

import numpy as np
import pytest

from factoring import methods
from factoring.agent_space import (
    RoleRenamed,
    class_frame_sets,
    hand_frame_sets,
    portable_inputs,
    portable_policy_truths,
)
from factoring.domain import TransitionTable, observation_matrix
from factoring.execution import compile_options
from factoring.methods import HandFrame, TestBed, compare
from factoring.options import Option
from factoring.portable import PortableSetting, portable_options
from tests.factoring.test_portable import VARIABLES, FramedDomain, corridor_to_a_key, frame


def test_the_hand_frame_is_the_frames_portable_variables_for_every_option():
    domain, option = corridor_to_a_key()
    assert hand_frame_sets([option], frame("blue")) == {"getBlueKey": frame("blue").portable}
    # what a portable option can read of it: the flags and its own target, not the door's cell, not x
    assert portable_inputs(option, frame("blue")) == {"hasBlueKey", "blueKeyCell"}


def test_the_class_frame_keeps_every_class_level_variable_and_not_the_agents_pose():
    names = ("agent.x", "agent.rotation", "Pan.distance", "Pan.on.StoveBurner", "StoveBurner.bearing")
    option = Option("pickupPan", ("agent.x",), frozenset(), {}, frozenset())
    sets = class_frame_sets(names, {"Pan": "Pan", "StoveBurner_1": "StoveBurner"}.values(), [option])
    assert sets == {"pickupPan": frozenset({"Pan.distance", "Pan.on.StoveBurner", "StoveBurner.bearing"})}


def test_role_renaming_reads_another_colour_as_the_source_names():
    domain, _ = corridor_to_a_key()

    class Red(FramedDomain):
        def portable_frame(self):
            return frame("red")

    names = ("x", "hasRedKey", "redKeyCell", "redDoorCell")
    red = Red(
        names,
        {"x": "agent", "hasRedKey": "red", "redKeyCell": "red", "redDoorCell": "red"},
        domain.transition_table(),
        observation_matrix(domain),
        (),
        tuple(
            Option(
                "getRedKey",
                ("x", "hasRedKey", "redKeyCell", "redDoorCell"),
                o.initiation_set,
                o.policy,
                o.termination_set,
            )
            for o in domain.options()
        ),
    )
    renamed = RoleRenamed(red, frame("blue"))
    assert renamed.variable_names == VARIABLES
    assert [o.name for o in renamed.optimal_options()] == ["getBlueKey"]
    assert renamed.optimal_options()[0].variables == VARIABLES


def test_where_the_portable_inputs_keep_the_option_its_truth_reproduces_it():
    domain, option = corridor_to_a_key()
    truth = portable_policy_truths(domain, [option], [], by_role=False)["getBlueKey"]
    assert truth.kept and truth.violations == 0 and "blueKeyCell" in truth.variables  # the target is kept
    assert truth.variables <= portable_inputs(option, frame("blue"))
    made, _ = portable_options(
        [option], {"getBlueKey": truth.variables}, domain, PortableSetting(initiation="projected"), 0.9
    )
    observations = observation_matrix(domain)
    full = compile_options([option], domain.variable_names, observations)
    ported = compile_options(made, domain.variable_names, observations)
    for field in ("available", "terminates", "action"):
        assert (getattr(ported, field) == getattr(full, field)).all()


def test_where_no_portable_input_tells_two_states_apart_the_truth_says_it_is_not_kept():
    """x = 0 and x = 1 look the same to the portable inputs (key out of view) but the option acts
    differently there: no subset of the portable inputs keeps it, so the truth is the fewest-violations
    set, with the count."""
    domain, option = corridor_to_a_key()
    right = [1, 2, 2, 4, 4]
    table = TransitionTable(
        np.array([right, [0, 0, 1, 2, 4]]).T, np.full((5, 2), -1.0), np.zeros((5, 2), bool), 0
    )
    starts = sorted(option.initiation_set)
    policy = {s: (1 if s[0] == 1 else 0) for s in starts}
    acting = Option("getBlueKey", VARIABLES, option.initiation_set, policy, option.termination_set)
    odd = FramedDomain(
        VARIABLES, domain.variable_groups, table, observation_matrix(domain), (acting,), (acting,)
    )
    truth = portable_policy_truths(odd, [acting], [], by_role=False)["getBlueKey"]
    assert not truth.kept and truth.violations > 0 and truth.labelled > truth.violations
    assert "blueKeyCell" in truth.variables


def bed(with_frame: bool):
    domain, option = corridor_to_a_key()
    calls = []

    def learn(j, options, sets):
        calls.append(sets)
        return np.full(4, float(sum(len(v) for v in (sets or {}).values())))

    return TestBed(
        [domain],
        [option],
        learn,
        factor=lambda j, sets: [option],
        oracle=lambda j: {"getBlueKey": frozenset({"hasBlueKey"})},
        pool=lambda j: domain.variable_names,
        draw=lambda j, stream: np.random.default_rng([j, stream]),
        hand_frame=(lambda j: hand_frame_sets([option], frame("blue"))) if with_frame else None,
    ), calls


def test_the_hand_frame_control_is_absent_without_a_frame_and_refuses_to_run_there():
    b, _ = bed(with_frame=False)
    assert not HandFrame().applies(b)
    curves = compare(b, methods.once())
    assert "hand_frame" not in curves and "oracle" in curves
    assert "hand_frame" not in [m.name for m in methods.applicable(methods.once())]
    with pytest.raises(ValueError, match="no hand-given frame"):
        HandFrame().sets(b, 0)


def test_the_hand_frame_control_runs_where_a_frame_exists_and_is_deterministic():
    b, calls = bed(with_frame=True)
    assert "hand_frame" in [m.name for m in methods.applicable(methods.once(), ("hand_frame",))]
    first = compare(b, [HandFrame()])["hand_frame"]
    second = compare(b, [HandFrame()])["hand_frame"]
    np.testing.assert_array_equal(first, second)
    assert calls[0] == calls[1] == {"getBlueKey": frame("blue").portable}  # the frame, nothing learned
