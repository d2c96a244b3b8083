"""Grid layout files: read with every check a layout must pass, written atomically.

:meth:`GridLayout.from_json <scenes.grid_layout.GridLayout.from_json>` checks that a layout is well
formed; whether its goal can be reached is a question for the dynamics
(:func:`scenes.grid_rules.check_solvable`). A file read from disk needs both, so reading lives here,
above the two modules, and the layout stays data that knows nothing of the rules.
"""

from __future__ import annotations

import os

from scenes.errors import InvalidLayoutError, LayoutError
from scenes.grid_layout import GridLayout
from scenes.grid_rules import check_solvable as check_layout_solvable
from scenes.json_input import JSONInputError, read_capped

__all__ = ["load_layout", "save_layout"]


def load_layout(path: str | os.PathLike[str], *, check_solvable: bool = True) -> GridLayout:
    """Read and validate a grid layout JSON file; errors name the file and the problem.

    Raises :class:`~scenes.errors.InvalidLayoutError` for a malformed layout and, when
    ``check_solvable`` is true, :class:`~scenes.errors.UnsolvableLayoutError` if its goal cannot be
    reached.
    """
    try:
        text = read_capped(path)
    except (UnicodeDecodeError, JSONInputError) as exc:
        raise InvalidLayoutError(f"{os.fspath(path)}: cannot read grid layout ({exc})") from None
    try:
        layout = GridLayout.from_json(text)
        if check_solvable:
            check_layout_solvable(layout)
    except LayoutError as exc:  # keep the error's type, prefix the file name
        raise type(exc)(f"{os.fspath(path)}: {exc}") from None
    return layout


def save_layout(layout: GridLayout, path: str | os.PathLike[str]) -> None:
    """Write a layout as JSON atomically: the file is either the old one or the complete new one."""
    path = os.fspath(path)
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as handle:
        handle.write(layout.to_json(indent=1))
        handle.write("\n")
    os.replace(tmp, path)
