"""Which kitchens a kitchen experiment uses: each task's training, validation and test pools, the layout files given
on the command line (checked to host the task), and each seed's draw of kitchens and start poses.

Validation kitchens are the last ~20 % (at least 1) of the task's hosting training layouts — train/16..19 for
PanToStove — and are never trained on.
"""

from __future__ import annotations

import numpy as np

from factored_skills.experiments.kitchen.settings import (
    DEFAULT_TASK,
    EXPERIMENT_CODE,
    KitchenSettings,
    SeedDesign,
)
from factored_skills.experiments.layout_files import layout_paths
from scenes.errors import InvalidLayoutError
from scenes.kitchen_dataset import kitchen_task_splits, load_kitchen_layout


def validation_count(hosting: int) -> int:
    """How many of a task's ``hosting`` training layouts are validation kitchens: about 20 %, at least 1."""
    return max(1, round(hosting / 5))


def task_pools(task: str) -> dict[str, list[str]]:
    """The task's ``training``, ``validation`` and ``test`` kitchens (module docstring), as layout refs."""
    split = kitchen_task_splits()[task]
    hosting = [f"train/{i}" for i in split["train"]]
    held = validation_count(len(hosting))
    if len(hosting) <= held:
        raise ValueError(
            f"kitchen task {task!r} is hosted by {len(hosting)} training layouts; it needs at least 2"
        )
    return {
        "training": hosting[:-held],
        "validation": hosting[-held:],
        "test": [f"test/{i}" for i in split["test"]],
    }


def kitchen_pools(split: str, task: str = DEFAULT_TASK) -> tuple[list[str], list[str]]:
    """The training kitchens a seed may draw for ``task``, and the kitchens it is evaluated on for ``split``."""
    pools = task_pools(task)
    return pools["training"], pools["validation" if split == "validation" else "test"]


def layout_record(args: KitchenSettings) -> dict[str, object]:
    """The manifest's record of the kitchen split: per task, its pools and the stored layouts it excludes."""
    tasks = dict.fromkeys((args.train_task, args.test_task))
    splits = kitchen_task_splits()
    record: dict[str, object] = {
        "tasks": {task: {**task_pools(task), "excluded": splits[task]["excluded"]} for task in tasks},
        "training_task": args.train_task,
        "evaluated_task": args.test_task,
        "training": task_pools(args.train_task)["training"],
        "validation": task_pools(args.test_task)["validation"],
        "test": task_pools(args.test_task)["test"],
        "evaluated_on": args.split,
    }
    roles = {"train_layouts": "training", "test_layouts": "test", "validation_layouts": "validation"}
    for name, files in args.layout_files().items():
        record[roles[name]] = files
    return record


def check_kitchen_files(args: KitchenSettings) -> None:
    """Read every kitchen layout file the arguments name (:func:`scenes.kitchen_dataset.load_kitchen_layout`)
    and check by planning (:func:`kitchen_sim.tasks.hosting.hosting_problem`) that it hosts its role's task
    (training files the training task, test and validation files the evaluated task); one ``ValueError``
    line naming the flag and the file otherwise."""
    from kitchen_sim.tasks.hosting import hosting_problem  # PyBullet: only when there are files to check

    for name in args.layout_files():
        flag = "--" + name.replace("_", "-")
        task = args.train_task if name == "train_layouts" else args.test_task
        for path in layout_paths(getattr(args, name), flag):
            try:
                layout = load_kitchen_layout(str(path))
            except InvalidLayoutError as exc:
                raise ValueError(f"{flag} {exc}") from None
            problem = hosting_problem(task, layout)
            if problem is not None:
                raise ValueError(f"{flag} {path}: cannot host the kitchen task {task} ({problem})")


def _refs(args: KitchenSettings, name: str, pool: list[str], rng: np.random.Generator) -> list[str]:
    """A role's kitchens: every file of a path (in file-name order), or a count drawn from ``pool``."""
    value = getattr(args, name)
    if isinstance(value, str):
        return [str(path) for path in layout_paths(value, "--" + name.replace("_", "-"))]
    return [pool[int(i)] for i in rng.choice(len(pool), value, replace=False)]


def seed_design(args: KitchenSettings, seed: int) -> SeedDesign:
    """Draw the seed's kitchens and start poses from ``default_rng([46, seed])``, without PyBullet.

    Training kitchens come from the training task's pool, test kitchens from the test task's hosting
    test (or validation) layouts; too many of either is one ``ValueError`` naming what the task holds.
    A role given a path uses its files as they are and draws nothing (the start poses are still drawn).
    """
    fit = kitchen_pools(args.split, args.train_task)[0]
    held_out = kitchen_pools(args.split, args.test_task)[1]
    evaluated = args.evaluated_field()
    counts = {"train_layouts": len(fit), evaluated: len(held_out)}
    if any(
        not isinstance(getattr(args, name), str) and getattr(args, name) > most
        for name, most in counts.items()
    ):
        raise ValueError(
            f"--train-layouts must be in 1..{len(fit)} (training kitchens hosting {args.train_task}) and "
            f"--test-layouts in 1..{len(held_out)} ({args.split} kitchens hosting {args.test_task}) for the "
            f"{args.split} split, got {args.train_layouts} and {args.test_layouts}"
        )
    rng = np.random.default_rng([EXPERIMENT_CODE, seed])
    train = _refs(args, "train_layouts", fit, rng)
    test = _refs(args, evaluated, held_out, rng)
    starts = []
    for ref in test:
        n_starts = 4 * len(load_kitchen_layout(ref).reachable_cells())
        if args.test_starts > n_starts:
            raise ValueError(f"--test-starts {args.test_starts}: {ref} has only {n_starts} start poses")
        starts.append([int(k) for k in rng.choice(n_starts, args.test_starts, replace=False)])
    return SeedDesign(seed, train, test, starts)
