"""Shared kitchens for the kitchen_sim tests: a stored layout and hand-made ones for visibility."""

from __future__ import annotations

from functools import lru_cache

import pytest

from kitchen_sim.domain import KitchenDomain
from kitchen_sim.dynamics import KitchenDynamics
from kitchen_sim.world import KitchenWorld
from scenes.kitchen_dataset import load_kitchen_layout
from scenes.kitchen_layout import KitchenLayout
from tests.kitchen_layouts import NORTH_COUNTER, kitchen


@lru_cache(maxsize=64)
def stored_domain(ref: str, task: str = "PanToStove") -> KitchenDomain:
    """The tabulated domain of a stored layout, once per test process (domains are immutable)."""
    return KitchenDomain.from_layout(load_kitchen_layout(ref), name=ref, task=task)


def north_counter_kitchen(microwave: bool) -> KitchenLayout:
    """A counter along the north wall; an Apple on its back row at (7, 15); the Pan at (12, 14).

    With ``microwave`` a Microwave stands on the front row right in front of the Apple, so from the
    floor south of it the Apple is hidden behind the Microwave.
    """
    return kitchen(
        counters=[NORTH_COUNTER],
        units=[("Stove", (14, 0, 2, 2), 3)],
        appliances=[("Microwave", (7, 14, 2, 1), 2)] if microwave else [],
        objects=[("Apple", (7, 15)), ("Pan", (12, 14))],
        agent=(7, 10, 0),
        name="north-counter",
    )


@pytest.fixture(scope="module")
def stored_world():
    world = KitchenWorld(load_kitchen_layout("train/0"))
    yield world
    world.close()


@pytest.fixture(scope="module")
def dynamics():
    dyn = KitchenDynamics.from_layout(load_kitchen_layout("train/0"))
    yield dyn
    dyn.close()
