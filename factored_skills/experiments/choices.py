"""The allowed values of settings whose owners live behind the numeric stack, for the command lines.

`factored-skills SUITE COMMAND --help` builds an experiment's parser from its arguments dataclass
alone, importing neither NumPy, scikit-learn nor PyBullet. A few of those dataclasses' choices are
defined by modules that do import them (a package of environments registers its gymnasium ids when
imported); this module gives those choices on the standard library only. Each name states where the
values are defined, and ``tests/factored_skills/test_cli_light_help.py`` checks that every one here
equals its source, so the two cannot drift apart.
"""

from __future__ import annotations

import json
from pathlib import Path

__all__ = ["DOOR_INITIATIONS", "INITIATIONS", "KITCHEN_TASKS", "KITCHEN_TASKS_FILE", "MAPPINGS"]

DOOR_INITIATIONS: tuple[str, ...] = ("key_held", "key_stage")
"""When the grid's door options are initiable: :data:`minigrid_like.options.DOOR_INITIATIONS`."""

INITIATIONS: tuple[str, ...] = ("projected", "gate", "classifier")
"""Portable options' initiation sets: :data:`factoring.portable.INITIATIONS`."""

MAPPINGS: tuple[str, ...] = ("name", "role")
"""How portable options apply to a new domain: :data:`factoring.portable.MAPPINGS`."""

KITCHEN_TASKS_FILE = Path(__file__).resolve().parents[2] / "scenes" / "data" / "kitchen" / "v1" / "tasks.json"
"""The stored kitchen task splits (:func:`scenes.kitchen_dataset.kitchen_task_splits`): one entry per task
of :data:`kitchen_sim.tasks.TASKS` that has hosting layouts, written by ``python -m kitchen_sim.regenerate_layouts``."""


def _kitchen_tasks() -> tuple[str, ...]:
    return tuple(json.loads(KITCHEN_TASKS_FILE.read_text(encoding="utf-8"))["tasks"])


KITCHEN_TASKS: tuple[str, ...] = _kitchen_tasks()
"""The kitchen tasks an experiment can run: those of the stored task splits, in the order of
:data:`kitchen_sim.tasks.TASKS` (a task without hosting layouts could not be run)."""
