"""`factored-skills kitchen run`: a task's skills learned in training kitchens, transferred to held-out ones.

The kitchen experiment of dissertation §4.6 (Fig. 4.12) on the PyBullet kitchen, for ``--task`` (default
the dissertation's ``PanToStove``; layouts drawn from those hosting the task), as an experiment spec:
stage 1 runs each seed's training kitchens, stage 2 each of its test kitchens with the φ its training
produced (:mod:`factored_skills.experiments.kitchen.settings` has the protocol). The report films the learned
agent — a greedy rollout in seed 0's first test kitchen, factored options after the last training kitchen
— and hands everything to :mod:`factored_skills.experiments.kitchen.report`.

Outputs in ``--out`` (default ``results/kitchen``)
    ``summary.json`` (metrics per method and number of training kitchens, φ, stuck counts, findings),
    ``curves.npz``, ``factored_sets.json`` (φ per seed and number of kitchens),
    ``learning_curves.png`` (Fig. 4.12), ``learning_curves_all.png``, ``tree_<variable>_after_<n>.png``
    (seed 0) and ``frames/``: ``agent_NNN.png``, ``topdown_NNN.png`` and ``rollout.mp4`` of the learned
    agent. ``manifest.json``, ``units/`` and ``run_info.json`` (timings) are the result store
    (:mod:`factored_skills.experiments.sweep`): ``--resume`` continues an interrupted run from them.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from factored_skills.experiments.kitchen.report import kitchen_outputs
from factored_skills.experiments.kitchen.rollout import film_rollout, greedy_rollout, shortest_steps
from factored_skills.experiments.kitchen.evaluation import evaluate_unit, evaluated_views, transferred_options
from factored_skills.experiments.kitchen.layouts import check_kitchen_files, layout_record, seed_design
from factored_skills.experiments.kitchen.training import train_seed
from factored_skills.experiments.kitchen.settings import (
    PRESETS,
    EvalResult,
    EvalUnit,
    KitchenArgs,
    KitchenSettings,
    KitchenTraining,
    kitchen_domain,
)
from factored_skills.experiments.outputs import Outputs
from factored_skills.experiments.spec import Experiment, Stage
from factoring.sweep import Unit
from scenes.kitchen_dataset import load_kitchen_layout

__all__ = ["EXPERIMENT", "STAGES", "film_learned_agent", "report"]


def film_learned_agent(
    args: KitchenSettings, training: KitchenTraining, unit: EvalUnit, result: EvalResult, folder: Path
) -> dict[str, object]:
    """Greedy rollout of seed 0's agent in its first test kitchen (factored options, last φ), filmed.

    Of that kitchen's start poses, the one farthest from the goal (shortest solution) is filmed, with the
    Q-values learned from it.
    """
    design = training.design
    test = kitchen_domain(design.test_refs[0], args)
    views = [test.with_start(int(test.tables.start_indices[k])) for k in design.test_starts[0]]
    distances = [shortest_steps(view) for view in views]
    k = int(np.argmax(distances))
    view = views[k]
    source = kitchen_domain(design.train_refs[0], args, args.train_task)
    last = len(training.factored_sets) - 1
    options, _ = transferred_options(args, view, source, training.factored_sets[last], last, unit)
    seen = evaluated_views(args, [view], unit, last)[0]
    rollout = greedy_rollout(seen, options, result.q_values[k], args.max_steps, view.tables.actions)
    written = film_rollout(load_kitchen_layout(design.test_refs[0]), view, rollout, folder, args.frame_size)
    return {
        "layout": design.test_refs[0],
        "start": list(view.states[view.start][:3]),
        "shortest_steps": distances[k],
        "options": [o.name for o in options],
        **rollout.summary(),
        **written,
    }


def train_units(args: KitchenSettings) -> list[Unit]:
    """Stage 1's units: one per seed."""
    return [Unit("train", seed) for seed in range(args.seeds)]


def train_unit(args: KitchenSettings, unit: Unit) -> KitchenTraining:
    """Stage 1: one seed's training kitchens (:func:`train_seed`)."""
    return train_seed(args, unit.seed)


def eval_units(args: KitchenSettings, training: Mapping[Unit, KitchenTraining]) -> dict[Unit, EvalUnit]:
    """Stage 2's units, each a test kitchen of a seed with the φ its training kitchens produced."""
    evals = {}
    for seed in range(args.seeds):
        t = training[Unit("train", seed)]
        for j, ref in enumerate(t.design.test_refs):
            evals[Unit("eval", seed, part=j)] = EvalUnit(
                seed=seed,
                slot=j,
                test_ref=ref,
                starts=t.design.test_starts[j],
                source_ref=t.design.train_refs[0],
                factored_sets=t.factored_sets,
                keep_q=seed == 0 and j == 0,
                train_refs=tuple(t.design.train_refs),
                policy_targets=t.policy_targets,
            )
    return evals


def _eval_unit_list(args: KitchenSettings) -> list[Unit]:
    return [Unit("eval", seed, part=j) for seed in range(args.seeds) for j in range(args.n_test)]


def _eval_payload(args: KitchenSettings, earlier: Mapping[Unit, object]) -> tuple[KitchenSettings, dict[Unit, EvalUnit]]:
    return args, eval_units(args, earlier)  # type: ignore[arg-type]


def check_designs(args: KitchenSettings) -> None:
    """Draw every seed's design, so bad layout or start counts fail before any work (and before ``--out``)."""
    check_kitchen_files(args)  # layout files are read, and planned on, before any work
    for seed in range(args.seeds):
        seed_design(args, seed)  # bad sizes fail here, before any work


def report(args: KitchenSettings, results: Mapping[Unit, object], out: Path, **summary: Any) -> Outputs:
    """Film the learned agent, then the outputs of the module docstring.

    ``summary`` goes to :func:`~factored_skills.experiments.kitchen.report.kitchen_outputs` (the
    cross-task experiment's name, reference and role mapping).
    """
    training: list[KitchenTraining] = [results[unit] for unit in train_units(args)]  # type: ignore[misc]
    evals = eval_units(args, dict(zip(train_units(args), training)))
    outcomes: list[EvalResult] = [results[unit] for unit in evals]  # type: ignore[misc]
    print("filming the learned agent and drawing the figures ...", flush=True)
    video = film_learned_agent(args, training[0], next(iter(evals.values())), outcomes[0], out / "frames")
    for key in ("agent_view", "top_down", "mp4"):  # paths relative to --out: the summary names no folder
        value = video.get(key)
        if isinstance(value, list):
            video[key] = [os.path.relpath(v, out) for v in value]
        elif isinstance(value, str):
            video[key] = os.path.relpath(value, out)
    return kitchen_outputs(args, training, list(evals.values()), outcomes, video, out, **summary)


STAGES = [
    Stage("kitchen: training kitchens", train_units, train_unit),
    Stage("kitchen: test kitchens", _eval_unit_list, evaluate_unit, _eval_payload),
]
"""The two stages, shared with the cross-task experiment (whose arguments name two tasks)."""

EXPERIMENT = Experiment(
    name="kitchen run",
    args=KitchenArgs,
    presets=PRESETS,
    stages=STAGES,
    report=report,
    check=check_designs,
    layouts=layout_record,
)
