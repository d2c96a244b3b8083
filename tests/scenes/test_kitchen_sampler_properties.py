"""Property tests of the kitchen layouts: sampled ones are valid or a named error, broken JSON is a named error.

- :class:`KitchenLayoutSampler` with any settings either refuses them (``ValueError`` naming
  ``min_objects``/``max_objects``) or returns a layout that passes every check the project has without
  the simulator (validation, JSON round trip, connected free floor, open appliance fronts, reachable
  pan and burner, the extra validator), or raises :class:`SamplingError`.
- A layout document broken in one of the documented ways (missing or unknown field, wrong type,
  something outside the 16x16 grid, two things on one cell) is refused with
  :class:`InvalidLayoutError` and a one-line message naming the problem; arbitrary edits never raise
  anything but a :class:`LayoutError` (``test_layout_file_properties.py``, shared with the grid).

The simulator's authoritative solvability check is exercised in ``tests/kitchen_sim``; this package
must stay importable without PyBullet.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from scenes.errors import InvalidLayoutError, LayoutError, SamplingError, UnsolvableLayoutError
from scenes.kitchen_layout import DIRECTIONS, GRID_SIZE, KitchenLayout, check_reachable
from scenes.kitchen_sampler import KitchenLayoutSampler
from tests.scenes.json_edits import Path, get, nodes, put
from tests.scenes.layout_documents import KITCHEN, assert_one_line_layout_error

PROPERTY = settings(max_examples=50, deadline=None, derandomize=True)

# ------------------------------------------------------------------------------------ sampler


def reject_islands(layout: KitchenLayout) -> None:
    if any(counter.island for counter in layout.counters):
        raise UnsolvableLayoutError("test validator: islands are not wanted")


def reject_everything(layout: KitchenLayout) -> None:
    raise InvalidLayoutError("test validator: nothing is wanted")


VALIDATORS = {None: None, "no island": reject_islands, "nothing": reject_everything}

#: Object counts: mostly a valid range, sometimes any pair (up to more objects than counters can hold).
object_counts = st.integers(1, 10).flatmap(lambda low: st.tuples(st.just(low), st.integers(low, 14)))
object_counts |= st.tuples(st.integers(-1, 10), st.integers(0, 30))
sampler_settings = st.builds(
    lambda counts, rest: {"min_objects": counts[0], "max_objects": counts[1], **rest},
    object_counts,
    st.fixed_dictionaries(
        {
            "max_attempts": st.sampled_from([st.integers(1, 6)] * 3 + [st.integers(-1, 0)]).flatmap(
                lambda s: s
            ),
            "island_probability": st.floats(-0.5, 1.5),
            "appliance_probability": st.floats(-0.5, 1.5),
            "validator": st.sampled_from([None, None, "no island", "nothing"]).map(VALIDATORS.get),
        }
    ),
)


def assert_valid_sampled(layout: KitchenLayout, sampler: KitchenLayoutSampler, name: str) -> None:
    """Every simulator-free check the project has for a sampled kitchen layout."""
    assert layout.validate() is layout and layout.name == name
    assert KitchenLayout.from_json(layout.to_json()) == layout
    check_reachable(layout)
    if sampler.validator is not None:
        sampler.validator(layout)
    free = {(x, y) for y in range(GRID_SIZE) for x in range(GRID_SIZE) if layout.is_free((x, y))}
    assert set(layout.reachable_cells()) == free  # one connected floor
    for unit in layout.units:  # every floor unit opens onto free floor
        dx, dy = DIRECTIONS[unit.facing]
        front = {(cx + dx, cy + dy) for cx, cy in unit.rect.cells()} - set(unit.rect.cells())
        assert front and front <= free
    assert sampler.min_objects <= len(layout.objects) <= sampler.max_objects
    (pan,) = (o.cell for o in layout.objects if o.type == "Pan")
    dx, dy = DIRECTIONS[layout.counter_front(layout.counter_of(pan))]
    assert (pan[0] + dx, pan[1] + dy) not in {o.cell for o in layout.objects}  # the handle's cell is empty


@PROPERTY
@given(sampler_settings, st.integers(0, 2**32 - 1), st.text(max_size=8))
def test_every_sampled_kitchen_layout_is_valid_or_a_named_error(params, seed, name):
    """Any sampler settings give a ValueError naming the bad setting, a valid layout, or a one-line
    SamplingError that names the attempts and the last problem."""
    sampler = KitchenLayoutSampler(**params)
    try:
        layout = sampler.sample(np.random.default_rng(seed), name=name)
    except SamplingError as exc:
        event("sampler ran out of attempts")
        message = str(exc)
        assert "\n" not in message and f"after {sampler.max_attempts} attempts" in message
        if sampler.validator is reject_everything:
            assert "nothing is wanted" in message
        return
    except ValueError as exc:
        event("refused settings")
        assert type(exc) is ValueError
        if sampler.max_attempts < 1:
            assert "max_attempts must be >= 1" in str(exc)
        else:
            assert not 1 <= sampler.min_objects <= sampler.max_objects
            assert "min_objects" in str(exc) and "max_objects" in str(exc)
        return
    event("sampled a layout")
    assert 1 <= sampler.min_objects <= sampler.max_objects and sampler.max_attempts >= 1
    assert sampler.validator is not reject_everything
    assert_valid_sampled(layout, sampler, name)


# --------------------------------------------------------------------------- layout documents


sampled_documents, parse = KITCHEN.documents, KITCHEN.parse


@PROPERTY
@given(sampled_documents, st.data(), st.text(min_size=1, max_size=6))
def test_an_unknown_field_is_named(doc, data, key):
    """Adding a field the format does not define, anywhere an object is, is an InvalidLayoutError naming it."""
    where = data.draw(st.sampled_from([(), *(p for p in nodes(doc) if isinstance(get(doc, p), dict))]))
    target = get(doc, where)
    if key in target:
        return
    with pytest.raises(LayoutError) as info:
        parse(put(doc, (*where, key), 1) if where else {**doc, key: 1})
    message = assert_one_line_layout_error(info.value)
    assert "unknown field" in message and repr(key) in message


def rect_paths(doc: dict) -> list[Path]:
    return [
        (kind, i, "rect")
        for kind in ("counters", "units", "counter_appliances")
        for i in range(len(doc[kind]))
    ]


@PROPERTY
@given(sampled_documents, st.data())
def test_something_outside_the_grid_is_named(doc, data):
    """Moving any counter, unit, appliance, object or the agent off the 16x16 grid is an
    InvalidLayoutError saying so (an object off the grid is 'not on a counter')."""
    off = st.integers(-6, -1) | st.integers(GRID_SIZE, GRID_SIZE + 6)
    choice = data.draw(st.sampled_from(["rect", "object", "agent"]))
    if choice == "rect":
        path = data.draw(st.sampled_from(rect_paths(doc)))
        x, y, w, h = get(doc, path)
        # Push one corner out: a negative origin or a far edge beyond the last cell.
        axis = data.draw(st.sampled_from(["x", "y"]))
        shift = data.draw(
            st.integers(-6, -1) | st.integers(GRID_SIZE - (w if axis == "x" else h) + 1, GRID_SIZE + 6)
        )
        value = [shift, y, w, h] if axis == "x" else [x, shift, w, h]
        expected = ("outside the",)
    elif choice == "object":
        path = ("objects", data.draw(st.integers(0, len(doc["objects"]) - 1)), "cell")
        value = data.draw(
            st.tuples(off, st.integers(0, GRID_SIZE - 1)) | st.tuples(st.integers(0, GRID_SIZE - 1), off)
        )
        value, expected = list(value), ("not on a counter",)
    else:
        path = ("agent", data.draw(st.sampled_from(["x", "y"])))
        value, expected = data.draw(off), ("outside the",)
    with pytest.raises(LayoutError) as info:
        parse(put(doc, path, value))
    message = assert_one_line_layout_error(info.value)
    assert any(text in message for text in expected)


@PROPERTY
@given(sampled_documents, st.data())
def test_two_things_on_one_cell_are_named(doc, data):
    """Moving a counter or unit onto another one, an object onto another object or an appliance, or the
    agent onto a counter or unit, is an InvalidLayoutError naming the overlap."""
    choice = data.draw(st.sampled_from(["rect", "object", "agent"]))
    if choice == "rect":
        floor = [p for p in rect_paths(doc) if p[0] != "counter_appliances"]
        mover, target = data.draw(st.lists(st.sampled_from(floor), min_size=2, max_size=2, unique=True))
        broken, expected = put(doc, mover, get(doc, target)), "overlaps"
    elif choice == "object":
        cells = [o["cell"] for o in doc["objects"]] + [
            [x, y]
            for a in doc["counter_appliances"]
            for x in range(a["rect"][0], a["rect"][0] + a["rect"][2])
            for y in range(a["rect"][1], a["rect"][1] + a["rect"][3])
        ]
        i = data.draw(st.integers(0, len(doc["objects"]) - 1))
        target = data.draw(st.sampled_from([c for c in cells if c != doc["objects"][i]["cell"]]))
        broken, expected = put(doc, ("objects", i, "cell"), target), "collides"
    else:
        blocked = sorted(KitchenLayout.from_dict(doc).blocked_cells())
        x, y = data.draw(st.sampled_from(blocked))
        broken, expected = put(put(doc, ("agent", "x"), x), ("agent", "y"), y), "inside"
    with pytest.raises(LayoutError) as info:
        parse(broken)
    assert expected in assert_one_line_layout_error(info.value)
