"""What :class:`kitchen_sim.env.KitchenEnv` checks of its arguments, and which kitchen they choose.

Kept apart from the env so its module holds the gymnasium API alone: every bad argument is one
``ValueError`` naming it before any PyBullet client exists, and a layout is chosen the same way whether
the env is made with a stored reference, a file, a layout object or a split (and, when drawing, an index
taken at each reset: :func:`draw_index`).
"""

from __future__ import annotations

import itertools
import re
from pathlib import Path
from typing import Any

import numpy as np

from kitchen_sim.tasks import KitchenTask
from scenes.kitchen_dataset import SPLITS, kitchen_task_split, load_kitchen_layout
from scenes.kitchen_layout import KitchenLayout, load_layout_file

__all__ = [
    "MAX_VISIBILITY_DISTANCE",
    "METADATA_FORMATS",
    "OBSERVATIONS",
    "check_arguments",
    "chosen_layout",
    "draw_index",
]

OBSERVATIONS = ("slots", "named")
METADATA_FORMATS = ("native", "thor")
RENDER_MODES = ("rgb_array",)
MAX_VISIBILITY_DISTANCE = 100.0
"""The farthest visibility distance in metres (a kitchen is a few metres across)."""

# First unseeded reset of each drawing env of a process: consecutive layouts from one random start, so the
# sub-envs of ``gymnasium.make_vec(id, n)`` (made and reset one after the other) get different layouts.
_UNSEEDED_DRAWS = itertools.count(int(np.random.SeedSequence().entropy % 1_000_003))


def whole(value: Any) -> int:
    """``value`` as an int if it is a whole number (``2``, ``2.0``, ``np.int64(2)``); ``ValueError`` for a
    number that is not whole, ``TypeError`` for anything that is not a number."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(value)
    if not float(value).is_integer():
        raise ValueError(value)
    return int(value)


def check_arguments(
    *,
    render_mode: Any,
    frame_size: Any,
    observation: Any,
    metadata_format: Any,
    random_start: Any,
    visibility_distance: Any,
    drawing: bool,
) -> None:
    """``ValueError`` naming the first bad argument (``drawing``: no fixed layout was given)."""
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(f"render_mode must be None or 'rgb_array', not {render_mode!r}")
    if isinstance(frame_size, bool) or not isinstance(frame_size, int) or not 8 <= frame_size <= 2048:
        raise ValueError(f"frame_size must be an integer in 8..2048, not {frame_size!r}")
    if observation not in OBSERVATIONS:
        raise ValueError(f"observation must be one of {OBSERVATIONS}, not {observation!r}")
    if metadata_format not in METADATA_FORMATS:
        raise ValueError(f"metadata_format must be one of {METADATA_FORMATS}, not {metadata_format!r}")
    if not isinstance(random_start, (bool, np.bool_)):
        raise ValueError(f"random_start must be True or False, not {random_start!r}")
    if (
        isinstance(visibility_distance, bool)
        or not isinstance(visibility_distance, (int, float, np.integer, np.floating))
        or not 0 < visibility_distance <= MAX_VISIBILITY_DISTANCE
    ):
        raise ValueError(
            f"visibility_distance must be a number of metres in (0, {MAX_VISIBILITY_DISTANCE}], "
            f"not {visibility_distance!r}"
        )
    if drawing and observation == "named":
        raise ValueError(
            "observation='named' differs in length between kitchens, so it needs one fixed layout: give "
            "index=, layout= or layout_path= (or use the fixed-shape 'slots' observation, which draws a "
            "layout of the split at each reset)"
        )


def chosen_layout(
    task: KitchenTask,
    split: str,
    index: int | None,
    layout_path: str | Path | None,
    layout: KitchenLayout | str | None,
) -> tuple[KitchenLayout, str | None]:
    """The layout the arguments name and its name (``"<split>/<index>"``, a file's path or ``None``).

    With no index, file or layout: the split's first layout that hosts ``task`` (a drawing env's kitchen
    before its first reset)."""
    if isinstance(layout, KitchenLayout):
        return layout, None
    if layout is not None:
        match = re.fullmatch(r"(train|test)/(\d+)", str(layout))
        loaded = load_kitchen_layout(layout)
        return loaded, (f"{match.group(1)}/{int(match.group(2))}" if match else str(layout))
    if layout_path is not None:
        return load_layout_file(layout_path), str(layout_path)
    if split not in SPLITS:
        raise ValueError(f"unknown split {split!r} (splits: {', '.join(SPLITS)})")
    hosts = kitchen_task_split(task.name)[split]
    if index is None:
        if not hosts:
            raise ValueError(f"no {split!r} layout hosts {task.name}")
        index = hosts[0]
    elif index not in hosts:
        raise ValueError(f"layout {split}/{index} does not host {task.name} (it hosts {split} {hosts})")
    name = f"{split}/{index}"
    return load_kitchen_layout(name), name


def draw_index(hosts: list[int], seed: int | None, unseeded_first: bool, rng: np.random.Generator) -> int:
    """The hosting layout a drawing env takes at a reset: ``hosts[seed % n]`` for a seed; the process's
    next consecutive one for an env's first unseeded reset; else one drawn from the env's ``rng``."""
    if seed is not None:
        return hosts[int(seed) % len(hosts)]
    if unseeded_first:
        return hosts[next(_UNSEEDED_DRAWS) % len(hosts)]
    return hosts[int(rng.integers(len(hosts)))]
