"""The common part of a grid transfer experiment's report: φ per seed and task count, the §4.3 φ check,
the per-task diagnostics, the grid figures and the ``summary.json`` every grid experiment writes.

The suite-agnostic pieces (the metric table, φ consensus, labels, the total-reward figure) are in
:mod:`factored_skills.experiments.method_tables`, which the kitchen reads too.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from factored_skills.experiments.args import config_of
from factored_skills.experiments.grid.transfer import GridRun, figure_variable
from factored_skills.experiments.method_tables import (
    STYLES,
    baseline_labelled,
    phi_consensus,
    task_curves,
    tasks_shown,
    total_reward_figure,
)
from factored_skills.experiments.outputs import Figure, Outputs, findings_lines, table_lines
from factored_skills.experiments.phi_recovery import phi_recovery
from factoring.diagnostics import merge_profiles
from factoring.plots import plot_decision_tree, plot_learning_curves

__all__ = [
    "AGENT_VARIABLES",
    "colour_phi_findings",
    "diagnostics_by_task",
    "grid_figures",
    "grid_outputs",
    "grid_summary",
    "per_seed_sets",
    "phi_by_task",
    "skipped_per_task",
    "stuck_per_task",
]


AGENT_VARIABLES = frozenset({"x", "y", "direction"})


def colour_phi_findings(runs: Sequence[GridRun], n: int) -> dict[str, dict[str, float]]:
    """How often the converged φ of §3.1.1 / §4.3 was found after ``n`` tasks, over (seed, colour) pairs.

    Expected: φ(get<C>Key) = {has<C>Key}; φ(open<C>Door) = {has<C>Key, <c>DoorOpen}. Also reported with
    the agent's variables (x, y, direction) ignored, since those separate our result from the expected one.
    """
    checks = {"get": [], "open": [], "get_ignoring_agent": [], "open_ignoring_agent": []}
    for run in runs:
        for option, phi in run.raw_factored_sets[n - 1].items():
            phi = set(phi)
            if option.startswith("get") and option.endswith("Key"):
                colour = option[3:-3]
                expected = {f"has{colour}Key"}
                kind = "get"
            elif option.startswith("open") and option.endswith("Door"):
                colour = option[4:-4]
                expected = {f"has{colour}Key", f"{colour.lower()}DoorOpen"}
                kind = "open"
            else:
                continue
            checks[kind].append(phi == expected)
            checks[f"{kind}_ignoring_agent"].append(phi - AGENT_VARIABLES == expected)
    return {
        name: {"fraction": float(np.mean(values)) if values else float("nan"), "cases": len(values)}
        for name, values in checks.items()
    }


def skipped_per_task(runs: Sequence[GridRun], n_max: int) -> list[dict[str, int]]:
    """Per task count, why test options got no factored version (summed over seeds and test domains)."""
    totals = []
    for n in range(n_max):
        reasons: Counter[str] = Counter()
        for run in runs:
            reasons.update(run.skipped[n])
        totals.append(dict(reasons))
    return totals


def per_seed_sets(runs: Sequence[GridRun]) -> dict[str, object]:
    """The ``factored_sets.json`` document: every seed's domains and φ after every task count."""
    return {
        str(run.seed): {
            "train_colours": run.train_colours,
            "test_colours": run.test_colours,
            "train_layouts": run.train_layouts,
            "test_layouts": run.test_layouts,
            "after_tasks": {str(n + 1): sets for n, sets in enumerate(run.factored_sets)},
            "algorithm_1_before_grouping": {str(n + 1): sets for n, sets in enumerate(run.raw_factored_sets)},
        }
        for run in runs
    }


def phi_by_task(runs: Sequence[GridRun], n_max: int) -> dict[str, dict[str, dict[str, object]]]:
    """``{n: phi_consensus(runs, n)}`` for every number of tasks."""
    return {str(n): phi_consensus(runs, n) for n in range(1, n_max + 1)}


def stuck_per_task(runs: Sequence[GridRun], n_max: int) -> list[float]:
    """Per task count, the mean over seeds of option executions ended by a stuck rule."""
    return [float(np.mean([r.stuck[n] for r in runs])) for n in range(n_max)]


def grid_figures(
    out,
    title: str,
    label: str,
    factored: np.ndarray,
    baselines: Mapping[str, np.ndarray],
    run: GridRun,
    curves_name: str = "learning_curves",
    every_task: bool = True,
    tree_suffix: str = "",
    tree_note: str = "",
) -> list:
    """The figures of one grid setting, drawn when written: learning curves after 1, 3, 6 tasks with the
    baselines (Fig. 4.2a); with ``every_task`` the curves after every task count (Fig. 4.2b); the trees of
    :func:`figure_variable` kept in ``run`` (Fig. 4.4)."""
    n_max = factored.shape[1]
    figures = [
        lambda: plot_learning_curves(
            {**task_curves(label, factored, tasks_shown(n_max)), **baseline_labelled(baselines)},
            out / f"{curves_name}.png",
            title,
            styles=STYLES,
        )
    ]
    if every_task:
        figures.append(
            lambda: plot_learning_curves(
                {
                    **task_curves(label, factored, range(1, n_max + 1)),
                    **baseline_labelled(baselines, ["perfect"]),
                },
                out / f"{curves_name}_all.png",
                title + ": every number of tasks",
                shade=False,
                styles=STYLES,
            )
        )
    variable = figure_variable(run.train_colours)
    for n, (tree, features) in sorted(run.trees.items()):
        caption = f"tree of {variable} (which options change it, and where) after {n} training domain{'s' * (n > 1)}{tree_note} (seed {run.seed})"
        path = out / f"tree_{variable}_after_{n}{tree_suffix}.png"
        figures.append(
            lambda tree=tree, features=features, path=path, caption=caption: plot_decision_tree(
                tree, features, path, caption
            )
        )
    return figures


def diagnostics_by_task(runs: Sequence[GridRun], n_max: int) -> dict[str, dict[str, dict[str, float]]]:
    """Per task count, per test option: executions by how they ended, completion and stuck rates, and
    initiation precision, summed over seeds and test domains (:mod:`factoring.diagnostics`)."""
    return {
        str(n): merge_profiles([run.diagnostics[n - 1] for run in runs if run.diagnostics])
        for n in range(1, n_max + 1)
    }


GridRuns = Sequence[GridRun] | Mapping[str, Sequence[GridRun]]
"""One setting's runs (grid initial), or the runs of each labelled setting (grouping, gridsize)."""


def _per_setting(runs: GridRuns, entry: Callable[..., Any], *more: Any) -> Any:
    """``entry(runs, *more)`` for one setting's runs, ``{label: entry(...)}`` for labelled settings."""
    if isinstance(runs, Mapping):
        return {label: entry(setting, *more) for label, setting in runs.items()}
    return entry(runs, *more)


def grid_summary(
    args: Any, experiment: str, dissertation: str, table: Mapping, found: Mapping, runs: GridRuns
) -> dict[str, Any]:
    """The ``summary.json`` of a grid transfer experiment: its name, the dissertation's section, the
    config, seeds and task counts, the metric table, φ, the findings and the per-task diagnostics.

    Every grid experiment writes these entries, in this order; with labelled ``runs`` the per-run entries
    (φ, stuck and skipped counts, option diagnostics, φ recovery) are given per label.
    """
    n_max = args.n_train
    return {
        "experiment": experiment,
        "dissertation": dissertation,
        "args": config_of(args),
        "seeds": list(range(args.seeds)),
        "n_tasks": list(range(1, n_max + 1)),
        "methods": table,
        "factored_sets": _per_setting(runs, phi_by_task, n_max),
        "findings": found,
        "stuck_executions_per_task": _per_setting(runs, stuck_per_task, n_max),
        "skipped_test_options_per_task": _per_setting(runs, skipped_per_task, n_max),
        "option_diagnostics": _per_setting(runs, diagnostics_by_task, n_max),
        "phi_recovery": _per_setting(runs, phi_recovery, n_max),
    }


def grid_outputs(
    args: Any,
    summary: dict[str, Any],
    runs: GridRuns,
    setting: str,
    lines: list[str],
    curves: dict[str, np.ndarray],
    curves_readme: str,
    figures: list[Figure],
    out: Any,
) -> Outputs:
    """A grid experiment's :class:`Outputs` from its ``summary`` (:func:`grid_summary`): the printed lines
    open with the run's size (``setting`` adds what the experiment varies) and the metric table, then the
    experiment's own ``lines``, then the findings; ``factored_sets.json`` is :func:`per_seed_sets`; the
    figures are the experiment's and, last, :func:`total_reward_figure` into ``out``."""
    head = [
        f"{summary['experiment']}: {args.seeds} seeds x {args.n_train} training x {args.n_test} "
        f"test domains, {setting}{args.episodes} episodes",
        "\ntotal reward (area under the curve), mean ± std over seeds; n = number of training tasks:",
        *table_lines(summary["methods"], range(1, args.n_train + 1)),
    ]
    return Outputs(
        summary=summary,
        factored_sets=_per_setting(runs, per_seed_sets),
        curves={**curves, "seeds": np.arange(args.seeds)},
        curves_readme=curves_readme,
        figures=[
            *figures,
            total_reward_figure(
                out, summary["methods"], summary["experiment"], "number of training tasks (domains)"
            ),
        ],
        lines=head + lines + findings_lines(summary["findings"]),
    )
