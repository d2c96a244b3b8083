"""Ground truth of φ on a stored kitchen: what pickupPan and placePan change and need."""

from __future__ import annotations

import pytest

from factoring.ground_truth import COUPLED, ground_truth
from kitchen_sim.domain import KitchenDomain
from scenes.kitchen_dataset import load_kitchen_layout
from tests.kitchen_sim.test_options import PICKUP_PAN, PLACE_PAN

PAN_HELD = {"Pan.isPickedUp", "Pan.parentReceptacle", "Pan.distance"}
"""Tied together by the rules: held <=> parentReceptacle -1 <=> distance 0.5 (camera to a held object)."""


@pytest.fixture(scope="module")
def domain():
    return KitchenDomain.from_layout(load_kitchen_layout("train/0"), name="train/0")


@pytest.fixture(scope="module")
def truths(domain):
    return ground_truth(domain)


def test_pickup_pan_changes_where_the_pan_is(truths):
    truth = truths[PICKUP_PAN]
    assert truth.effects >= {"Pan.isPickedUp", "Pan.parentReceptacle"}
    assert truth.effects == PAN_HELD
    assert truth.preconditions == PAN_HELD  # the pan must rest where the layout puts it
    assert {"agent.x", "agent.y", "agent.rotation", "Pan.visible", "Pan.bearing"} <= truth.incidental
    assert truth.completed == truth.initiable > 0


def test_place_pan_needs_the_pan_held_and_ends_the_episode_in_beta(truths):
    truth = truths[PLACE_PAN]
    assert "Pan.isPickedUp" in truth.preconditions
    assert truth.preconditions == PAN_HELD
    assert truth.evidence["Pan.isPickedUp"] == COUPLED  # nothing changes isPickedUp alone
    assert truth.effects == PAN_HELD
    assert truth.completed == truth.initiable > 0  # the put-down that ends the episode completes it


def test_other_objects_are_never_relevant(domain, truths):
    for truth in truths.values():
        assert all(name.startswith("Pan.") for name in truth.relevant)
        others = {n for n in domain.variable_names if not n.startswith(("Pan.", "agent."))}
        assert truth.incidental & others  # their distances and visibility move with the agent
