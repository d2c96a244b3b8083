"""Run ``factored-skills kitchen run`` on another set of 30 kitchens, e.g. a freshly sampled one.

    python -m kitchen_sim.regenerate_layouts --seed 7 --out /tmp/fresh7
    python benchmarks/kitchen_on_layouts.py /tmp/fresh7 --preset quick --policy-inputs portable --out /tmp/k7

The first argument is a folder written by ``kitchen_sim.regenerate_layouts`` (it holds ``v1/``); the rest
are ``kitchen run``'s own flags. The experiment reads its kitchens through
:data:`scenes.kitchen_dataset.DATA_ROOT`, so this points that root at the folder for this process (and
the pool workers it forks) — the shipped layouts are neither read nor written. Issue 13 measures the
kitchen's transfer on such a set to see that a result is not a property of the 30 stored kitchens.
"""

from __future__ import annotations

import sys
from pathlib import Path

import scenes.kitchen_dataset as dataset
from factored_skills.cli import main


def run(argv: list[str]) -> int:
    """Point the dataset root at ``argv[0]`` and run ``kitchen run`` with the remaining flags."""
    if not argv or argv[0].startswith("-"):
        print("error: usage: kitchen_on_layouts.py LAYOUT_FOLDER [kitchen run flags]", file=sys.stderr)
        return 2
    root = Path(argv[0])
    if not (root / dataset.CURRENT_VERSION / "manifest.json").is_file():
        manifest = f"{dataset.CURRENT_VERSION}/manifest.json"
        print(f"error: {root}: no {manifest} (write it with kitchen_sim.regenerate_layouts)", file=sys.stderr)
        return 2
    dataset.DATA_ROOT = root.resolve()
    return main(["kitchen", "run", *argv[1:]]) or 0


if __name__ == "__main__":
    sys.exit(run(sys.argv[1:]))
