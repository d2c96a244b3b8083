"""Layouts from the user's own files: the training, validation and test layouts of an experiment.

The count flags of the experiments (grid ``--train-domains`` / ``--test-domains``, kitchen
``--train-layouts`` / ``--test-layouts``) take either a count ``N`` — ``N`` layouts drawn per seed from
the stored ones, as the dissertation does — or a ``PATH``: one layout JSON file, or a folder of them.
Layouts from a path are all used, in file-name order (training layouts are explored in that order), by
every seed; seeds then differ only in their random numbers. ``--validation-layouts PATH`` names the
layouts ``--split validation`` evaluates on instead of the stored validation ones.

A path is listed by :func:`factored_skills.safe_io.input_files` (sorted, bounded, no symbolic link
followed); each experiment reads the files with its suite's validated reader and checks them before
``--out`` is touched. :func:`file_record` is what the result store keeps of them: every file with the
SHA-256 of its bytes, so a ``--resume`` with other files — or the same names with other contents — is
refused by the store's config check.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from factored_skills.safe_io import input_files
from scenes.json_input import MAX_BYTES

__all__ = [
    "COUNT_OR_PATH",
    "canonical_layout",
    "count_or_path",
    "file_record",
    "layout_count",
    "layout_paths",
    "overlap",
]

COUNT_OR_PATH = ("train_domains", "test_domains", "train_layouts", "test_layouts")
"""The fields that take a count or a path (:func:`count_or_path`)."""


def count_or_path(text: str) -> int | str:
    """A command-line value of a :data:`COUNT_OR_PATH` field: an integer if it is one, else a path."""
    stripped = text.strip()
    if stripped.lstrip("+-").isdigit():
        return int(stripped)
    return text


count_or_path.__name__ = "count or layout path"  # argparse names the type in its messages


def layout_paths(value: str, flag: str) -> tuple[Path, ...]:
    """The layout files ``value`` names, absolute (workers may run elsewhere), in file-name order.

    Listed afresh on every call (a folder is cheap to list): a cache could outlive an edit of the folder."""
    return tuple(Path(os.path.abspath(path)) for path in input_files(value, flag))


def layout_count(value: int | str, flag: str) -> int:
    """How many layouts a count-or-path value stands for."""
    return len(layout_paths(value, flag)) if isinstance(value, str) else value


def _digest(path: Path, flag: str) -> str:
    try:
        with open(path, "rb") as handle:
            data = handle.read(MAX_BYTES + 1)
    except OSError as exc:
        raise ValueError(f"{flag} {path}: cannot read it ({exc.strerror or exc})") from None
    return hashlib.sha256(data).hexdigest()


def file_record(value: str, flag: str) -> list[dict[str, str]]:
    """Every file of ``value`` with the SHA-256 of its contents (what the manifest and config keep)."""
    return [{"file": str(path), "sha256": _digest(path, flag)} for path in layout_paths(value, flag)]


def canonical_layout(path: str | Path) -> str:
    """The layout a file holds, in one canonical spelling: the layout parsed by its suite's reader (grid or
    kitchen) and written back with sorted keys, the kitchen's free-text name left out. Two files hold the
    same layout exactly when these are equal, however they are spaced, ordered or re-saved. A file that no
    reader accepts is its parsed JSON (sorted keys), or its bytes if it is not JSON."""
    from scenes.grid_layout import GridLayout
    from scenes.json_input import parse, read_capped
    from scenes.kitchen_layout import KitchenLayout

    try:
        document = parse(read_capped(path))
    except (OSError, ValueError):
        return "bytes:" + _digest(Path(path), str(path))
    for reader in (GridLayout.from_dict, KitchenLayout.from_dict):
        try:
            layout = reader(document).to_dict()
        except (ValueError, TypeError, KeyError):
            continue
        layout.pop("name", None)
        return json.dumps(layout, sort_keys=True, separators=(",", ":"))
    return json.dumps(document, sort_keys=True, separators=(",", ":"))


def overlap(training: list[dict[str, str]], evaluated: list[dict[str, str]]) -> list[str]:
    """Evaluated files holding a layout a training file holds (:func:`canonical_layout`: the same layout,
    not just the same bytes): a held-out layout must not be trained on."""
    trained = {canonical_layout(entry["file"]) for entry in training}
    return [entry["file"] for entry in evaluated if canonical_layout(entry["file"]) in trained]
