"""`factored-skills grid initial`: the initial experiments of dissertation §4.3 (Fig. 4.2 and 4.4).

Protocol (per seed): six training domains drawn from the suite's 50, five test domains from its 20. Each
training domain is solved with SMDP Q-learning and its four optimal options (from the second domain on,
with the φ learned so far applied to them, §3.2); every option execution is logged, the per-variable trees
are refitted on all logs so far and φ recomputed. After each training domain φ is applied to the *test
domains'* optimal options (projected initiation and termination sets, the test options' own policies) and
SMDP Q-learning runs in every test domain; curves are averaged over the test domains. Baselines in the same
test domains: perfect (the test domain's optimal options), none (primitives only) and unfactored (the
first training domain's options, unchanged — executable only where the full named state matches).
γ = 0.9, α = 0.15, ε = 0.05, 500 episodes of at most 500 steps, 20 seeds. With ``--door-initiation
key_stage`` every domain's door options are also initiable before their key is held (p. 20's "(0, 0)"), so
executions from both sides of hasKey reach the trees.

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

from factored_skills.experiments.args import GridSuiteArgs, LearnerArgs, RunArgs
from factored_skills.experiments.grid.report import (
    colour_phi_findings,
    grid_figures,
    grid_outputs,
    grid_summary,
)
from factored_skills.experiments.grid.transfer import (
    GridRun,
    GridSetting,
    GridUnits,
    grid_experiment,
    stacked,
)
from factored_skills.experiments.method_tables import gap_closed, method_table
from factored_skills.experiments.outputs import Outputs, consensus_lines, phi_lines
from factored_skills.experiments.phi_controls import control_findings
from factored_skills.experiments.phi_recovery import recovery_figure
from factored_skills.experiments.tree_args import GridTreeArgs
from factoring.statistics import RULE, paired_claim
from factoring.sweep import Unit
from minigrid_like.options import DOOR_INITIATIONS

EXPERIMENT_CODE = 43  # dissertation section 4.3: keeps each experiment's random streams apart


@dataclass(frozen=True)
class InitialArgs(GridTreeArgs, GridSuiteArgs, LearnerArgs, RunArgs):
    """Initial experiments (§4.3): learn φ on training domains, apply it to test domains' optimal options."""

    CHOICES: ClassVar = {"explore_with": ("factored", "own"), "door_initiation": DOOR_INITIATIONS}
    RECORDED_WHEN_SET: ClassVar = ("door_initiation",)

    phi_learner: str = "cmi"
    """how phi is learned from the logs: 'cmi' per-option G-tests (chosen on the validation layouts), or
    'cart' trees + Algorithm 1 (the dissertation's)"""
    explore_with: str = "factored"
    """training domains after the first are explored with 'factored' options (§3.2) or their 'own' options"""
    door_initiation: str = "key_held"
    """door options initiable once their key is 'key_held', or from the 'key_stage' on (p. 20's (0, 0)), so
    that the trees can learn hasKey as the door's precondition"""
    out: str = "results/grid-initial"


def settings(args: InitialArgs) -> dict[str, GridSetting]:
    """One setting, run per seed beside each baseline (perfect, none, unfactored) and φ ablation (oracle,
    random): the global state, the test domains' own options factored, door options initiable as
    ``--door-initiation`` says (in training and test domains, and for the baselines' options)."""
    return {
        "factored": GridSetting(None, args.explore_with, "own", None, door_initiation=args.door_initiation)  # type: ignore[arg-type]
    }


UNITS = GridUnits(EXPERIMENT_CODE, settings)


def findings(
    factored: np.ndarray, baselines: Mapping[str, np.ndarray], table: Mapping, runs: list[GridRun]
) -> dict:
    """§4.3, by the rule of :mod:`factoring.statistics`: factored beats none after 1 task; it rises toward
    perfect by the last task (AUC after the last task above AUC after 1); the learned φ against its
    controls (:mod:`factored_skills.experiments.phi_controls`); φ as in §3.1.1."""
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
        **control_findings(auc, {name: curves.sum(axis=-1) for name, curves in baselines.items()}),
        f"phi_after_{n_max}_tasks": colour_phi_findings(runs, n_max),
        "rule": RULE,
    }


def report(args: InitialArgs, results: Mapping[Unit, object], out: Path) -> Outputs:
    """The outputs of the module docstring from the units' results."""
    runs = UNITS.runs(args, results)["factored"]
    n_max = args.n_train
    factored, baselines = stacked(runs)
    table = method_table({"factored": factored}, baselines, args.threshold)
    found = findings(factored, baselines, table, runs)
    summary = grid_summary(args, EXPERIMENT.name, "section 4.3, Fig. 4.2 and 4.4", table, found, runs)
    first = runs[0]
    lines = []
    for n in sorted({1, n_max}):
        title = f"\nphi after {n} task(s), seed {first.seed}, training colours {first.train_colours[:n]}:"
        lines += phi_lines(title, first.factored_sets[n - 1])
    lines += consensus_lines(
        f"\nphi after {n_max} tasks, most common over seeds:", summary["factored_sets"][str(n_max)]
    )
    title = f"grid initial ({len(runs)} seeds, {args.n_test} test domains each)"
    return grid_outputs(
        args,
        summary,
        runs,
        "",
        lines,
        curves={"factored": factored, **baselines},
        curves_readme="factored: (seeds, training tasks, episodes); perfect/none/unfactored: (seeds, episodes); "
        "episode rewards averaged over each seed's test domains",
        figures=grid_figures(out, title, "factored", factored, baselines, first)
        + [
            recovery_figure(
                out, "phi_recovery", summary["phi_recovery"]["algorithm_1"], title + ": phi recovery"
            )
        ],
        out=out,
    )


EXPERIMENT = grid_experiment("grid initial", InitialArgs, UNITS, report)
