"""Regenerate the 30 stored kitchen layouts: ``python -m kitchen_sim.regenerate_layouts [--check]``.

Samples the 20 train / 10 test split from the manifest's seed with :class:`scenes.kitchen_sampler.
KitchenLayoutSampler`, validating every candidate with the simulator
(:func:`kitchen_sim.planning.check_solvable`), writes ``scenes/data/kitchen/v1``, then plans every
task on every layout and writes which layouts host which task (``tasks.json``,
:mod:`kitchen_sim.tasks.hosting`). With ``--check`` nothing is written: the exit code is 1 if the
regenerated layouts or task splits differ from the stored ones.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from kitchen_sim.planning import check_solvable
from kitchen_sim.tasks.hosting import task_splits
from scenes.errors import InvalidLayoutError
from scenes.kitchen_dataset import (
    CURRENT_VERSION,
    DEFAULT_SEED,
    generate_kitchen_layouts,
    kitchen_layout_path,
    kitchen_task_splits,
    write_kitchen_layouts,
    write_kitchen_task_splits,
)

__all__ = ["main", "regenerate"]


def regenerate(seed: int = DEFAULT_SEED):
    """The split as the generator makes it now (simulator-validated), without writing it."""
    return generate_kitchen_layouts(seed, validator=check_solvable)


def stored_differences(layouts, version: str = CURRENT_VERSION) -> list[str]:
    """Names of stored layout files whose text differs from ``layouts`` (or that are missing)."""
    different = []
    for split, items in layouts.items():
        for i, layout in enumerate(items):
            path = kitchen_layout_path(split, i, version)
            if not path.exists() or path.read_text(encoding="utf-8") != layout.to_json():
                different.append(f"{split}/{i:02d}")
    return different


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m kitchen_sim.regenerate_layouts", description=__doc__)
    parser.add_argument("--seed", type=int, default=DEFAULT_SEED)
    parser.add_argument("--check", action="store_true", help="compare with the stored files, write nothing")
    args = parser.parse_args(argv)
    layouts = regenerate(args.seed)
    if args.check:
        different = stored_differences(layouts)
        if not different:
            try:
                stored = kitchen_task_splits()
            except InvalidLayoutError:
                stored = None
            if stored != task_splits():
                different = ["tasks.json"]
        print("stored layouts are up to date" if not different else f"differ: {', '.join(different)}")
        return 1 if different else 0
    folder = write_kitchen_layouts(layouts, args.seed)
    print(f"wrote {sum(len(v) for v in layouts.values())} layouts and the manifest to {folder}")
    print(f"wrote {write_kitchen_task_splits(task_splits())}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
