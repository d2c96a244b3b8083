"""Grid layout files: an atomic round trip, and errors naming the file, solvability included."""

from __future__ import annotations

import json

import pytest

from scenes.errors import InvalidLayoutError, UnsolvableLayoutError
from scenes.grid_files import load_layout, save_layout
from scenes.grid_layout import GridLayout
from scenes.grid_sampler import suite_layout


def walled_in_goal() -> dict:
    """A well-formed layout document whose goal is walled in on all four sides."""
    document = suite_layout(0, "train", 0).to_dict()
    gx, gy = document["goal"]
    walls = {tuple(w) for w in document["walls"]}
    walls |= {(gx + dx, gy + dy) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))}
    document["walls"] = [list(w) for w in walls]
    return document


def test_file_round_trip(tmp_path) -> None:
    layout = suite_layout(0, "test", 3)
    path = tmp_path / "domain.json"
    save_layout(layout, path)
    assert load_layout(path) == layout
    assert not [p for p in tmp_path.iterdir() if p.name != "domain.json"]  # no temporary left behind


def test_load_layout_names_the_file(tmp_path) -> None:
    path = tmp_path / "bad.json"
    document = suite_layout(0, "train", 0).to_dict()
    del document["goal"]
    path.write_text(json.dumps(document))
    with pytest.raises(InvalidLayoutError) as info:
        load_layout(path)
    assert str(info.value) == f"{path}: missing field 'goal'"
    with pytest.raises(OSError):
        load_layout(tmp_path / "missing.json")


def test_an_unsolvable_file_is_refused_unless_told_not_to_check(tmp_path) -> None:
    document = walled_in_goal()
    layout = GridLayout.from_dict(document)  # well formed: the layout alone cannot tell
    path = tmp_path / "walled.json"
    path.write_text(json.dumps(document))
    with pytest.raises(UnsolvableLayoutError, match=rf"^{path}: layout unsolvable: goal not reachable"):
        load_layout(path)
    assert load_layout(path, check_solvable=False) == layout
