"""`factored-skills grid initial`: the initial experiments of dissertation §4.3 (Fig. 4.2 and 4.4).

Protocol (per seed): six training domains drawn from the suite's 50, five test domains from its 20. Each
training domain is solved with SMDP Q-learning and its four optimal options (from the second domain on,
with the φ learned so far applied to them, §3.2); every option execution is logged, the per-variable trees
are refitted on all logs so far and φ recomputed. After each training domain φ is applied to the *test
domains'* optimal options (projected initiation and termination sets, the test options' own policies) and
SMDP Q-learning runs in every test domain; curves are averaged over the test domains. Baselines in the same
test domains: perfect (the test domain's optimal options), none (primitives only) and unfactored (the
first training domain's options, unchanged — executable only where the full named state matches).
γ = 0.9, α = 0.15, ε = 0.05, 500 episodes of at most 500 steps, 20 seeds.

Expected (§4.3): factored beats no options after 1 task and approaches the optimal options by 6;
φ(getBlueKey) converges to {hasBlueKey}; φ(openBlueDoor) = {hasBlueKey, blueDoorOpen}.

Outputs in ``--out``: ``summary.json`` (metrics per method and number of tasks, φ consensus, findings),
``curves.npz`` (per-seed curves, described by its ``curves_readme`` entry), ``factored_sets.json`` (φ of
every option per seed and task count), ``learning_curves.png`` (after 1, 3, 6 tasks with ±1 std,
Fig. 4.2a), ``learning_curves_all.png`` (every task count, Fig. 4.2b), ``tree_<variable>_after_<n>.png``
(Fig. 4.4: the first training domain's key-B variable after 1 and after all training domains, seed 0).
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
    grid_units,
    run_grid_baseline,
    run_grid_transfer,
    sample_domains,
    with_baselines,
)
from factored_skills.experiments.reporting import (
    STYLES,
    baseline_labelled,
    colour_phi_findings,
    method_table,
    per_seed_sets,
    phi_consensus,
    print_phi,
    print_table,
    skipped_per_task,
    task_curves,
    tasks_shown,
)
from factored_skills.experiments.sweep import Sweep
from factoring.plots import plot_decision_tree, plot_learning_curves
from factoring.smdp import SMDPConfig
from factoring.sweep import Unit
from factoring.transfer import BASELINES

EXPERIMENT_CODE = 43  # dissertation section 4.3: keeps each experiment's random streams apart


@dataclass(frozen=True)
class InitialArgs:
    """Initial experiments (§4.3): learn φ on training domains, apply it to test domains' optimal options."""

    seeds: int = 20
    """number of seeds (runs); seed i samples its own training and test domains"""
    train_domains: int = 6
    """training domains solved one after another (the number of tasks)"""
    test_domains: int = 5
    """test domains the factored state sets are evaluated on after each training domain"""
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
    """where optimal options' policies are defined: 'reachable' states leading to the subgoal, or their 'stage'"""
    explore_with: str = "factored"
    """training domains after the first are explored with 'factored' options (§3.2) or their 'own' options"""
    threshold: float = 0.0
    """reward level of the time-to-threshold metric (rolling mean, window 10)"""
    out: str = "results/grid-initial"
    """output directory"""

    def __post_init__(self) -> None:
        if not self.min_impurity_decrease >= 0.0:
            raise ValueError(f"--min-impurity-decrease must be >= 0, got {self.min_impurity_decrease}")
        if self.seeds < 1:
            raise ValueError(f"--seeds must be >= 1, got {self.seeds}")
        for name, allowed in (
            ("branch", ("any", "executed")),
            ("policy_scope", ("reachable", "stage")),
            ("explore_with", ("factored", "own")),
        ):
            if getattr(self, name) not in allowed:
                raise ValueError(
                    f"--{name.replace('_', '-')} must be one of {allowed}, got {getattr(self, name)!r}"
                )
        SMDPConfig(self.gamma, self.alpha, self.epsilon, self.episodes, self.max_steps)


PRESETS = {
    "paper": {},
    "quick": {"seeds": 2, "train_domains": 3, "test_domains": 2, "episodes": 200},
}


EXPERIMENT = "grid initial"
ARGS = InitialArgs


def units(args: InitialArgs) -> list[Unit]:
    """Per seed: the factored transfer loop, and each baseline (perfect, none, unfactored)."""
    return grid_units(args.seeds, ["factored"], BASELINES)


def run_unit(args: InitialArgs, unit: Unit) -> GridRun | np.ndarray:
    """One unit: a seed's transfer loop (a :class:`GridRun`) or one baseline's curve."""
    if unit.stage == "baseline":
        return run_grid_baseline(args, unit.seed, unit.method, None, EXPERIMENT_CODE)
    return run_grid_transfer(
        args,
        unit.seed,
        view_size=None,
        protocol="per_domain",
        threshold=None,
        experiment_code=EXPERIMENT_CODE,
        tree_after=(1, args.train_domains) if unit.seed == 0 else (),
        explore_with=args.explore_with,
    )


def main(argv: Sequence[str]) -> int:
    args, execution = parse_args(InitialArgs, argv, "factored-skills grid initial", PRESETS)
    sample_domains(args.suite_seed, 0, args.train_domains, args.test_domains, None)  # bad sizes fail here
    with Sweep(EXPERIMENT, args, execution, units(args)) as sweep:
        results = sweep.run(run_unit, args, units(args), EXPERIMENT)
    return report(args, results, sweep.out)


def report(args: InitialArgs, results: dict[Unit, object], out: Path) -> int:
    """Write the outputs of the module docstring from the units' results, and print the findings."""
    runs = [with_baselines(results[Unit("transfer", seed, "factored")], results, BASELINES) for seed in range(args.seeds)]
    n_max = args.train_domains
    shown = tasks_shown(n_max)

    # Curves: (seeds, tasks, episodes) for factored, (seeds, episodes) for each baseline.
    factored = np.stack([run.factored for run in runs])
    baselines = {name: np.stack([run.baselines[name] for run in runs]) for name in runs[0].baselines}
    write_npz(
        out / "curves.npz",
        {
            "factored": factored,
            **baselines,
            "seeds": np.array([run.seed for run in runs]),
            "curves_readme": np.array(
                "factored: (seeds, training tasks, episodes); perfect/none/unfactored: (seeds, episodes); "
                "episode rewards averaged over each seed's test domains"
            ),
        },
    )

    # Metrics and the dissertation's findings.
    table = method_table({"factored": factored}, baselines, args.threshold)
    after_one, after_all = table["factored"]["1"], table["factored"][str(n_max)]
    none_auc = table["none"]["1"]["total_reward"]["mean"]
    perfect_auc = table["perfect"]["1"]["total_reward"]["mean"]
    gap = perfect_auc - none_auc or float("nan")  # no gap to close (tiny budgets): NaN, written as null
    findings = {
        "factored_beats_none_after_1_task": {
            "reproduced": bool(after_one["total_reward"]["mean"] > none_auc),
            "factored_auc": after_one["total_reward"]["mean"],
            "none_auc": none_auc,
        },
        f"factored_approaches_perfect_by_{n_max}_tasks": {
            "gap_closed": (after_all["total_reward"]["mean"] - none_auc) / gap,
            "gap_closed_after_1_task": (after_one["total_reward"]["mean"] - none_auc) / gap,
            "factored_auc": after_all["total_reward"]["mean"],
            "perfect_auc": perfect_auc,
            "note": "gap_closed = (AUC_factored - AUC_none) / (AUC_perfect - AUC_none); 1 = as good as perfect",
        },
        f"phi_after_{n_max}_tasks": colour_phi_findings(runs, n_max),
    }
    summary = {
        "experiment": "grid initial",
        "dissertation": "section 4.3, Fig. 4.2 and 4.4",
        "args": config_of(args),
        "seeds": [run.seed for run in runs],
        "n_tasks": list(range(1, n_max + 1)),
        "methods": table,
        "factored_sets": {str(n): phi_consensus(runs, n) for n in range(1, n_max + 1)},
        "findings": findings,
        "stuck_executions_per_task": [float(np.mean([r.stuck[n] for r in runs])) for n in range(n_max)],
        "skipped_test_options_per_task": skipped_per_task(runs, n_max),
    }
    write_json(out / "summary.json", summary)
    write_json(out / "factored_sets.json", per_seed_sets(runs))

    # Figures.
    title = f"grid initial ({len(runs)} seeds, {args.test_domains} test domains each)"
    figures = [
        plot_learning_curves(
            {**task_curves("factored", factored, shown), **baseline_labelled(baselines)},
            out / "learning_curves.png",
            title,
            styles=STYLES,
        ),
        plot_learning_curves(
            {
                **task_curves("factored", factored, range(1, n_max + 1)),
                **baseline_labelled(baselines, ["perfect"]),
            },
            out / "learning_curves_all.png",
            title + ": every number of tasks",
            shade=False,
            styles=STYLES,
        ),
    ]
    first = runs[0]
    variable = figure_variable(first.train_colours)
    for n, (tree, features) in sorted(first.trees.items()):
        figures.append(
            plot_decision_tree(
                tree,
                features,
                out / f"tree_{variable}_after_{n}.png",
                f"{variable} after {n} training domain{'s' * (n > 1)} (seed {first.seed})",
            )
        )

    # Report.
    print(
        f"grid initial: {len(runs)} seeds x {args.train_domains} training x {args.test_domains} test domains, "
        f"{args.episodes} episodes"
    )
    print("\ntotal reward (area under the curve), mean ± std over seeds:")
    print_table(table, shown)
    for n in sorted({1, n_max}):
        print_phi(
            f"\nphi after {n} task(s), seed {first.seed}, training colours {first.train_colours[:n]}:",
            first.factored_sets[n - 1],
        )
    print(f"\nphi after {n_max} tasks, most common over seeds:")
    for option, entry in summary["factored_sets"][str(n_max)].items():
        print(
            f"  phi({option}) = {{{', '.join(entry['most_common'])}}}  [{entry['seeds']}/{entry['of']} seeds]"
        )
    print("\nfindings:")
    for name, value in findings.items():
        print(f"  {name}: {value}")
    print("\nwrote:")
    for path in [out / "summary.json", out / "curves.npz", out / "factored_sets.json", *figures]:
        print(f"  {path}")
    return 0
