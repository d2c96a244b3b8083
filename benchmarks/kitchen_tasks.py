"""The kitchen task family: which layouts host each task, its states per layout, its tabulation time.

For every task of :data:`kitchen_sim.tasks.TASKS` and every stored layout that hosts it (the stored
split, :func:`scenes.kitchen_dataset.kitchen_task_split`), tabulate the task
(:func:`kitchen_sim.tabulation.tabulate_kitchen`) and build its optimal options; print per task the
number of hosting train / test layouts, latent states per layout (min, median, max), the slowest
tabulation and the layout it was on, then a Markdown table for the README and one JSON line.

Run: ``python benchmarks/kitchen_tasks.py [--tasks PanToStove,AppleInFridge]``.
"""

from __future__ import annotations

import json
import time

import numpy as np
from bench_options import parse_options

from kitchen_sim.domain import KitchenDomain
from kitchen_sim.tasks import TASKS
from scenes.kitchen_dataset import kitchen_task_split, load_kitchen_layout

OPTIONS = {
    "tasks": (",".join(TASKS), "comma-separated task names"),
}
"""The command line: ``--name`` per entry, ``(default, help)`` (:mod:`bench_options`)."""


def measure(task: str) -> dict:
    split = kitchen_task_split(task)
    states, seconds, option_seconds = {}, {}, {}
    for name, indices in split.items():
        for i in indices:
            ref = f"{name}/{i}"
            domain = KitchenDomain.from_layout(load_kitchen_layout(ref), name=ref, task=task)
            started = time.perf_counter()
            domain.options()
            option_seconds[ref] = time.perf_counter() - started
            states[ref] = domain.transition_table().n_states
            seconds[ref] = domain.tables.seconds
    slowest = max(seconds, key=seconds.get)
    counts = np.array(list(states.values()))
    return {
        "task": task,
        "skills": [s.name for s in TASKS[task].skills()],
        "actions": len(TASKS[task].actions),
        "train_layouts": len(split["train"]),
        "test_layouts": len(split["test"]),
        "states_min": int(counts.min()),
        "states_median": int(np.median(counts)),
        "states_max": int(counts.max()),
        "largest_layout": max(states, key=states.get),
        "tabulate_max_s": round(seconds[slowest], 3),
        "tabulate_max_layout": slowest,
        "options_max_s": round(max(option_seconds.values()), 3),
    }


def main() -> None:
    args = parse_options(__doc__, OPTIONS)
    rows = [measure(task) for task in args.tasks.split(",")]
    for row in rows:
        print(
            f"{row['task']:15s} hosts {row['train_layouts']:2d} train + {row['test_layouts']:2d} test layouts; "
            f"states per layout {row['states_min']}-{row['states_max']} (median {row['states_median']}); "
            f"slowest tabulation {row['tabulate_max_s']:.2f} s ({row['tabulate_max_layout']}); "
            f"options {row['options_max_s']:.2f} s"
        )
    print()
    print("| task | skills (options) | actions | layouts (train + test) | states per layout | tabulation |")
    print("|---|---|---|---|---|---|")
    for row in rows:
        print(
            f"| {row['task']} | {', '.join(row['skills'])} | {row['actions']} | "
            f"{row['train_layouts']} + {row['test_layouts']} | {row['states_min']:,}-{row['states_max']:,} | "
            f"≤ {row['tabulate_max_s']:.1f} s |"
        )
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
