"""Regenerate the 30 kitchen layouts: ``python -m kitchen_sim.regenerate_layouts --out DIR [--seed N]``.

Samples the 20 train / 10 test split from a seed (the stored split's, 2022, by default) with
:class:`scenes.kitchen_sampler.KitchenLayoutSampler`, validating every candidate with the simulator
(:func:`kitchen_sim.planning.check_solvable`), and writes ``DIR/v1/`` (``train/00.json`` ...,
``test/09.json``, ``manifest.json``), then plans every task on every layout and writes which layouts
host which task (``tasks.json``, :mod:`kitchen_sim.tasks.hosting`).

It writes only where told: ``--out`` is required, and a folder inside the package's own data
(``scenes/data``) is refused unless ``--in-place`` is given, which is how the shipped split is
rewritten (``--in-place`` alone writes there). ``--check`` writes nothing: the exit code is 1 if the
regenerated layouts or task splits differ from the stored ones. Bad arguments are one ``error:`` line and exit code 2,
before anything is sampled.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from kitchen_sim.planning import check_solvable
from kitchen_sim.tasks.hosting import task_splits
from scenes.errors import InvalidLayoutError
from scenes.kitchen_dataset import (
    CURRENT_VERSION,
    DATA_ROOT,
    DEFAULT_SEED,
    generate_kitchen_layouts,
    kitchen_layout_path,
    kitchen_task_splits,
    write_kitchen_layouts,
    write_kitchen_task_splits,
)

__all__ = ["IN_PLACE_COMMAND", "main", "regenerate", "target_folder"]

PROG = "python -m kitchen_sim.regenerate_layouts"
IN_PLACE_COMMAND = f"{PROG} --in-place"
"""The command that rewrote the shipped split (recorded in its manifest)."""
PACKAGE_DATA = DATA_ROOT.parent
"""``scenes/data``: shipped with the package; written only with ``--in-place``."""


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


def _inside(path: Path, folder: Path) -> bool:
    return path == folder or folder in path.parents


def target_folder(out: str | None, in_place: bool) -> Path:
    """Where the layouts go (the folder that receives ``v1/``); ``ValueError`` when not told, or told wrong."""
    if out is None:
        if in_place:
            return DATA_ROOT
        raise ValueError(
            f"--out DIR is required: this writes only where told ({PROG} --out DIR; --in-place rewrites "
            f"the shipped layouts in {DATA_ROOT}; --check compares without writing)"
        )
    if not out.strip():
        raise ValueError("--out is empty; name a folder")
    folder = Path(out).expanduser().resolve()
    if _inside(folder, PACKAGE_DATA.resolve()) and not in_place:
        raise ValueError(
            f"--out {out} is inside the package's shipped data ({PACKAGE_DATA}); pass --in-place to rewrite it"
        )
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"--out {out} exists and is not a folder")
    return folder


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog=PROG, description=(__doc__ or "").split("\n\n")[0].replace("``", "'")
    )
    parser.add_argument(
        "--seed", type=int, default=DEFAULT_SEED, help=f"seed of the split ({DEFAULT_SEED}: the stored one)"
    )
    parser.add_argument(
        "--out", metavar="DIR", help="folder to write into (receives v1/); required unless --check"
    )
    parser.add_argument(
        "--in-place",
        action="store_true",
        help="allow writing into the shipped data (scenes/data); alone: rewrite the stored split",
    )
    parser.add_argument("--check", action="store_true", help="compare with the stored files, write nothing")
    args = parser.parse_args(argv)
    if args.seed < 0:
        print(f"error: --seed must be >= 0, got {args.seed}", file=sys.stderr)
        return 2
    if not args.check:
        try:
            root = target_folder(args.out, args.in_place)
        except ValueError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
    layouts = regenerate(args.seed)
    if args.check:
        different = stored_differences(layouts)
        if not different:
            try:
                stored = kitchen_task_splits()
            except InvalidLayoutError:
                stored = None
            if stored != task_splits(layouts=layouts):
                different = ["tasks.json"]
        print("stored layouts are up to date" if not different else f"differ: {', '.join(different)}")
        return 1 if different else 0
    shipped = root.resolve() == DATA_ROOT.resolve()
    command = IN_PLACE_COMMAND if shipped else f"{PROG} --seed {args.seed} --out {args.out}"
    folder = write_kitchen_layouts(layouts, args.seed, root=root, generator=command)
    print(f"wrote {sum(len(v) for v in layouts.values())} layouts and the manifest to {folder}")
    print(f"wrote {write_kitchen_task_splits(task_splits(layouts=layouts), root=root)}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
