"""`factored-skills grid grouping`: variable grouping in locally observable domains (§4.4.1, Fig. 4.6-4.8).

Protocol (per seed): the domains of the initial experiment, observed with the 5 x 5 egocentric view
``v1..v25`` appended to the global state. The four options are learned once, in the first training domain
(its optimal options). After each training domain the trees are refitted on all logs so far, Algorithm 1
gives φ, and Algorithm 2 groups it — handcrafted groups: agent (x, y, direction), one per key-door pair,
all vision cells — with threshold t = 1 variable or t = 50 % of the group. The factored options (the
first domain's options with I, β projected onto φ and their policies acting on the projected state) are
used in the next training domain and evaluated on the test domains. Each threshold runs its own loop;
baselines (perfect, none, unfactored) are shared. γ = 0.9, α = 0.15, ε = 0.05, 500 episodes of at most
500 steps, 20 seeds.

Expected (§4.4.1): t = 1 learns faster early (after 1 and 3 tasks); t = 50 % ends higher after 6.

Outputs in ``--out``: ``summary.json``, ``curves.npz``, ``factored_sets.json``, ``learning_curves_t1.png``
and ``learning_curves_t1_all.png`` (Fig. 4.6), ``learning_curves_half.png`` and
``learning_curves_half_all.png`` (Fig. 4.7), ``grouping_comparison.png`` (Fig. 4.8: 1, 3, 6 tasks, t = 1
dotted, t = 50 % solid) and ``tree_<variable>_after_<n>.png`` (t = 50 %, seed 0).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from factored_skills.experiments.common import config_of, format_phi, parse_args, write_json, write_npz
from factored_skills.experiments.grid_transfer import (
    GridRun,
    figure_variable,
    grid_units,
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
from factoring.grouping import HALF_GROUP, ONE_VARIABLE, GroupThreshold
from factoring.plots import plot_decision_tree, plot_learning_curves
from factoring.smdp import SMDPConfig
from factoring.sweep import Unit
from factoring.transfer import BASELINES

EXPERIMENT_CODE = 441  # dissertation section 4.4.1
THRESHOLDS: dict[str, GroupThreshold] = {"t1": ONE_VARIABLE, "half": HALF_GROUP}
LABELS = {"t1": "factored t=1", "half": "factored t=50%"}


@dataclass(frozen=True)
class GroupingArgs:
    """Variable grouping (§4.4.1): local-view options learned once, grouping threshold t = 1 vs t = 50 %."""

    seeds: int = 20
    """number of seeds (runs); seed i samples its own training and test domains"""
    train_domains: int = 6
    """training domains solved one after another (the number of tasks)"""
    test_domains: int = 5
    """test domains the factored options are evaluated on after each training domain"""
    view_size: int = 5
    """side of the egocentric local view (3, 5 or 7)"""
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
    out: str = "results/grid-grouping"
    """output directory"""

    def __post_init__(self) -> None:
        if not self.min_impurity_decrease >= 0.0:
            raise ValueError(f"--min-impurity-decrease must be >= 0, got {self.min_impurity_decrease}")
        if self.seeds < 1:
            raise ValueError(f"--seeds must be >= 1, got {self.seeds}")
        if self.view_size not in (3, 5, 7):
            raise ValueError(f"--view-size must be 3, 5 or 7, got {self.view_size}")
        if self.branch not in ("any", "executed"):
            raise ValueError(f"--branch must be 'any' or 'executed', got {self.branch!r}")
        if self.policy_scope not in ("reachable", "stage"):
            raise ValueError(f"--policy-scope must be 'reachable' or 'stage', got {self.policy_scope!r}")
        SMDPConfig(self.gamma, self.alpha, self.epsilon, self.episodes, self.max_steps)


PRESETS = {
    "paper": {},
    "quick": {"seeds": 2, "train_domains": 3, "test_domains": 2, "episodes": 200},
}


EXPERIMENT = "grid grouping"
ARGS = GroupingArgs


def units(args: GroupingArgs) -> list[Unit]:
    """Per seed: the transfer loop with each threshold, and each baseline (learned once per seed)."""
    return grid_units(args.seeds, list(THRESHOLDS), BASELINES)


def run_unit(args: GroupingArgs, unit: Unit) -> GridRun | np.ndarray:
    """One unit: a seed's transfer loop with one threshold (a :class:`GridRun`), or one baseline's curve."""
    if unit.stage == "baseline":
        return run_grid_baseline(args, unit.seed, unit.method, args.view_size, EXPERIMENT_CODE)
    return run_grid_transfer(
        args,
        unit.seed,
        view_size=args.view_size,
        protocol="learned_once",
        threshold=THRESHOLDS[unit.method],
        experiment_code=EXPERIMENT_CODE,
        tree_after=(1, args.train_domains) if unit.seed == 0 and unit.method == "half" else (),
    )


def main(argv: Sequence[str]) -> int:
    args, execution = parse_args(GroupingArgs, argv, "factored-skills grid grouping", PRESETS)
    sample_domains(args.suite_seed, 0, args.train_domains, args.test_domains, args.view_size)
    with Sweep(EXPERIMENT, args, execution, units(args)) as sweep:
        results = sweep.run(run_unit, args, units(args), EXPERIMENT)
    return report(args, results, sweep.out)


def report(args: GroupingArgs, results: dict[Unit, object], out: Path) -> int:
    """Write the outputs of the module docstring from the units' results, and print the findings."""
    per_seed = [
        {key: with_baselines(results[Unit("transfer", seed, key)], results, BASELINES) for key in THRESHOLDS}
        for seed in range(args.seeds)
    ]
    n_max = args.train_domains
    shown = tasks_shown(n_max)

    factored = {key: np.stack([seed_runs[key].factored for seed_runs in per_seed]) for key in THRESHOLDS}
    first_runs = [seed_runs["t1"] for seed_runs in per_seed]
    baselines = {
        name: np.stack([run.baselines[name] for run in first_runs]) for name in first_runs[0].baselines
    }
    write_npz(
        out / "curves.npz",
        {
            **{f"factored_{key}": curves for key, curves in factored.items()},
            **baselines,
            "seeds": np.arange(args.seeds),
            "curves_readme": np.array(
                "factored_t1 / factored_half: (seeds, training tasks, episodes) for grouping thresholds t=1 and "
                "t=50%; perfect/none/unfactored: (seeds, episodes); averaged over each seed's test domains"
            ),
        },
    )

    table = method_table({LABELS[k]: v for k, v in factored.items()}, baselines, args.threshold)

    def auc(key: str, n: int) -> float:
        return table[LABELS[key]][str(n)]["total_reward"]["mean"]

    def final(key: str, n: int) -> float:
        return table[LABELS[key]][str(n)]["asymptotic"]["mean"]

    early = [n for n in (1, 3) if n <= n_max]
    findings = {
        "t1_learns_faster_early": {
            "reproduced": all(auc("t1", n) > auc("half", n) for n in early),
            **{f"auc_t1_after_{n}": auc("t1", n) for n in early},
            **{f"auc_half_after_{n}": auc("half", n) for n in early},
        },
        f"half_ends_higher_after_{n_max}": {
            "reproduced": final("half", n_max) > final("t1", n_max),
            "asymptotic_half": final("half", n_max),
            "asymptotic_t1": final("t1", n_max),
            "auc_half": auc("half", n_max),
            "auc_t1": auc("t1", n_max),
        },
        "factored_vs_none": {
            key: {
                "auc_after_all": auc(key, n_max),
                "none_auc": table["none"]["1"]["total_reward"]["mean"],
                "perfect_auc": table["perfect"]["1"]["total_reward"]["mean"],
            }
            for key in THRESHOLDS
        },
    }
    summary = {
        "experiment": "grid grouping",
        "dissertation": "section 4.4.1, Fig. 4.6-4.8",
        "args": config_of(args),
        "seeds": list(range(args.seeds)),
        "n_tasks": list(range(1, n_max + 1)),
        "methods": table,
        "factored_sets": {
            LABELS[key]: {str(n): phi_consensus([r[key] for r in per_seed], n) for n in range(1, n_max + 1)}
            for key in THRESHOLDS
        },
        "findings": findings,
        "stuck_executions_per_task": {
            LABELS[key]: [float(np.mean([r[key].stuck[n] for r in per_seed])) for n in range(n_max)]
            for key in THRESHOLDS
        },
        "skipped_test_options_per_task": {
            LABELS[key]: skipped_per_task([r[key] for r in per_seed], n_max) for key in THRESHOLDS
        },
    }
    write_json(out / "summary.json", summary)
    write_json(
        out / "factored_sets.json", {LABELS[k]: per_seed_sets([r[k] for r in per_seed]) for k in THRESHOLDS}
    )

    base = baseline_labelled(baselines)
    title = f"grid grouping, {args.view_size}x{args.view_size} view ({args.seeds} seeds)"
    figures = []
    for key in THRESHOLDS:
        figures.append(
            plot_learning_curves(
                {**task_curves(LABELS[key], factored[key], shown), **base},
                out / f"learning_curves_{key}.png",
                f"{title}: {LABELS[key]}",
                styles=STYLES,
            )
        )
        figures.append(
            plot_learning_curves(
                {
                    **task_curves(LABELS[key], factored[key], range(1, n_max + 1)),
                    **baseline_labelled(baselines, ["perfect"]),
                },
                out / f"learning_curves_{key}_all.png",
                f"{title}: {LABELS[key]}, every number of tasks",
                shade=False,
                styles=STYLES,
            )
        )
    comparison = {}
    styles = dict(STYLES)
    for key, linestyle in (("t1", ":"), ("half", "-")):
        for n in shown:
            label = f"{LABELS[key]}, {n} task{'s' * (n > 1)}"
            comparison[label] = factored[key][:, n - 1]
            styles[label] = {"linestyle": linestyle, "color": f"C{shown.index(n)}"}
    figures.append(
        plot_learning_curves(
            comparison,
            out / "grouping_comparison.png",
            f"{title}: t=1 dotted, t=50% solid",
            shade=False,
            styles=styles,
        )
    )
    first = per_seed[0]["half"]
    variable = figure_variable(first.train_colours)
    for n, (tree, features) in sorted(first.trees.items()):
        figures.append(
            plot_decision_tree(
                tree,
                features,
                out / f"tree_{variable}_after_{n}.png",
                f"{variable} after {n} domain(s), t=50% (seed 0)",
            )
        )

    print(
        f"grid grouping: {args.seeds} seeds x {args.train_domains} training x {args.test_domains} test domains, "
        f"{args.view_size}x{args.view_size} view, {args.episodes} episodes"
    )
    print("\ntotal reward (area under the curve), mean ± std over seeds:")
    print_table(table, shown)
    for key in THRESHOLDS:
        run = per_seed[0][key]
        for n in sorted({1, n_max}):
            print(f"\n{LABELS[key]}: phi after {n} task(s), seed 0 (Algorithm 1 -> after grouping):")
            for option in sorted(run.factored_sets[n - 1]):
                raw = format_phi(run.raw_factored_sets[n - 1][option])
                print(f"  phi({option}) = {raw} -> {format_phi(run.factored_sets[n - 1][option])}")
    print("\nfindings:")
    for name, value in findings.items():
        print(f"  {name}: {value}")
    print("\nwrote:")
    for path in [out / "summary.json", out / "curves.npz", out / "factored_sets.json", *figures]:
        print(f"  {path}")
    return 0
