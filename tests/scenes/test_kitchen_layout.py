"""Kitchen layouts as data: JSON round trip, validation errors that name the problem, naming rule."""

from __future__ import annotations

import copy
import json

import pytest

from scenes.errors import InvalidLayoutError, LayoutError, UnsolvableLayoutError
from scenes.kitchen_dataset import load_kitchen_split
from scenes.kitchen_layout import KitchenLayout, check_reachable, instance_names, load_layout_file
from tests.kitchen_layouts import BOX, kitchen

SMALL = {
    "counters": [(2, 14, 14, 2)],
    "islands": [(6, 6, 2, 3)],
    "units": [("Stove", (0, 10, 2, 2), 1), ("Fridge", (0, 14, 2, 2), 1)],
    "appliances": [("Microwave", (4, 15, 2, 1), 2)],
    "objects": [("Pan", (8, 14)), ("Apple", (9, 15)), ("Apple", (6, 6))],
    "agent": (8, 11, 0),
    "name": "hand-made",
}
"""A hand-made kitchen: counter along the north wall, an island, stove and fridge along the west wall."""


def small_layout(**changes) -> KitchenLayout:
    """:data:`SMALL` with some parts replaced (by the arguments of :func:`tests.kitchen_layouts.kitchen`)."""
    return kitchen(**{**SMALL, **changes})


def test_round_trip_is_exact_for_every_stored_layout():
    for split in ("train", "test"):
        for layout in load_kitchen_split(split):
            again = KitchenLayout.from_json(layout.to_json())
            assert again == layout
            assert again.to_json() == layout.to_json()


def test_round_trip_of_a_hand_made_layout():
    layout = small_layout().validate()
    assert KitchenLayout.from_dict(json.loads(layout.to_json())) == layout


def test_geometry_helpers():
    layout = small_layout().validate()
    assert layout.burner_cells() == ((0, 10), (1, 10), (0, 11), (1, 11))
    assert (4, 15) not in layout.counter_slots(0) and (4, 14) in layout.counter_slots(0)
    assert layout.counter_front(0) == 2  # the north counter faces south
    assert layout.is_free((8, 11)) and not layout.is_free((8, 14)) and not layout.is_free((16, 3))
    assert (7, 9) in layout.reachable_cells() and (6, 6) not in layout.reachable_cells()


def test_instance_naming_rule():
    names = instance_names(small_layout())
    assert names["CounterTop"] == ["CounterTop_1", "CounterTop_2"]
    assert names["StoveBurner"] == ["StoveBurner_1", "StoveBurner_2", "StoveBurner_3", "StoveBurner_4"]
    assert names["objects"] == ["Pan", "Apple_1", "Apple_2"]  # bare when unique, numbered when several
    assert names["counter_appliances"] == ["Microwave"]
    assert names["units"] == [None, "Fridge"]


def _mutated(mutate) -> dict:
    doc = json.loads(small_layout().to_json())
    mutate(doc)
    return doc


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda d: d.pop("agent"), "missing field 'agent'"),
        (lambda d: d.update(colour="red"), "unknown field 'colour'"),
        (lambda d: d.update(version=7), "unsupported layout version 7"),
        (lambda d: d.update(format="grid"), "'format' is 'grid'"),
        (lambda d: d.update(grid_size=10), "not the supported 16 x 0.25 m"),
        (lambda d: d["objects"].append({"type": "Pan", "cell": [10, 14]}), "exactly one Pan, found 2"),
        (lambda d: d["objects"].append({"type": "Apple", "cell": [10, 10]}), "(10, 10) is not on a counter"),
        (lambda d: d["objects"].append({"type": "Apple", "cell": [8, 14]}), "collides with objects[0] (Pan)"),
        (lambda d: d["objects"].append({"type": "Toaster", "cell": [10, 14]}), "unknown type 'Toaster'"),
        (
            lambda d: d["objects"].append({"type": "Apple", "cell": [4, 15]}),
            "collides with counter_appliances[0]",
        ),
        (lambda d: d["objects"][0].update(cell=[8]), "must be [x, y]"),
        (lambda d: d["counters"].append({"rect": [14, 0, 4, 2]}), "outside the 16x16 grid"),
        (
            lambda d: d["counters"].append({"rect": [0, 10, 3, 1]}),
            "units[0] (Stove) overlaps counters[2] at cell (0, 10)",
        ),
        (lambda d: d["counters"][0].update(rect=[2, 14, 0, 2]), "both must be at least 1"),
        (lambda d: d["counters"][0].update(island="yes"), "must be true or false"),
        (lambda d: d["units"].pop(0), "exactly one Stove, found 0"),
        (lambda d: d["units"][0].update(rect=[0, 10, 3, 2]), "must be 2x2, 2x1 or 1x2"),
        (lambda d: d["units"][1].update(facing=4), "must be 0 (north), 1 (east), 2 (south) or 3 (west)"),
        (lambda d: d["units"][1].update(type="Dishwasher"), "unknown type 'Dishwasher'"),
        (lambda d: d["counter_appliances"][0].update(rect=[4, 15, 1, 1]), "has size 1x1"),
        (
            lambda d: d["counter_appliances"][0].update(rect=[0, 13, 2, 1]),
            "does not stand on a single counter",
        ),
        (lambda d: d["agent"].update(x=8, y=14), "inside counters[0]"),
        (lambda d: d["agent"].update(rotation=1.5), "agent.rotation must be an integer"),
        (lambda d: d["agent"].update(x=-1), "outside the 16x16 grid"),
    ],
)
def test_bad_documents_name_the_problem(mutate, message):
    with pytest.raises(InvalidLayoutError) as info:
        KitchenLayout.from_dict(_mutated(mutate))
    assert message in str(info.value)
    assert isinstance(info.value, ValueError)  # the CLI turns it into one line and exit 2


def test_bad_files_name_the_file(tmp_path):
    bad_json = tmp_path / "broken.json"
    bad_json.write_text('{"format": ', encoding="utf-8")
    with pytest.raises(InvalidLayoutError, match=r"broken\.json: not valid JSON: .* line 1 column 12"):
        load_layout_file(bad_json)
    wrong = tmp_path / "wrong.json"
    wrong.write_text(json.dumps(_mutated(lambda d: d.pop("units"))), encoding="utf-8")
    with pytest.raises(InvalidLayoutError, match=r"wrong\.json: layout: missing field 'units'"):
        load_layout_file(wrong)
    with pytest.raises(InvalidLayoutError, match=r"missing\.json: no such layout file"):
        load_layout_file(tmp_path / "missing.json")
    listing = tmp_path / "list.json"
    listing.write_text("[1, 2]", encoding="utf-8")
    with pytest.raises(InvalidLayoutError, match="must be a JSON object, not list"):
        load_layout_file(listing)


def test_reachability_check():
    check_reachable(small_layout())
    boxed = small_layout(counters=[*SMALL["counters"], *BOX], agent=(3, 3, 0))
    with pytest.raises(UnsolvableLayoutError, match="no reachable floor cell within 1.5 m of the Pan"):
        check_reachable(boxed)
    assert issubclass(UnsolvableLayoutError, LayoutError)


def test_layouts_are_immutable_values():
    layout = small_layout()
    assert hash(layout) == hash(copy.deepcopy(layout))
    with pytest.raises(AttributeError):
        layout.agent = layout.agent  # type: ignore[misc]


@pytest.mark.parametrize(
    "text,message",
    [
        ("[" * 100_000 + "]" * 100_000, "nested deeper than 64 levels"),
        ('{"format": 1, "format": 2}', "duplicate key 'format'"),
        ('{"agent": {"x": NaN}}', "NaN is not a JSON number"),
    ],
)
def test_files_json_loads_would_mishandle_are_one_layout_error(tmp_path, text, message):
    path = tmp_path / "odd.json"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InvalidLayoutError, match=rf"odd\.json: .*{message}"):
        load_layout_file(path)


def test_a_duplicate_key_in_a_real_layout_is_refused(tmp_path):
    text = small_layout().to_json().replace("{\n", '{\n  "name": "first",\n', 1)
    path = tmp_path / "twice.json"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InvalidLayoutError, match="duplicate key 'name'"):
        load_layout_file(path)


def test_an_endless_layout_file_is_refused_after_the_size_cap():
    with pytest.raises(InvalidLayoutError, match="/dev/zero: cannot read layout file .*larger than 4 MB"):
        load_layout_file("/dev/zero")
