"""The outputs of `factored-skills kitchen run`: summary, φ, stuck counts, figures and the one-screen table.

:func:`kitchen_outputs` turns the per-seed training results and the per-test-kitchen evaluation results
(:mod:`factored_skills.experiments.kitchen.settings`) into the run's
:class:`~factored_skills.experiments.outputs.Outputs`: documents, arrays, figures and the one-screen summary.

``summary.json`` follows the conventions of the grid experiments (:mod:`factored_skills.experiments.
reporting`): ``methods[method][n]`` holds ``total_reward``, ``jumpstart``, ``asymptotic``,
``transfer_ratio``, ``time_to_threshold`` and ``reached_threshold`` as ``{"mean", "std"}`` over seeds, for
``n`` training kitchens seen (the baselines repeat under every ``n``). Kitchen-specific entries:

- ``stuck[n][option]``: every execution of a transferred option in the test kitchens, by how it ended
  (``terminated``, ``episode_end``, ``truncated``, ``unknown_state``, ``loop``), with ``stuck`` =
  ``unknown_state + loop`` and ``stuck_rate`` = stuck / executions;
- ``skipped_test_options[n]``: options that got no executable factored version in a test kitchen, by reason;
- ``findings``: the dissertation's finding tested (factored beats no options; rises toward perfect);
- ``video``: the filmed greedy rollout of the learned agent.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from factored_skills.experiments.args import config_of
from factored_skills.experiments.kitchen.settings import (
    DEFAULT_TASK,
    STOP_NAMES,
    EvalResult,
    EvalUnit,
    KitchenArgs,
    KitchenTraining,
)
from factored_skills.experiments.method_tables import (
    STYLES,
    baseline_labelled,
    consensus_of,
    method_table,
    phi_consensus,
    task_curves,
    tasks_shown,
    total_reward_figure,
)
from factored_skills.experiments.outputs import Outputs, consensus_lines, table_lines
from factored_skills.experiments.phi_controls import control_findings
from factored_skills.experiments.phi_recovery import phi_recovery, recovery_figure
from factoring import methods as registry
from factoring.diagnostics import merge_profiles, with_totals
from factoring.metrics import gap_closed
from factoring.plots import plot_decision_tree, plot_learning_curves
from factoring.statistics import RULE, paired_claim, verdict_of

__all__ = ["findings", "kitchen_outputs", "skipped_table", "stuck_table"]

MetricTable = Mapping[str, Mapping[str, Mapping[str, Mapping[str, float]]]]


def stuck_table(results: Sequence[EvalResult], n_max: int) -> dict[str, dict[str, dict[str, float]]]:
    """Per number of training kitchens, per option: executions by stop reason and the stuck rate."""
    table: dict[str, dict[str, dict[str, float]]] = {}
    for n in range(n_max):
        totals: dict[str, Counter[str]] = {}
        for result in results:
            for option, counts in result.stops[n].items():
                totals.setdefault(option, Counter()).update(counts)
        entry: dict[str, dict[str, float]] = {}
        for option, counts in sorted(totals.items()):
            executions = sum(counts.values())
            stuck = counts["unknown_state"] + counts["loop"]
            entry[option] = {
                "executions": executions,
                **{name: counts[name] for name in STOP_NAMES},
                "stuck": stuck,
                "stuck_rate": stuck / executions if executions else 0.0,
            }
        table[str(n + 1)] = entry
    return table


def diagnostics_table(results: Sequence[EvalResult], n_max: int) -> dict[str, dict[str, dict[str, float]]]:
    """Per number of training kitchens, per option: how executions ended, completion and stuck rates,
    initiation precision — summed over seeds, test kitchens and starts (:mod:`factoring.diagnostics`)."""
    table = {}
    for n in range(n_max):
        profiles = []
        for result in results:
            profile = {option: with_totals(counts) for option, counts in result.stops[n].items()}
            for option, counts in (result.initiation[n] if result.initiation else {}).items():
                profile.setdefault(option, {}).update(counts)
            profiles.append(profile)
        table[str(n + 1)] = merge_profiles(profiles)
    return table


def skipped_table(results: Sequence[EvalResult], n_max: int) -> dict[str, dict[str, int]]:
    """Per number of training kitchens: test kitchens where an option was left out, by option and reason."""
    table = {}
    for n in range(n_max):
        reasons = Counter(
            f"{option}: {reason.split(':')[0]}" for r in results for option, reason in r.skipped[n].items()
        )
        table[str(n + 1)] = dict(reasons)
    return table


def findings(
    table: MetricTable, factored: np.ndarray, methods: Mapping[str, np.ndarray]
) -> dict[str, dict[str, Any]]:
    """The dissertation's finding, by the rule of :mod:`factoring.statistics`: factored beats no options
    after every number of training kitchens, and rises toward perfect options (AUC after the last training
    kitchen above AUC after the first).

    ``factored`` is ``(seeds, training kitchens, episodes)``, ``methods`` the compared methods' curves of
    the same seeds (``none``: ``(seeds, episodes)``); the learned φ is also set against its controls
    (:mod:`factored_skills.experiments.phi_controls`). ``gap_closed[n]`` = (AUC_factored(n) − AUC_none) /
    (AUC_perfect − AUC_none) on the means: 0 is no better than learning without options, 1 as good as the
    test kitchen's own options.
    """
    n_max = factored.shape[1]
    areas = factored.sum(axis=2)  # (seeds, kitchens)
    base = methods["none"].sum(axis=1)
    perfect = table["perfect"]["1"]["total_reward"]["mean"]
    beats = [paired_claim(areas[:, n], base, "greater") for n in range(n_max)]
    rise = paired_claim(areas[:, -1], areas[:, 0], "greater")
    none_mean = float(base.mean())
    gap = [gap_closed(areas[:, n].mean(), none_mean, perfect) for n in range(n_max)]
    return {
        "factored_beats_none": {
            "reproduced": all(b["reproduced"] for b in beats),
            "after_each_n": [b["reproduced"] for b in beats],
            "auc_gain_over_none": [b["difference"] for b in beats],
            "auc_gain_ci95": [b["ci95"] for b in beats],
            "p_value": max(b["p_value"] for b in beats),
            "factored_auc": [float(a) for a in areas.mean(axis=0)],
            "none_auc": none_mean,
        },
        "factored_rises_toward_perfect": {
            "reproduced": bool(n_max > 1 and rise["reproduced"]),
            "gap_closed": gap,
            "auc_rise_last_minus_first": rise["difference"],
            "auc_rise_ci95": rise["ci95"],
            "p_value": rise["p_value"] if n_max > 1 else float("nan"),
            "perfect_auc": perfect,
        },
        **control_findings(areas, {name: curves.sum(axis=-1) for name, curves in methods.items()}),
        "note": "gap_closed per number of training kitchens, 1 = as good as perfect options",
        "rule": RULE,
    }


def task_config(args: KitchenArgs) -> dict[str, Any]:
    """The run's settings for ``summary.json``; the default task (``PanToStove``) is left out, so the
    dissertation's run writes the summary it wrote before ``--task`` existed (the manifest names it)."""
    config = config_of(args)
    if config.get("task") == DEFAULT_TASK:
        del config["task"]
    return config


def _per_seed(units, results: Sequence[EvalResult], seeds: Sequence[int]):
    by_seed = [[r for u, r in zip(units, results) if u.seed == seed] for seed in seeds]
    factored = np.stack([np.mean([r.factored for r in rs], axis=0) for rs in by_seed])
    baselines = {
        name: np.stack([np.mean([r.baselines[name] for r in rs], axis=0) for rs in by_seed])
        for name in (m.name for m in registry.compared())
        if name in results[0].baselines  # a control that does not apply to the reading has no curves
    }
    return factored, baselines


def _figures(args: KitchenArgs, factored, baselines, training: KitchenTraining, out: Path) -> list:
    """Fig. 4.12 and the curves after every number of kitchens; the trees of seed 0 (drawn later)."""
    n_max = args.n_train
    title = f"kitchen {args.task_label} ({args.seeds} seeds, {args.n_test} test kitchens x {args.test_starts} starts)"
    figures = [
        lambda: plot_learning_curves(
            {
                **task_curves("factored", factored, tasks_shown(n_max), "training kitchen"),
                **baseline_labelled(baselines),
            },
            out / "learning_curves.png",
            title,
            styles=STYLES,
        ),
        lambda: plot_learning_curves(
            {
                **task_curves("factored", factored, range(1, n_max + 1), "training kitchen"),
                **baseline_labelled(baselines, ["perfect", "none"]),
            },
            out / "learning_curves_all.png",
            title + ": every number of training kitchens",
            shade=False,
            styles=STYLES,
        ),
    ]
    for n, trees in sorted(training.trees.items()):
        for variable, (tree, features) in trees.items():
            path = out / f"tree_{variable}_after_{n}.png"
            caption = f"tree of {variable} (which options change it, and where) after {n} training kitchen{'s' * (n > 1)} (seed {training.design.seed})"
            figures.append(lambda t=tree, f=features, p=path, c=caption: plot_decision_tree(t, f, p, c))
    return figures


def kitchen_outputs(
    args: KitchenArgs,
    training: Sequence[KitchenTraining],
    units: Sequence[EvalUnit],
    results: Sequence[EvalResult],
    video: Mapping[str, Any],
    out: Path,
    experiment: str = "kitchen run",
    dissertation: str = "section 4.6, Fig. 4.12",
    extra: Mapping[str, Any] | None = None,
) -> Outputs:
    """The run's outputs: ``curves.npz``, ``summary.json``, ``factored_sets.json``, figures, summary lines.

    ``experiment`` and ``dissertation`` head ``summary.json``; ``extra`` adds top-level keys after
    ``args`` (the cross-task experiment's role mapping).
    """
    seeds = [t.design.seed for t in training]
    n_max = args.n_train
    factored, baselines = _per_seed(units, results, seeds)
    table = method_table({"factored": factored}, baselines, args.threshold)
    stuck = stuck_table(results, n_max)
    summary = {
        "experiment": experiment,
        "dissertation": dissertation,
        "args": task_config(args),
        **(extra or {}),
        "seeds": seeds,
        "n_tasks": list(range(1, n_max + 1)),
        "methods": table,
        "factored_sets": {str(n): phi_consensus(training, n) for n in range(1, n_max + 1)},
        "algorithm_1_sets": {str(n): phi_consensus(training, n, raw=True) for n in range(1, n_max + 1)},
        "findings": findings(table, factored, baselines),
        "stuck": stuck,
        "option_diagnostics": diagnostics_table(results, n_max),
        "phi_recovery": phi_recovery(training, n_max),
        "policy_truth": {str(t.design.seed): t.policy_truth for t in training if t.policy_truth},
        "stuck_rate": {
            n: {option: round(v["stuck_rate"], 4) for option, v in per_option.items()}
            for n, per_option in stuck.items()
        },
        "skipped_test_options": skipped_table(results, n_max),
        "training_stops": {str(t.design.seed): t.train_stops for t in training},
        "state_counts": {
            **{ref: v["states"] for t in training for ref, v in t.tables.items()},
            **{u.test_ref: r.states for u, r in zip(units, results)},
        },
        "video": dict(video),
    }
    if args.policy_inputs != "phi":  # a later setting: the default run's summary keeps its keys
        summary["portable_targets"] = {
            str(n): consensus_of([t.policy_targets[n - 1] for t in training]) for n in range(1, n_max + 1)
        }
    factored_sets = {
        str(t.design.seed): {
            "train_layouts": t.design.train_refs,
            "test_layouts": t.design.test_refs,
            "test_starts": t.design.test_starts,
            "after_layouts": {str(n + 1): sets for n, sets in enumerate(t.factored_sets)},
            "algorithm_1_before_grouping": {str(n + 1): sets for n, sets in enumerate(t.raw_factored_sets)},
            "train_log_sizes": t.train_log_sizes,
            "tree_node_counts": t.tree_sizes,
        }
        for t in training
    }
    return Outputs(
        summary=summary,
        factored_sets=factored_sets,
        curves={
            "factored": factored,
            **baselines,
            "train": np.stack([t.train_rewards for t in training]),
            "seeds": np.array(seeds),
        },
        curves_readme="factored: (seeds, training kitchens, episodes); perfect/none/unfactored: (seeds, episodes); "
        "episode rewards averaged over each seed's test kitchens and start poses; train: (seeds, training "
        "kitchens, train episodes), exploration curves averaged over the starts",
        figures=_figures(args, factored, baselines, training[0], out)
        + [
            recovery_figure(
                out,
                "phi_recovery",
                summary["phi_recovery"]["after_grouping"],
                "kitchen: phi recovery",
                "training kitchens",
            ),
            total_reward_figure(out, summary["methods"], "kitchen run", "number of training kitchens"),
        ],
        lines=summary_lines(args, summary, experiment),
    )


def _ci(bounds: Sequence[float]) -> str:
    return f"{bounds[0]:+.0f}, {bounds[1]:+.0f}"


def summary_lines(
    args: KitchenArgs, summary: Mapping[str, Any], experiment: str = "kitchen run"
) -> list[str]:
    """The one-screen summary at the end of a run."""
    n_max = args.n_train
    shown = tasks_shown(n_max)
    rises = summary["findings"]["factored_rises_toward_perfect"]
    beats = summary["findings"]["factored_beats_none"]
    lines = [
        f"\n{experiment}, {args.task_label}: {args.seeds} seeds x {args.n_train} training kitchens, {args.n_test} "
        f"test kitchens x {args.test_starts} starts, {args.episodes} episodes",
        "total reward (area under the curve), mean ± std over seeds; n = number of training kitchens:",
        *table_lines(summary["methods"], range(1, n_max + 1)),
        "gap closed, (factored - none) / (perfect - none): "
        + ", ".join(f"n={n}: {rises['gap_closed'][n - 1]:.2f}" for n in shown),
    ]
    for n in shown:
        rates = summary["stuck_rate"][str(n)]
        text = ", ".join(f"{o} {100 * r:.0f}%" for o, r in rates.items()) or "no transferred option runs"
        lines.append(f"stuck executions of transferred options after {n} kitchen{'s' * (n > 1)}: {text}")
    lines += consensus_lines(
        f"phi after {n_max} kitchens, most common over seeds:", summary["factored_sets"][str(n_max)]
    )
    gain = ", ".join(
        f"n={n}: {beats['auc_gain_over_none'][n - 1]:+.0f} [{_ci(beats['auc_gain_ci95'][n - 1])}]"
        for n in shown
    )
    video = summary["video"]
    lines += [
        f"factored beats no options (AUC gain [95% CI] paired over seeds): {verdict_of(beats, args.seeds)}; {gain}",
        "factored rises with training kitchens (AUC last - first [95% CI]): "
        f"{verdict_of(rises, args.seeds)}; "
        f"{rises['auc_rise_last_minus_first']:+.0f} [{_ci(rises['auc_rise_ci95'])}]",
        f"learned agent in {video['layout']} from (x, y, rotation) = {tuple(video['start'])}: {video['steps']} steps "
        f"(shortest {video['shortest_steps']}), reward {video['reward']:+.0f}, "
        f"goal {'reached' if video['reached_goal'] else 'not reached'}",
    ]
    return lines
