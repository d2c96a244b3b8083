"""Ground truth of φ on grid domains: keys and doors, global state and local views."""

from __future__ import annotations

import pytest

from factoring.ground_truth import ground_truth
from minigrid_like.domain import GridDomain
from minigrid_like.options import task_names
from scenes.grid_sampler import sample_suite


def front_cell(k: int) -> str:
    """The view cell just ahead of the agent (the agent sits bottom-centre of the k x k view)."""
    return f"v{(k - 2) * k + k // 2 + 1}"


@pytest.fixture(scope="module")
def layouts():
    return sample_suite(0).train[:3]


def expected_flags(colour_a: str, colour_b: str) -> dict[str, tuple[set[str], set[str]]]:
    """Per option in task order: (effects, preconditions) over the key-door flags (task-ordered I)."""
    a, b = colour_a.capitalize(), colour_b.capitalize()
    get_a, open_a, get_b, open_b = task_names(colour_a, colour_b)
    return {
        get_a: ({f"has{a}Key"}, {f"has{a}Key"}),
        open_a: ({f"{colour_a}DoorOpen"}, {f"has{a}Key", f"{colour_a}DoorOpen"}),
        # key B lies behind door A, so door A must be open; and the key not yet taken
        get_b: ({f"has{b}Key"}, {f"{colour_a}DoorOpen", f"has{b}Key"}),
        open_b: ({f"{colour_b}DoorOpen"}, {f"has{b}Key", f"{colour_b}DoorOpen"}),
    }


def test_global_state_keys_and_doors(layouts):
    for layout in layouts:
        domain = GridDomain(layout)
        truths = ground_truth(domain)
        for name, (effects, preconditions) in expected_flags(*domain.colours).items():
            truth = truths[name]
            assert truth.effects == effects, name
            assert truth.preconditions == preconditions, name
            # a one-column room leaves x unchanged by every execution in it: neither effect nor incidental
            assert {"y", "direction"} <= truth.incidental <= {"x", "y", "direction"}, name
            assert truth.completed == truth.initiable > 0, name


@pytest.mark.parametrize("k", [3, 5])
def test_local_view_cells_are_incidental_except_the_opened_door_ahead(layouts, k):
    view = {f"v{i}" for i in range(1, k * k + 1)}
    for layout in layouts:
        domain = GridDomain(layout, view_size=k)
        truths = ground_truth(domain)
        flags = ground_truth(GridDomain(layout))
        for name, (effects, preconditions) in expected_flags(*domain.colours).items():
            truth = truths[name]
            assert truth.effects - view == effects, name
            assert truth.preconditions == preconditions == flags[name].preconditions, name
            assert not truth.preconditions & view, name
            assert truth.incidental & view, name
            if name.startswith("open"):
                # every completed execution ends facing the door it opened: locked -> open door ahead
                assert truth.effects & view == {front_cell(k)}, name
            else:
                assert truth.effects & view <= {front_cell(k)}, name


def test_get_key_effects_with_a_5x5_view_match_the_brief_example():
    domain = GridDomain(sample_suite(0).train[0], view_size=5)
    colour_a, colour_b = domain.colours
    truths = ground_truth(domain)
    get_a, open_a, _, _ = task_names(colour_a, colour_b)
    assert truths[get_a].effects >= {f"has{colour_a.capitalize()}Key"}
    assert f"{colour_a}DoorOpen" in truths[open_a].effects
    assert f"has{colour_a.capitalize()}Key" in truths[open_a].preconditions
