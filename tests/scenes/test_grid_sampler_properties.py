"""Property tests of the grid layouts: sampled ones are valid or a named error, broken JSON is a named error.

- :class:`ThreeRoomSampler` with any settings either refuses them at construction (``ValueError`` naming
  the setting) or, per draw, returns a layout that passes every check the project has (three-room
  structure, JSON and ASCII round trips, breadth-first solvability), or raises :class:`SamplingError`.
- A layout document broken in one of the documented ways (missing field, wrong type, position outside
  the grid, two objects on one cell) is refused with :class:`InvalidLayoutError` and a one-line message
  that names the problem; arbitrary edits never raise anything but a :class:`LayoutError` (that test,
  shared with the kitchen layouts, is in ``test_layout_file_properties.py``).

Sizes are plain ``int``, the type the sampler documents: a ``numpy`` integer width passes the sampler's
checks but makes ``sample`` raise the layout's InvalidLayoutError, so it is left out here.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from scenes.errors import LayoutError, SamplingError
from scenes.grid_layout import COLOURS, GridLayout
from scenes.grid_rules import GOAL_REWARD, GridRules, check_solvable, shortest_plan
from scenes.grid_sampler import ThreeRoomSampler
from tests.scenes.json_edits import Path, get, put
from tests.scenes.layout_documents import GRID, assert_one_line_layout_error

PROPERTY = settings(max_examples=60, deadline=None, derandomize=True)

# ------------------------------------------------------------------------------------ sampler

sizes = st.integers(7, 12).flatmap(lambda w: st.tuples(st.just(w), st.integers(3 if w >= 8 else 4, 8)))
valid_settings = st.builds(
    lambda size, palette, attempts: {
        "width": size[0],
        "height": size[1],
        "palette": palette,
        "max_attempts": attempts,
    },
    sizes,
    st.permutations(COLOURS).flatmap(lambda c: st.integers(2, 6).map(lambda k: tuple(c[:k]))),
    st.integers(1, 6),
)
#: The smallest grid with two colours has only 16 distinct layouts, so drawing many of them, each
#: excluding the ones before, runs the sampler out of attempts.
tiny_settings = st.builds(
    lambda palette, attempts: {"width": 8, "height": 3, "palette": palette, "max_attempts": attempts},
    st.permutations(COLOURS).map(lambda c: tuple(c[:2])),
    st.integers(1, 3),
)
bad_values = {
    "width": st.integers(0, 6),
    "height": st.integers(-1, 2),
    "palette": st.lists(st.sampled_from([*COLOURS, "pink", "Red"]), max_size=4)
    .map(tuple)
    .filter(lambda p: len(p) < 2 or len(set(p)) < len(p) or not set(p) <= set(COLOURS)),
    "max_attempts": st.integers(-2, 0),
}
broken_settings = st.tuples(valid_settings, st.sampled_from(sorted(bad_values))).flatmap(
    lambda pair: bad_values[pair[1]].map(lambda bad: {**pair[0], pair[1]: bad})
)
#: Valid settings, the tiny grid, settings with one value out of range, and the 7x3 grid, whose first
#: room could only have one cell.
sampler_settings = (
    valid_settings
    | tiny_settings
    | broken_settings
    | st.just({"width": 7, "height": 3, "palette": ("red", "blue"), "max_attempts": 3})
)


def settings_are_valid(width: int, height: int, palette: tuple[str, ...], max_attempts: int) -> bool:
    """The documented rules: >= 2 distinct known colours, >= 1 attempt, and room for three rooms with a
    two-cell first room (7 columns need 2 interior rows, 8 or more columns need 1)."""
    fits = (width >= 7 and height >= 4) or (width >= 8 and height == 3)
    colours_ok = len(palette) >= 2 and len(set(palette)) == len(palette) and set(palette) <= set(COLOURS)
    return fits and colours_ok and max_attempts >= 1


def three_rooms(layout: GridLayout) -> None:
    """The §4.1 structure: outer walls, two inner wall columns each open only at its door, rooms in a
    row with key A and the agent in room 1, key B in room 2, the goal in room 3. (Unlike the helper in
    test_grid_sampler.py this also holds for height 3, where an inner wall is just its door.)"""
    w, h = layout.width, layout.height
    door_a, door_b = layout.pairs[0].door, layout.pairs[1].door
    c1, c2 = door_a[0], door_b[0]
    border = {(x, y) for x in range(w) for y in (0, h - 1)} | {(x, y) for x in (0, w - 1) for y in range(h)}
    inner = {(c, y) for c in (c1, c2) for y in range(1, h - 1)} - {door_a, door_b}
    assert layout.walls == border | inner
    assert 2 <= c1 and c1 + 2 <= c2 <= w - 3
    assert 1 <= layout.agent_start[0] < c1 and 1 <= layout.pairs[0].key[0] < c1
    assert c1 < layout.pairs[1].key[0] < c2 < layout.goal[0]


def assert_valid_sampled(layout: GridLayout, sampler: ThreeRoomSampler) -> None:
    """Every check the project has for a sampled grid layout."""
    assert (layout.width, layout.height) == (sampler.width, sampler.height)
    assert set(layout.colours) <= set(sampler.palette) and len(set(layout.colours)) == 2
    three_rooms(layout)
    assert GridLayout.from_json(layout.to_json()) == layout  # re-validates
    assert GridLayout.from_ascii(layout.to_ascii(), layout.colours) == layout
    # The breadth-first plan really reaches the goal under the rules the env uses.
    rules = GridRules(layout)
    state = rules.initial_state()
    plan = shortest_plan(layout)
    assert plan is not None and len(plan) == check_solvable(layout)
    for action in plan:
        state, reward, done = rules.step(state, action)
    assert done and reward == GOAL_REWARD and state[:2] == layout.goal


@PROPERTY
@given(sampler_settings, st.integers(0, 2**32 - 1), st.integers(1, 40))
def test_every_sampled_grid_layout_is_valid_or_a_named_error(params, seed, draws):
    """Any sampler settings are refused with a ValueError naming them, or every draw (each excluding the
    ones before) is a valid three-room layout until the sampler raises a one-line SamplingError."""
    try:
        sampler = ThreeRoomSampler(**params)
    except ValueError as exc:
        event("refused settings")
        assert type(exc) is ValueError and not settings_are_valid(**params)
        assert any(word in str(exc) for word in ("width", "height", "palette", "max_attempts", "grid"))
        return
    assert settings_are_valid(**params)
    rng, taken = np.random.default_rng(seed), set()
    for _ in range(draws):
        try:
            layout = sampler.sample(rng, exclude=taken)
        except SamplingError as exc:
            event("sampler ran out of attempts")
            message = str(exc)
            assert "\n" not in message and f"in {sampler.max_attempts} attempts" in message
            assert "last problem: " in message
            return
        event("sampled a layout")
        assert layout not in taken
        assert_valid_sampled(layout, sampler)
        taken.add(layout)


# --------------------------------------------------------------------------- layout documents

sampled_documents, parse = GRID.documents, GRID.parse


def positions(doc: dict) -> dict[str, Path]:
    """Paths of every positioned thing of a layout document, by a readable name."""
    found = {"goal": ("goal",), "agent": ("agent", "position")}
    for i in range(len(doc["pairs"])):
        found[f"key{i}"] = ("pairs", i, "key")
        found[f"door{i}"] = ("pairs", i, "door")
    for i in range(len(doc["walls"])):
        found[f"wall{i}"] = ("walls", i)
    return found


@PROPERTY
@given(sampled_documents, st.data())
def test_a_position_outside_the_grid_is_named(doc, data):
    """Moving any key, door, goal, agent or wall outside the grid is an InvalidLayoutError saying so."""
    path = data.draw(st.sampled_from(sorted(positions(doc).values())))
    w, h = doc["width"], doc["height"]
    inside = st.tuples(st.integers(0, w - 1), st.integers(0, h - 1))
    x_out = st.integers(-5, -1) | st.integers(w, w + 5)
    y_out = st.integers(-5, -1) | st.integers(h, h + 5)
    cell = data.draw(
        st.tuples(x_out, inside.map(lambda c: c[1])) | st.tuples(inside.map(lambda c: c[0]), y_out)
    )
    with pytest.raises(LayoutError) as info:
        parse(put(doc, path, list(cell)))
    assert "outside the" in assert_one_line_layout_error(info.value)


@PROPERTY
@given(sampled_documents, st.data())
def test_two_objects_on_one_cell_are_named(doc, data):
    """Putting any positioned thing onto the cell of another is an InvalidLayoutError naming the overlap."""
    things = positions(doc)
    mover, target = data.draw(st.lists(st.sampled_from(sorted(things)), min_size=2, max_size=2, unique=True))
    broken = put(doc, things[mover], copy.deepcopy(get(doc, things[target])))
    with pytest.raises(LayoutError) as info:
        parse(broken)
    message = assert_one_line_layout_error(info.value)
    assert "overlap" in message or "listed twice" in message


@pytest.mark.parametrize("width", [257, 10**9, 10**20])
def test_an_oversized_grid_is_a_layout_error(width):
    """A width too large to tabulate is refused as bad input, never an OverflowError or MemoryError."""
    doc = ThreeRoomSampler().sample(np.random.default_rng(0)).to_dict()
    doc["width"] = width
    with pytest.raises(LayoutError, match="larger than 256x256"):
        parse(doc)
