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

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from factored_skills.experiments.common import config_of, parse_args, write_json, write_npz
from factored_skills.experiments.grid_transfer import (
    GridRun,
    figure_variable,
    run_grid_baseline,
    run_grid_transfer,
    sample_domains,
    with_baselines,
)
from factored_skills.experiments.reporting import (
    STYLES,
    baseline_labelled,
    method_table,
    per_seed_sets,
    phi_consensus,
    print_table,
    skipped_per_task,
    task_curves,
    tasks_shown,
)
from factored_skills.experiments.sweep import Sweep
from factoring.grouping import GroupThreshold
from factoring.plots import plot_decision_tree, plot_learning_curves, plot_metric_versus
from factoring.smdp import SMDPConfig
from factoring.sweep import Unit
from factoring.transfer import BASELINES

EXPERIMENT_CODE = 442  # Appendix B (after section 4.4.1)
VIEW_SIZES = (3, 5, 7)


@dataclass(frozen=True)
class GridsizeArgs:
    """Local view size (App. B): the grouping loop with 3x3, 5x5 and 7x7 egocentric views."""

    seeds: int = 20
    """number of seeds (runs); seed i samples its own training and test domains"""
    train_domains: int = 6
    """training domains solved one after another (the number of tasks)"""
    test_domains: int = 5
    """test domains the factored options are evaluated on after each training domain"""
    grouping: str = "half"
    """grouping threshold of Algorithm 2: 'half' (t = 50 %), 'one' (t = 1) or a fraction / count"""
    episodes: int = 500
    """SMDP Q-learning episodes per domain"""
    max_steps: int = 500
    """episode cap in primitive steps"""
    gamma: float = 0.9
    """discount factor"""
    alpha: float = 0.15
    """learning rate"""
    epsilon: float = 0.05
    """epsilon of epsilon-greedy selection"""
    suite_seed: int = 0
    """seed of the 50 + 20 layout suite the domains are drawn from"""
    min_impurity_decrease: float = 0.02
    """CART pruning of every variable's tree (0 = fully grown, the dissertation's unstated default)"""
    branch: str = "any"
    """Algorithm 1 reading: 'any' option column on a path to a 'changed' leaf, or the 'executed' side only"""
    policy_scope: str = "reachable"
    """where the first domain's option policies are defined before projection: 'reachable' or 'stage'"""
    threshold: float = 0.0
    """reward level of the time-to-threshold metric (rolling mean, window 10)"""
    out: str = "results/grid-gridsize"
    """output directory"""

    def __post_init__(self) -> None:
        if not self.min_impurity_decrease >= 0.0:
            raise ValueError(f"--min-impurity-decrease must be >= 0, got {self.min_impurity_decrease}")
        if self.seeds < 1:
            raise ValueError(f"--seeds must be >= 1, got {self.seeds}")
        GroupThreshold.parse(self.grouping)
        if self.branch not in ("any", "executed"):
            raise ValueError(f"--branch must be 'any' or 'executed', got {self.branch!r}")
        if self.policy_scope not in ("reachable", "stage"):
            raise ValueError(f"--policy-scope must be 'reachable' or 'stage', got {self.policy_scope!r}")
        SMDPConfig(self.gamma, self.alpha, self.epsilon, self.episodes, self.max_steps)


PRESETS = {
    "paper": {},
    "quick": {"seeds": 2, "train_domains": 3, "test_domains": 2, "episodes": 200},
}


EXPERIMENT = "grid gridsize"
ARGS = GridsizeArgs


def units(args: GridsizeArgs) -> list[Unit]:
    """Per seed: the transfer loop with each view size (``k3``, ``k5``, ``k7``), then each baseline in
    each view (``none_k5``, ...): the baselines see the local view too, so they differ by size."""
    transfer = [Unit("transfer", seed, f"k{k}") for seed in range(args.seeds) for k in VIEW_SIZES]
    baselines = [
        Unit("baseline", seed, f"{method}_k{k}")
        for seed in range(args.seeds)
        for k in VIEW_SIZES
        for method in BASELINES
    ]
    return transfer + baselines


def run_unit(args: GridsizeArgs, unit: Unit) -> GridRun | np.ndarray:
    """One unit: a seed's transfer loop in one view size (a :class:`GridRun`), or one baseline's curve."""
    if unit.stage == "baseline":
        method, size = unit.method.rsplit("_k", 1)
        return run_grid_baseline(args, unit.seed, method, int(size), EXPERIMENT_CODE)
    return run_grid_transfer(
        args,
        unit.seed,
        view_size=int(unit.method[1:]),
        protocol="learned_once",
        threshold=GroupThreshold.parse(args.grouping),
        experiment_code=EXPERIMENT_CODE,
        tree_after=(1, args.train_domains) if unit.seed == 0 else (),
    )


def main(argv: Sequence[str]) -> int:
    args, execution = parse_args(GridsizeArgs, argv, "factored-skills grid gridsize", PRESETS)
    sample_domains(args.suite_seed, 0, args.train_domains, args.test_domains, 3)
    with Sweep(EXPERIMENT, args, execution, units(args)) as sweep:
        results = sweep.run(run_unit, args, units(args), EXPERIMENT)
    return report(args, results, sweep.out)


def report(args: GridsizeArgs, results: dict[Unit, object], out: Path) -> int:
    """Write the outputs of the module docstring from the units' results, and print the findings."""
    per_seed = [
        {
            k: with_baselines(results[Unit("transfer", seed, f"k{k}")], results, BASELINES, suffix=f"_k{k}")
            for k in VIEW_SIZES
        }
        for seed in range(args.seeds)
    ]
    n_max = args.train_domains
    shown = tasks_shown(n_max)

    label = {k: f"factored {k}x{k}" for k in VIEW_SIZES}
    factored = {k: np.stack([r[k].factored for r in per_seed]) for k in VIEW_SIZES}
    baselines = {
        k: {name: np.stack([r[k].baselines[name] for r in per_seed]) for name in per_seed[0][k].baselines}
        for k in VIEW_SIZES
    }
    write_npz(
        out / "curves.npz",
        {
            **{f"factored_view{k}": factored[k] for k in VIEW_SIZES},
            **{f"{name}_view{k}": curves for k in VIEW_SIZES for name, curves in baselines[k].items()},
            "seeds": np.arange(args.seeds),
            "curves_readme": np.array(
                "factored_view<k>: (seeds, training tasks, episodes) with a k x k view; <baseline>_view<k>: "
                "(seeds, episodes); averaged over each seed's test domains"
            ),
        },
    )

    # One table: factored per view, perfect and none (identical dynamics for every view: from the 5x5
    # runs), unfactored per view. Jumpstart and transfer ratio are against the same view's no-options runs.
    table = {}
    for k in VIEW_SIZES:
        per_view = method_table({label[k]: factored[k]}, baselines[k], args.threshold)
        table[label[k]] = per_view[label[k]]
        table[f"unfactored {k}x{k}"] = per_view["unfactored"]
        if k == 5:
            table["perfect"], table["none"] = per_view["perfect"], per_view["none"]

    def auc(k: int, n: int) -> float:
        return table[label[k]][str(n)]["total_reward"]["mean"]

    best_final = max(VIEW_SIZES, key=lambda k: auc(k, n_max))
    best_mean = max(VIEW_SIZES, key=lambda k: np.mean([auc(k, n) for n in range(1, n_max + 1)]))
    findings = {
        "five_by_five_transfers_best": {
            "reproduced": best_final == 5 and best_mean == 5,
            "best_after_all_tasks": f"{best_final}x{best_final}",
            "best_averaged_over_task_counts": f"{best_mean}x{best_mean}",
            **{f"auc_{k}x{k}_after_{n_max}": auc(k, n_max) for k in VIEW_SIZES},
            **{
                f"transfer_ratio_{k}x{k}_after_{n_max}": table[label[k]][str(n_max)]["transfer_ratio"]["mean"]
                for k in VIEW_SIZES
            },
        }
    }
    summary = {
        "experiment": "grid gridsize",
        "dissertation": "section 4.4.1 and Appendix B",
        "args": config_of(args),
        "seeds": list(range(args.seeds)),
        "n_tasks": list(range(1, n_max + 1)),
        "methods": table,
        "factored_sets": {
            label[k]: {str(n): phi_consensus([r[k] for r in per_seed], n) for n in range(1, n_max + 1)}
            for k in VIEW_SIZES
        },
        "findings": findings,
        "stuck_executions_per_task": {
            label[k]: [float(np.mean([r[k].stuck[n] for r in per_seed])) for n in range(n_max)]
            for k in VIEW_SIZES
        },
        "skipped_test_options_per_task": {
            label[k]: skipped_per_task([r[k] for r in per_seed], n_max) for k in VIEW_SIZES
        },
    }
    write_json(out / "summary.json", summary)
    write_json(
        out / "factored_sets.json", {label[k]: per_seed_sets([r[k] for r in per_seed]) for k in VIEW_SIZES}
    )

    title = f"grid gridsize ({args.seeds} seeds, grouping {GroupThreshold.parse(args.grouping).label})"
    figures = []
    for k in VIEW_SIZES:
        figures.append(
            plot_learning_curves(
                {**task_curves(label[k], factored[k], shown), **baseline_labelled(baselines[k])},
                out / f"learning_curves_view{k}.png",
                f"{title}: {k}x{k} view",
                styles=STYLES,
            )
        )
    comparison = {f"{label[k]}, {n_max} tasks": factored[k][:, n_max - 1] for k in VIEW_SIZES}
    comparison.update(baseline_labelled(baselines[5], ["perfect", "none"]))
    figures.append(
        plot_learning_curves(
            comparison, out / "gridsize_comparison.png", f"{title}: after {n_max} tasks", styles=STYLES
        )
    )
    series = {
        label[k]: (
            [table[label[k]][str(n)]["total_reward"]["mean"] for n in range(1, n_max + 1)],
            [table[label[k]][str(n)]["total_reward"]["std"] for n in range(1, n_max + 1)],
        )
        for k in VIEW_SIZES
    }
    for name in ("perfect", "none"):
        series[name] = (
            [table[name]["1"]["total_reward"]["mean"]] * n_max,
            [table[name]["1"]["total_reward"]["std"]] * n_max,
        )
    figures.append(
        plot_metric_versus(
            list(range(1, n_max + 1)),
            series,
            out / "total_reward_vs_tasks.png",
            title,
            "training tasks",
            "total reward (AUC)",
        )
    )
    for k in VIEW_SIZES:
        first = per_seed[0][k]
        variable = figure_variable(first.train_colours)
        for n, (tree, features) in sorted(first.trees.items()):
            figures.append(
                plot_decision_tree(
                    tree,
                    features,
                    out / f"tree_{variable}_after_{n}_view{k}.png",
                    f"{variable} after {n} domain(s), {k}x{k} view (seed 0)",
                )
            )

    print(
        f"grid gridsize: {args.seeds} seeds x {args.train_domains} training x {args.test_domains} test domains, "
        f"views {VIEW_SIZES}, {args.episodes} episodes"
    )
    print("\ntotal reward (area under the curve), mean ± std over seeds:")
    print_table(table, shown)
    print(f"\nphi after {n_max} tasks, most common over seeds:")
    for k in VIEW_SIZES:
        for option, entry in summary["factored_sets"][label[k]][str(n_max)].items():
            names = entry["most_common"]
            cells = sum(1 for v in names if v.startswith("v") and v[1:].isdigit())
            plain = [v for v in names if not (v.startswith("v") and v[1:].isdigit())]
            print(
                f"  {k}x{k} phi({option}) = {{{', '.join(plain)}{', ' if plain and cells else ''}{f'{cells} cells v*' if cells else ''}}}"
                f"  [{entry['seeds']}/{entry['of']} seeds]"
            )
    print("\nfindings:")
    for name, value in findings.items():
        print(f"  {name}: {value}")
    print("\nwrote:")
    for path in [out / "summary.json", out / "curves.npz", out / "factored_sets.json", *figures]:
        print(f"  {path}")
    return 0
