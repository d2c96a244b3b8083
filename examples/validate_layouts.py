"""Load and validate your own grid and kitchen layouts; see the one-line error each kind of mistake gets.

A layout is a JSON file. Reading one checks everything a layout must satisfy and raises a
``scenes.errors.LayoutError`` (a ``ValueError``) whose message is one line naming the file and the
problem:

- grid (``scenes.grid_files.load_layout``): the document's fields, every position inside the grid, no
  two objects on one cell, and — by breadth-first search over the same dynamics the env runs — that the
  goal can be reached (``UnsolvableLayoutError`` otherwise);
- kitchen (``scenes.kitchen_layout.load_layout_file``): the document's fields and geometry; whether the
  pan can be picked up and put on a burner is a question for the simulator,
  ``kitchen_sim.planning.check_solvable`` (PyBullet, headless).

With no arguments it writes a valid layout of each kind to ``--out`` (default: a temporary folder) as a
starting point, validates it, then breaks copies of it in typical ways and prints the error of each::

    python examples/validate_layouts.py
    python examples/validate_layouts.py --grid my_grid.json --kitchen my_kitchen.json   # exit 1 if invalid
"""

from __future__ import annotations

import argparse
import copy
import json
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

from kitchen_sim.planning import check_solvable as check_kitchen_solvable
from scenes.errors import LayoutError
from scenes.grid_files import load_layout, save_layout
from scenes.grid_sampler import suite_layout
from scenes.kitchen_dataset import load_kitchen_layout
from scenes.kitchen_layout import KitchenLayout, load_layout_file


def validate_grid(path: Path) -> str:
    layout = load_layout(path)  # structure and solvability
    return f"valid grid layout, {layout.width}x{layout.height}, colours {[p.colour for p in layout.pairs]}"


def validate_kitchen(path: Path) -> str:
    layout = load_layout_file(path)  # structure
    check_kitchen_solvable(layout)  # the pan task, in the simulator
    return f"valid kitchen layout {layout.name!r} with {len(layout.objects)} small objects"


def _doors_swapped(doc: dict) -> dict:
    """Swap the two doors: the door out of the first room now needs the key that lies behind it."""
    first, second = doc["pairs"]
    doc["pairs"] = [{**first, "door": second["door"]}, {**second, "door": first["door"]}]
    return doc


GRID_MISTAKES: dict[str, Callable[[dict], dict]] = {
    "no goal": lambda doc: {k: v for k, v in doc.items() if k != "goal"},
    "a key outside the grid": lambda doc: {
        **doc,
        "pairs": [{**doc["pairs"][0], "key": [12, 3]}, doc["pairs"][1]],
    },
    "the goal on a key": lambda doc: {**doc, "goal": doc["pairs"][1]["key"]},
    "an unknown colour": lambda doc: {
        **doc,
        "pairs": [{**doc["pairs"][0], "colour": "mauve"}, doc["pairs"][1]],
    },
    "the two doors swapped": _doors_swapped,
}
KITCHEN_MISTAKES: dict[str, Callable[[dict], dict]] = {
    "no agent": lambda doc: {k: v for k, v in doc.items() if k != "agent"},
    "an object off the grid": lambda doc: {
        **doc,
        "objects": [*doc["objects"], {"type": "Apple", "cell": [20, 3]}],
    },
    "an unknown object type": lambda doc: {
        **doc,
        "objects": [*doc["objects"], {"type": "Kettle", "cell": [5, 15]}],
    },
    "no pan": lambda doc: {**doc, "objects": [o for o in doc["objects"] if o["type"] != "Pan"]},
}


def show_mistakes(
    valid: Path, mistakes: dict[str, Callable[[dict], dict]], validate: Callable[[Path], str], folder: Path
) -> None:
    document = json.loads(valid.read_text(encoding="utf-8"))
    for name, break_it in mistakes.items():
        path = folder / f"broken-{valid.stem}-{name.replace(' ', '-')}.json"
        path.write_text(json.dumps(break_it(copy.deepcopy(document)), indent=1), encoding="utf-8")
        try:
            print(f"  {name:<26} -> unexpectedly {validate(path)}")
        except LayoutError as exc:
            print(f"  {name:<26} -> {type(exc).__name__}: {exc}")


def check(paths: dict[str, Path], validators: dict[str, Callable[[Path], str]]) -> int:
    """Validate the user's files: one line each; exit code 1 if any is invalid."""
    status = 0
    for kind, path in paths.items():
        try:
            print(f"{path}: {validators[kind](path)}")
        except LayoutError as exc:
            print(f"{kind} layout invalid: {type(exc).__name__}: {exc}")
            status = 1
    return status


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--grid", type=Path, help="a grid layout file to validate")
    parser.add_argument("--kitchen", type=Path, help="a kitchen layout file to validate")
    parser.add_argument("--out", type=Path, help="folder for the example files (default: a temporary one)")
    args = parser.parse_args(argv)
    validators = {"grid": validate_grid, "kitchen": validate_kitchen}
    given = {
        kind: path for kind, path in (("grid", args.grid), ("kitchen", args.kitchen)) if path is not None
    }
    if given:
        return check(given, validators)
    with tempfile.TemporaryDirectory() as scratch:
        folder = args.out or Path(scratch)
        folder.mkdir(parents=True, exist_ok=True)
        grid = folder / "my_grid.json"
        save_layout(suite_layout(0, "train", 0), grid)  # start from a sampled domain, edit it by hand
        kitchen = folder / "my_kitchen.json"
        layout: KitchenLayout = load_kitchen_layout("test/0")
        kitchen.write_text(layout.to_json(), encoding="utf-8")
        print(f"{grid}: {validate_grid(grid)}")
        show_mistakes(grid, GRID_MISTAKES, validate_grid, folder)
        print(f"{kitchen}: {validate_kitchen(kitchen)}")
        show_mistakes(kitchen, KITCHEN_MISTAKES, validate_kitchen, folder)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
