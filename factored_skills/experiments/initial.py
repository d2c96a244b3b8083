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

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np

from factored_skills.experiments.args import GridSuiteArgs, GridTreeArgs, LearnerArgs, RunArgs, config_of
from factored_skills.experiments.grid_transfer import (
    GridRun,
    check_domain_counts,
    layout_record,
    grid_units,
    run_grid_baseline,
    run_grid_transfer,
    with_baselines,
)
from factored_skills.experiments.outputs import Outputs, consensus_lines, findings_lines, phi_lines, table_lines
from factored_skills.experiments.reporting import (
    diagnostics_by_task,
    gap_closed,
    grid_figures,
    method_table,
    per_seed_sets,
    phi_recovery,
    recovery_figure,
    phi_by_task,
    colour_phi_findings,
    skipped_per_task,
    stuck_per_task,
    tasks_shown,
)
from factored_skills.experiments.spec import Experiment
from factoring.evaluation import BASELINES, PHI_ABLATIONS
from factoring.statistics import RULE, paired_claim
from factoring.sweep import Unit

METHODS = BASELINES + PHI_ABLATIONS
EXPERIMENT_CODE = 43  # dissertation section 4.3: keeps each experiment's random streams apart


@dataclass(frozen=True)
class InitialArgs(GridTreeArgs, GridSuiteArgs, LearnerArgs, RunArgs):
    """Initial experiments (§4.3): learn φ on training domains, apply it to test domains' optimal options."""

    CHOICES: ClassVar = {"explore_with": ("factored", "own")}

    explore_with: str = "factored"
    """training domains after the first are explored with 'factored' options (§3.2) or their 'own' options"""
    out: str = "results/grid-initial"


PRESETS = {
    "paper": {},
    "quick": {"seeds": 2, "train_domains": 3, "test_domains": 2, "episodes": 200},
}


def units(args: InitialArgs) -> list[Unit]:
    """Per seed: the factored transfer loop, and each baseline (perfect, none, unfactored) and φ ablation
    (oracle, random)."""
    return grid_units(args.seeds, ["factored"], METHODS)


def run_unit(args: InitialArgs, unit: Unit) -> GridRun | np.ndarray:
    """One unit: a seed's transfer loop (a :class:`GridRun`) or one baseline's curve."""
    if unit.stage == "baseline":
        return run_grid_baseline(args, unit.seed, unit.method, None, EXPERIMENT_CODE, "own")
    return run_grid_transfer(
        args,
        unit.seed,
        view_size=None,
        explore=args.explore_with,  # type: ignore[arg-type]
        test_options="own",
        threshold=None,
        experiment_code=EXPERIMENT_CODE,
        tree_after=(1, args.train_domains) if unit.seed == 0 else (),
    )


def findings(factored: np.ndarray, baselines: Mapping[str, np.ndarray], table: Mapping, runs: list[GridRun]) -> dict:
    """§4.3, by the rule of :mod:`factoring.statistics`: factored beats none after 1 task; it rises toward
    perfect by the last task (AUC after the last task above AUC after 1); φ as in §3.1.1."""
    n_max = factored.shape[1]
    auc = factored.sum(axis=2)  # (seeds, tasks)
    none = baselines["none"].sum(axis=1)
    return {
        "factored_beats_none_after_1_task": {
            **paired_claim(auc[:, 0], none, "greater"),
            "factored_auc": float(auc[:, 0].mean()),
            "none_auc": float(none.mean()),
        },
        f"factored_approaches_perfect_by_{n_max}_tasks": {
            **paired_claim(auc[:, -1], auc[:, 0], "greater"),
            "claim": f"AUC after {n_max} tasks > AUC after 1 task",
            "gap_closed": gap_closed(table, "factored", n_max),
            "gap_closed_after_1_task": gap_closed(table, "factored", 1),
            "factored_auc": float(auc[:, -1].mean()),
            "perfect_auc": float(baselines["perfect"].sum(axis=1).mean()),
            "note": "gap_closed = (AUC_factored - AUC_none) / (AUC_perfect - AUC_none); 1 = as good as perfect",
        },
        f"phi_after_{n_max}_tasks": colour_phi_findings(runs, n_max),
        "rule": RULE,
    }


def report(args: InitialArgs, results: Mapping[Unit, object], out: Path) -> Outputs:
    """The outputs of the module docstring from the units' results."""
    runs = [with_baselines(results[Unit("transfer", s, "factored")], results, METHODS) for s in range(args.seeds)]
    n_max = args.train_domains
    factored = np.stack([run.factored for run in runs])
    baselines = {name: np.stack([run.baselines[name] for run in runs]) for name in runs[0].baselines}
    table = method_table({"factored": factored}, baselines, args.threshold)
    found = findings(factored, baselines, table, runs)
    summary = {
        "experiment": EXPERIMENT.name,
        "dissertation": "section 4.3, Fig. 4.2 and 4.4",
        "args": config_of(args),
        "seeds": [run.seed for run in runs],
        "n_tasks": list(range(1, n_max + 1)),
        "methods": table,
        "factored_sets": phi_by_task(runs, n_max),
        "findings": found,
        "stuck_executions_per_task": stuck_per_task(runs, n_max),
        "skipped_test_options_per_task": skipped_per_task(runs, n_max),
        "option_diagnostics": diagnostics_by_task(runs, n_max),
        "phi_recovery": phi_recovery(runs, n_max),
    }
    first = runs[0]
    lines = [
        f"grid initial: {len(runs)} seeds x {args.train_domains} training x {args.test_domains} test domains, "
        f"{args.episodes} episodes",
        "\ntotal reward (area under the curve), mean ± std over seeds; n = number of training tasks:",
        *table_lines(table, tasks_shown(n_max)),
    ]
    for n in sorted({1, n_max}):
        title = f"\nphi after {n} task(s), seed {first.seed}, training colours {first.train_colours[:n]}:"
        lines += phi_lines(title, first.factored_sets[n - 1])
    lines += consensus_lines(f"\nphi after {n_max} tasks, most common over seeds:", summary["factored_sets"][str(n_max)])
    title = f"grid initial ({len(runs)} seeds, {args.test_domains} test domains each)"
    return Outputs(
        summary=summary,
        factored_sets=per_seed_sets(runs),
        curves={"factored": factored, **baselines, "seeds": np.array([run.seed for run in runs])},
        curves_readme="factored: (seeds, training tasks, episodes); perfect/none/unfactored: (seeds, episodes); "
        "episode rewards averaged over each seed's test domains",
        figures=grid_figures(out, title, "factored", factored, baselines, first)
        + [recovery_figure(out, "phi_recovery", summary["phi_recovery"]["algorithm_1"], title + ": phi recovery")],
        lines=lines + findings_lines(found),
    )


def check(args: InitialArgs) -> None:
    check_domain_counts(args, None)


EXPERIMENT = Experiment.of_units("grid initial", InitialArgs, PRESETS, units, run_unit, report, check, layout_record)
