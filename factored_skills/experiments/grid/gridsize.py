"""`factored-skills grid gridsize`: the size of the local view (§4.4.1 and Appendix B).

Protocol (per seed): the grouping experiment's loop (options learned once in the first training domain,
φ refined and grouped after each domain, policies acting on the projected state) for egocentric views of
3 x 3, 5 x 5 and 7 x 7 cells, with one grouping threshold (t = 50 % by default; the dissertation does not
say which one Appendix B used), testing the options ``--test-options`` names (the first domain's by default,
or each test domain's own with ``own``). Baselines are learned per view size (the observation differs, so the
unfactored options do). γ = 0.9, α = 0.15, ε = 0.05, 500 episodes of at most 500 steps, 20 seeds.

Expected (§4.4.1, App. B): the 5 x 5 view transfers best — a smaller view matches across domains more
often but its options travel less far; a larger one rarely matches.

Outputs in ``--out``: ``summary.json``, ``curves.npz``, ``factored_sets.json``,
``learning_curves_view<k>.png`` per view (1, 3, 6 tasks with ±1 std), ``gridsize_comparison.png`` (every
view after the last task), ``total_reward_vs_tasks.png`` (every grid experiment's figure: AUC with 95 %
CI bars per method — each view's factored, unfactored and ablation rows, perfect, none — and task count)
and ``tree_<variable>_after_<n>_view<k>.png`` (seed 0).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from factored_skills.experiments.grid.arguments import GridsizeArgs
from factored_skills.experiments.grid.report import grid_figures, grid_outputs, grid_summary
from factored_skills.experiments.grid.transfer import GridSetting, GridUnits, grid_experiment, stacked
from factored_skills.experiments.method_tables import STYLES, baseline_labelled, method_table
from factored_skills.experiments.outputs import Outputs, consensus_lines
from factored_skills.experiments.phi_controls import control_findings, per_setting_finding
from factored_skills.experiments.phi_recovery import recovery_figure
from factored_skills.experiments.primary import Primary, learned_vs_hand_frame
from factoring import methods as registry
from factoring.plots import plot_learning_curves
from factoring.statistics import RULE, paired_claim
from factoring.sweep import Unit

EXPERIMENT_CODE = 442  # Appendix B (after section 4.4.1)
VIEW_SIZES = (3, 5, 7)


def settings(args: GridsizeArgs) -> dict[str, GridSetting]:
    """One setting per view size (``k3``, ``k5``, ``k7``), each with its own baselines (``none_k5``, ...):
    the baselines see the local view too, so they differ by size. Test domains learn with the options
    ``--test-options`` names."""
    threshold = args.group_threshold()
    return {
        f"k{k}": GridSetting(
            k, args.exploration(), args.test_options, threshold, portable=args.portable_setting()
        )  # type: ignore[arg-type]
        for k in VIEW_SIZES
    }


UNITS = GridUnits(EXPERIMENT_CODE, settings, baselines_per_setting=True)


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


def report(args: GridsizeArgs, results: Mapping[Unit, object], out: Path) -> Outputs:
    """The outputs of the module docstring from the units' results."""
    by_name = UNITS.runs(args, results)
    runs = {k: by_name[f"k{k}"] for k in VIEW_SIZES}
    n_max = args.n_train
    label = {k: f"factored {k}x{k}" for k in VIEW_SIZES}
    factored = {k: stacked(runs[k])[0] for k in VIEW_SIZES}
    baselines = {k: stacked(runs[k])[1] for k in VIEW_SIZES}
    # One table: factored per view, perfect and none (identical dynamics for every view: from the 5x5
    # runs), unfactored per view. Jumpstart and transfer ratio are against the same view's no-options runs.
    table = {}
    for k in VIEW_SIZES:
        per_view = method_table({label[k]: factored[k]}, baselines[k], args.threshold)
        table[label[k]] = per_view[label[k]]
        for name in (m.name for m in registry.compared() if m.name not in ("perfect", "none")):
            if name not in per_view:  # a control that does not apply to this reading (the hand frame)
                continue
            table[f"{name} {k}x{k}"] = per_view[name]
        if k == 5:
            table["perfect"], table["none"] = per_view["perfect"], per_view["none"]
    found = findings(factored, table, label)
    controls = {
        label[k]: control_findings(
            factored[k].sum(axis=-1), {n: c.sum(axis=-1) for n, c in baselines[k].items()}
        )
        for k in VIEW_SIZES
    }
    hand = per_setting_finding(controls, "learned_phi_vs_hand_frame")
    found = {
        **{k: v for k, v in found.items() if k != "rule"},
        "learned_phi_controls": controls,
        **({"learned_phi_vs_hand_frame": hand} if hand else {}),
        "rule": found["rule"],
    }
    labelled = {label[k]: runs[k] for k in VIEW_SIZES}
    summary = grid_summary(args, EXPERIMENT.name, "section 4.4.1 and Appendix B", table, found, labelled)
    threshold = args.group_threshold()
    title = f"grid gridsize ({args.seeds} seeds, grouping {threshold.label if threshold else 'none'})"
    figures = []
    for k in VIEW_SIZES:
        figures += grid_figures(
            out,
            f"{title}: {k}x{k} view",
            label[k],
            factored[k],
            baselines[k],
            runs[k][0],
            curves_name=f"learning_curves_view{k}",
            every_task=False,
            tree_suffix=f"_view{k}",
            tree_note=f", {k}x{k} view",
        )
    comparison = {f"{label[k]}, {n_max} tasks": factored[k][:, n_max - 1] for k in VIEW_SIZES}
    comparison.update(baseline_labelled(baselines[5], ["perfect", "none"]))
    figures.append(
        lambda: plot_learning_curves(
            comparison, out / "gridsize_comparison.png", f"{title}: after {n_max} tasks", styles=STYLES
        )
    )
    for k in VIEW_SIZES:
        recovery = summary["phi_recovery"][label[k]]["after_grouping"]
        figures.append(
            recovery_figure(out, f"phi_recovery_view{k}", recovery, f"{title}: phi recovery, {k}x{k} view")
        )
    lines = []
    for k in VIEW_SIZES:
        heading = f"\n{k}x{k} view: phi after {n_max} tasks, most common over seeds:"
        lines += consensus_lines(heading, summary["factored_sets"][label[k]][str(n_max)])
    return grid_outputs(
        args,
        summary,
        labelled,
        f"views {VIEW_SIZES}, ",
        lines,
        curves={
            **{f"factored_view{k}": factored[k] for k in VIEW_SIZES},
            **{f"{name}_view{k}": curves for k in VIEW_SIZES for name, curves in baselines[k].items()},
        },
        curves_readme="factored_view<k>: (seeds, training tasks, episodes) with a k x k view; <baseline>_view<k>: "
        "(seeds, episodes); averaged over each seed's test domains",
        figures=figures,
        out=out,
    )


PORTABLE_READING = {"options": "portable", "mapping": "role", "explore": "own"}
"""The reading with a hand-given frame: grouping's chosen portable options (the hand-frame finding's)."""

PRIMARY = (
    Primary(
        "five_by_five_transfers_best",
        "the 5 x 5 local view transfers best (Appendix B)",
        "one-sided paired t over seeds, each of: AUC 5x5 - AUC 3x3 > 0 and AUC 5x5 - AUC 7x7 > 0, after "
        "the last task and averaged over task counts",
    ),
    learned_vs_hand_frame(PORTABLE_READING),
)
"""The findings declared before the run (:mod:`factored_skills.experiments.primary`)."""

EXPERIMENT = grid_experiment("grid gridsize", GridsizeArgs, UNITS, report, PRIMARY)
