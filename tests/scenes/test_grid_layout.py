"""Grid layouts as data: JSON round trip and one-line validation errors naming the problem."""

from __future__ import annotations

import numpy as np
import pytest

from scenes.errors import InvalidLayoutError, LayoutError, UnsolvableLayoutError
from scenes.grid_files import load_layout
from scenes.grid_layout import GridLayout, KeyDoorPair
from scenes.grid_sampler import ThreeRoomSampler, suite_layout

CORRIDOR = """
###########
#>a.A.b.B.G
###########
"""


def sampled_document() -> dict:
    return suite_layout(0, "train", 0).to_dict()


def test_json_round_trip_gives_an_equal_layout() -> None:
    rng = np.random.default_rng(5)
    sampler = ThreeRoomSampler()
    for _ in range(50):
        layout = sampler.sample(rng)
        again = GridLayout.from_json(layout.to_json())
        assert again == layout and hash(again) == hash(layout)
        assert again.to_json() == layout.to_json()


def test_ascii_round_trip() -> None:
    layout = GridLayout.from_ascii(CORRIDOR, colours=("yellow", "blue"))
    assert layout.width == 11 and layout.height == 3
    assert layout.agent_start == (1, 1) and layout.agent_direction == 0
    assert layout.pairs[0] == KeyDoorPair("yellow", (2, 1), (4, 1))
    assert layout.to_ascii() == CORRIDOR.strip()
    sampled = suite_layout(0, "train", 1)
    assert GridLayout.from_ascii(sampled.to_ascii(), sampled.colours) == sampled


@pytest.mark.parametrize(
    ("path", "message"),
    [
        (("goal",), "missing field 'goal'"),
        (("walls",), "missing field 'walls'"),
        (("width",), "missing field 'width'"),
        (("agent", "direction"), "missing field 'agent.direction'"),
        (("pairs", 1, "door"), "missing field 'pairs[1].door'"),
    ],
)
def test_missing_field_is_named(path, message) -> None:
    document = sampled_document()
    target = document
    for part in path[:-1]:
        target = target[part]
    del target[path[-1]]
    with pytest.raises(InvalidLayoutError, match=message.replace("[", r"\[").replace("]", r"\]")):
        GridLayout.from_dict(document)


def test_key_outside_the_grid_is_named() -> None:
    document = sampled_document()
    document["pairs"][0]["key"] = [12, 3]
    colour = document["pairs"][0]["colour"]
    with pytest.raises(InvalidLayoutError) as info:
        GridLayout.from_dict(document)
    assert str(info.value) == f"key '{colour}' at (12, 3) outside the 10x10 grid"


def test_overlapping_objects_are_named() -> None:
    document = sampled_document()
    document["goal"] = list(document["pairs"][1]["key"])
    x, y = document["goal"]
    with pytest.raises(InvalidLayoutError, match=rf"objects overlap at \({x}, {y}\): key '\w+' and goal"):
        GridLayout.from_dict(document)
    document = sampled_document()
    document["agent"]["position"] = [0, 0]  # a corner wall cell
    with pytest.raises(InvalidLayoutError, match=r"objects overlap at \(0, 0\): agent start and wall"):
        GridLayout.from_dict(document)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.update(width="ten"), "field 'width' must be an integer, got 'ten'"),
        (lambda d: d.update(goal=[1, 2, 3]), "field 'goal' must be a position [x, y] of two integers"),
        (lambda d: d["pairs"][0].update(colour="pink"), "unknown colour 'pink'"),
        (lambda d: d["pairs"][1].update(colour=d["pairs"][0]["colour"]), "pair colours must differ"),
        (lambda d: d["agent"].update(direction=5), "agent direction 5 is not one of 0 east"),
        (lambda d: d.update(pairs=d["pairs"][:1]), "exactly two key-door pairs, got 1"),
        (lambda d: d.update(walls="all"), "field 'walls' must be a list"),
        (lambda d: d["walls"].append(d["walls"][0]), "listed twice"),
        (lambda d: d.update(format="kitchen"), "field 'format' is 'kitchen'"),
        (lambda d: d.update(version=7), "unsupported grid layout version 7"),
    ],
)
def test_malformed_fields_are_named(edit, message) -> None:
    document = sampled_document()
    edit(document)
    with pytest.raises(InvalidLayoutError) as info:
        GridLayout.from_dict(document)
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def test_not_json_and_not_an_object() -> None:
    with pytest.raises(InvalidLayoutError, match="not valid JSON"):
        GridLayout.from_json("{walls: ")
    with pytest.raises(InvalidLayoutError, match="must be a JSON object, got list"):
        GridLayout.from_json("[1, 2]")


def test_errors_are_value_errors() -> None:
    # The CLI turns ValueError into one line + exit 2; every layout error must be one.
    for cls in (InvalidLayoutError, UnsolvableLayoutError):
        assert issubclass(cls, LayoutError) and issubclass(cls, ValueError)


def test_ascii_errors() -> None:
    with pytest.raises(InvalidLayoutError, match="no goal"):
        GridLayout.from_ascii("#>aAbB.#")
    with pytest.raises(InvalidLayoutError, match="unknown ASCII layout character 'x' at \\(1, 0\\)"):
        GridLayout.from_ascii("#x>aAbBG")


@pytest.mark.parametrize("version", [True, 1.0, "1"])
def test_a_version_that_only_equals_one_is_refused(version):
    document = suite_layout(0, "train", 0).to_dict()
    document["version"] = version
    with pytest.raises(InvalidLayoutError, match="unsupported grid layout version"):
        GridLayout.from_dict(document)


@pytest.mark.parametrize(
    "text,message",
    [
        ("[" * 100_000 + "]" * 100_000, "nested deeper than 64 levels"),
        ('{"goal": [1, 1], "goal": [2, 2]}', "duplicate key 'goal'"),
        ('{"width": Infinity}', "Infinity is not a JSON number"),
    ],
)
def test_json_the_standard_parser_would_mishandle_is_one_layout_error(tmp_path, text, message) -> None:
    with pytest.raises(InvalidLayoutError, match=message):
        GridLayout.from_json(text)
    path = tmp_path / "odd.json"
    path.write_text(text)
    with pytest.raises(InvalidLayoutError, match=rf"odd\.json: .*{message}"):
        load_layout(path)


def test_an_endless_grid_layout_file_is_refused_after_the_size_cap() -> None:
    with pytest.raises(InvalidLayoutError, match="/dev/zero: cannot read grid layout .*larger than 4 MB"):
        load_layout("/dev/zero")
