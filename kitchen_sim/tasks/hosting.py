"""Which stored layouts host which task, checked by planning, and the task splits stored as data.

A layout hosts a task when it has the object and receptacle types the task needs and a plan from the
layout's own start reaches the goal under the task's rules (:func:`kitchen_sim.planning.search`).
Every start state differs from the layout start only in the agent's pose, and every pose is reachable
from every other, so the goal is then reachable from every start.

The result for the 30 stored layouts is data (``scenes/data/kitchen/<version>/tasks.json``, read by
:func:`scenes.kitchen_dataset.kitchen_task_split`): per task, the train and test layouts that host it
and, for each excluded layout, why. ``python -m kitchen_sim.regenerate_layouts`` writes it and
``--check`` compares it with a fresh computation.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

from kitchen_sim.planning import search
from kitchen_sim.tasks import TASKS, KitchenTask, get_task
from kitchen_sim.tasks.model import TaskModel
from scenes.kitchen_dataset import SPLITS, load_kitchen_layout
from scenes.kitchen_layout import KitchenLayout

__all__ = ["hosting_problem", "task_splits"]


def hosting_problem(task: str | KitchenTask, layout: KitchenLayout) -> str | None:
    """Why ``layout`` cannot host ``task`` (a missing type, or no plan reaches the goal), else ``None``."""
    task = get_task(task)
    missing = task.missing(layout)
    if missing:
        return missing
    model = TaskModel.from_layout(task, layout, bearing=False)
    try:
        plan, _ = search(model, model.initial_state())
    finally:
        model.close()
    return None if plan is not None else "no plan reaches the goal from the layout start"


def task_splits(
    tasks: Iterable[str] | None = None, layouts: Mapping[str, Sequence] | None = None
) -> dict[str, dict]:
    """For each task, ``{"train": [indices], "test": [indices], "excluded": {ref: reason}}``, over the
    stored split or the given ``layouts`` (``{split: [KitchenLayout, ...]}``)."""
    result: dict[str, dict] = {}
    for name in tasks if tasks is not None else TASKS:
        entry: dict = {split: [] for split in SPLITS}
        excluded: dict[str, str] = {}
        for split, count in SPLITS.items():
            chosen = (
                [load_kitchen_layout(f"{split}/{i}") for i in range(count)]
                if layouts is None
                else layouts[split]
            )
            for i, layout in enumerate(chosen):
                problem = hosting_problem(name, layout)
                if problem is None:
                    entry[split].append(i)
                else:
                    excluded[f"{split}/{i}"] = problem
        entry["excluded"] = excluded
        result[name] = entry
    return result
