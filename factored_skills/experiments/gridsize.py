"""`factored-skills grid gridsize`: the size of the local view (§4.4.1 and Appendix B).

Protocol (per seed): the grouping experiment's loop (options learned once in the first training domain,
φ refined and grouped after each domain, policies acting on the projected state) for egocentric views of
3 x 3, 5 x 5 and 7 x 7 cells, with one grouping threshold (t = 50 % by default; the dissertation does not
say which one Appendix B used). Baselines are learned per view size (the observation differs, so the
unfactored options do). γ = 0.9, α = 0.15, ε = 0.05, 500 episodes of at most 500 steps, 20 seeds.

Expected (§4.4.1, App. B): the 5 x 5 view transfers best — a smaller view matches across domains more
often but its options travel less far; a larger one rarely matches.

Outputs in ``--out``: ``summary.json``, ``curves.npz``, ``factored_sets.json``,
``learning_curves_view<k>.png`` per view (1, 3, 6 tasks with ±1 std), ``gridsize_comparison.png`` (every
view after the last task), ``total_reward_vs_tasks.png`` (AUC with std bars per view and task count) and
``tree_<variable>_after_<n>_view<k>.png`` (seed 0).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from factored_skills.experiments.args import GridSuiteArgs, GridTreeArgs, GroupArgs, LearnerArgs, RunArgs, config_of
from factored_skills.experiments.grid_transfer import (
    GridRun,
    check_domain_counts,
    layout_record,
    run_grid_baseline,
    run_grid_transfer,
    with_baselines,
)
from factored_skills.experiments.outputs import Outputs, consensus_lines, findings_lines, table_lines
from factored_skills.experiments.reporting import (
    diagnostics_by_task,
    STYLES,
    baseline_labelled,
    grid_figures,
    method_table,
    per_seed_sets,
    phi_recovery,
    recovery_figure,
    phi_by_task,
    skipped_per_task,
    stuck_per_task,
    tasks_shown,
)
from factored_skills.experiments.spec import Experiment
from factoring.evaluation import BASELINES, PHI_ABLATIONS
from factoring.statistics import RULE, paired_claim
from factoring.plots import plot_learning_curves, plot_metric_versus
from factoring.sweep import Unit

METHODS = BASELINES + PHI_ABLATIONS
EXPERIMENT_CODE = 442  # Appendix B (after section 4.4.1)
VIEW_SIZES = (3, 5, 7)


@dataclass(frozen=True)
class GridsizeArgs(GridTreeArgs, GroupArgs, GridSuiteArgs, LearnerArgs, RunArgs):
    """Local view size (App. B): the grouping loop with 3x3, 5x5 and 7x7 egocentric views."""

    out: str = "results/grid-gridsize"


PRESETS = {
    "paper": {},
    "quick": {"seeds": 2, "train_domains": 3, "test_domains": 2, "episodes": 200},
}


def units(args: GridsizeArgs) -> list[Unit]:
    """Per seed: the transfer loop with each view size (``k3``, ``k5``, ``k7``), then each baseline in
    each view (``none_k5``, ...): the baselines see the local view too, so they differ by size."""
    transfer = [Unit("transfer", seed, f"k{k}") for seed in range(args.seeds) for k in VIEW_SIZES]
    baselines = [
        Unit("baseline", seed, f"{method}_k{k}") for seed in range(args.seeds) for k in VIEW_SIZES for method in METHODS
    ]
    return transfer + baselines


def run_unit(args: GridsizeArgs, unit: Unit) -> GridRun | np.ndarray:
    """One unit: a seed's transfer loop in one view size (a :class:`GridRun`), or one baseline's curve."""
    if unit.stage == "baseline":
        method, size = unit.method.rsplit("_k", 1)
        return run_grid_baseline(args, unit.seed, method, int(size), EXPERIMENT_CODE, "transferred")
    return run_grid_transfer(
        args,
        unit.seed,
        view_size=int(unit.method[1:]),
        explore="transferred",
        test_options="transferred",
        threshold=args.group_threshold(),
        experiment_code=EXPERIMENT_CODE,
        tree_after=(1, args.train_domains) if unit.seed == 0 else (),
    )


def findings(factored: Mapping[int, np.ndarray], table: Mapping, label: Mapping[int, str]) -> dict:
    """App. B, by the rule of :mod:`factoring.statistics`: the 5 x 5 view transfers best — its AUC after the
    last task, and averaged over task counts, above both the 3 x 3 and the 7 x 7 view's."""
    n_max = factored[5].shape[1]
    last = {k: curves[:, -1].sum(axis=1) for k, curves in factored.items()}
    mean = {k: curves.sum(axis=2).mean(axis=1) for k, curves in factored.items()}
    claims = {
        f"5x5_minus_{k}x{k}_{what}": paired_claim(values[5], values[k], "greater")
        for what, values in (("after_all_tasks", last), ("over_task_counts", mean))
        for k in VIEW_SIZES
        if k != 5
    }
    return {
        "five_by_five_transfers_best": {
            "reproduced": all(claim["reproduced"] for claim in claims.values()),
            "best_after_all_tasks": "{0}x{0}".format(max(VIEW_SIZES, key=lambda k: last[k].mean())),
            "best_averaged_over_task_counts": "{0}x{0}".format(max(VIEW_SIZES, key=lambda k: mean[k].mean())),
            **claims,
            **{f"auc_{k}x{k}_after_{n_max}": float(last[k].mean()) for k in VIEW_SIZES},
            **{
                f"transfer_ratio_{k}x{k}_after_{n_max}": table[label[k]][str(n_max)]["transfer_ratio"]["mean"]
                for k in VIEW_SIZES
            },
        },
        "rule": RULE,
    }


def _versus_tasks(out: Path, title: str, table: Mapping, label: Mapping[int, str], n_max: int) -> Path:
    """Total reward (AUC, std bars) against the number of training tasks, per view and baseline."""
    tasks = range(1, n_max + 1)
    series: dict[str, tuple[list[float], list[float]]] = {}
    for name in [label[k] for k in VIEW_SIZES] + ["perfect", "none"]:
        counts = [str(n) for n in tasks] if name in label.values() else ["1"] * n_max
        values = [table[name][n]["total_reward"] for n in counts]
        series[name] = ([v["mean"] for v in values], [v["std"] for v in values])
    return plot_metric_versus(
        list(tasks), series, out / "total_reward_vs_tasks.png", title, "training tasks", "total reward (AUC)"
    )


def report(args: GridsizeArgs, results: Mapping[Unit, object], out: Path) -> Outputs:
    """The outputs of the module docstring from the units' results."""
    runs = {
        k: [
            with_baselines(results[Unit("transfer", s, f"k{k}")], results, METHODS, suffix=f"_k{k}")
            for s in range(args.seeds)
        ]
        for k in VIEW_SIZES
    }
    n_max = args.train_domains
    shown = tasks_shown(n_max)
    label = {k: f"factored {k}x{k}" for k in VIEW_SIZES}
    factored = {k: np.stack([r.factored for r in runs[k]]) for k in VIEW_SIZES}
    baselines = {k: {name: np.stack([r.baselines[name] for r in runs[k]]) for name in METHODS} for k in VIEW_SIZES}
    # One table: factored per view, perfect and none (identical dynamics for every view: from the 5x5
    # runs), unfactored per view. Jumpstart and transfer ratio are against the same view's no-options runs.
    table = {}
    for k in VIEW_SIZES:
        per_view = method_table({label[k]: factored[k]}, baselines[k], args.threshold)
        table[label[k]] = per_view[label[k]]
        for name in ("unfactored",) + PHI_ABLATIONS:
            table[f"{name} {k}x{k}"] = per_view[name]
        if k == 5:
            table["perfect"], table["none"] = per_view["perfect"], per_view["none"]
    found = findings(factored, table, label)
    summary = {
        "experiment": EXPERIMENT.name,
        "dissertation": "section 4.4.1 and Appendix B",
        "args": config_of(args),
        "seeds": list(range(args.seeds)),
        "n_tasks": list(range(1, n_max + 1)),
        "methods": table,
        "factored_sets": {label[k]: phi_by_task(runs[k], n_max) for k in VIEW_SIZES},
        "findings": found,
        "stuck_executions_per_task": {label[k]: stuck_per_task(runs[k], n_max) for k in VIEW_SIZES},
        "skipped_test_options_per_task": {label[k]: skipped_per_task(runs[k], n_max) for k in VIEW_SIZES},
        "option_diagnostics": {label[k]: diagnostics_by_task(runs[k], n_max) for k in VIEW_SIZES},
        "phi_recovery": {label[k]: phi_recovery(runs[k], n_max) for k in VIEW_SIZES},
    }
    threshold = args.group_threshold()
    title = f"grid gridsize ({args.seeds} seeds, grouping {threshold.label if threshold else 'none'})"
    figures = []
    for k in VIEW_SIZES:
        figures += grid_figures(
            out, f"{title}: {k}x{k} view", label[k], factored[k], baselines[k], runs[k][0],
            curves_name=f"learning_curves_view{k}", every_task=False,
            tree_suffix=f"_view{k}", tree_note=f", {k}x{k} view",
        )
    comparison = {f"{label[k]}, {n_max} tasks": factored[k][:, n_max - 1] for k in VIEW_SIZES}
    comparison.update(baseline_labelled(baselines[5], ["perfect", "none"]))
    figures.append(
        lambda: plot_learning_curves(
            comparison, out / "gridsize_comparison.png", f"{title}: after {n_max} tasks", styles=STYLES
        )
    )
    figures.append(lambda: _versus_tasks(out, title, table, label, n_max))
    for k in VIEW_SIZES:
        recovery = summary["phi_recovery"][label[k]]["after_grouping"]
        figures.append(recovery_figure(out, f"phi_recovery_view{k}", recovery, f"{title}: phi recovery, {k}x{k} view"))
    lines = [
        f"grid gridsize: {args.seeds} seeds x {args.train_domains} training x {args.test_domains} test domains, "
        f"views {VIEW_SIZES}, {args.episodes} episodes",
        "\ntotal reward (area under the curve), mean ± std over seeds; n = number of training tasks:",
        *table_lines(table, shown),
    ]
    for k in VIEW_SIZES:
        heading = f"\n{k}x{k} view: phi after {n_max} tasks, most common over seeds:"
        lines += consensus_lines(heading, summary["factored_sets"][label[k]][str(n_max)])
    return Outputs(
        summary=summary,
        factored_sets={label[k]: per_seed_sets(runs[k]) for k in VIEW_SIZES},
        curves={
            **{f"factored_view{k}": factored[k] for k in VIEW_SIZES},
            **{f"{name}_view{k}": curves for k in VIEW_SIZES for name, curves in baselines[k].items()},
            "seeds": np.arange(args.seeds),
        },
        curves_readme="factored_view<k>: (seeds, training tasks, episodes) with a k x k view; <baseline>_view<k>: "
        "(seeds, episodes); averaged over each seed's test domains",
        figures=figures,
        lines=lines + findings_lines(found),
    )


def check(args: GridsizeArgs) -> None:
    check_domain_counts(args, 3)


EXPERIMENT = Experiment.of_units("grid gridsize", GridsizeArgs, PRESETS, units, run_unit, report, check, layout_record)
