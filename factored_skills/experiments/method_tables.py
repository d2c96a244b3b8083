"""Turning per-seed runs into the outputs of an experiment: curves, metric tables, φ tables, findings.

Conventions of every ``summary.json``:

- ``methods[method][n]`` holds the metrics of :mod:`factoring.metrics` (``total_reward``, ``jumpstart``,
  ``asymptotic``, ``transfer_ratio``, ``time_to_threshold``, ``reached_threshold``), each as
  ``{"mean", "std"}`` over seeds, for ``n`` = number of training tasks seen. The baselines (perfect,
  none, unfactored) do not depend on ``n``; their numbers are repeated under every ``n`` so every method
  is read the same way. Jumpstart and transfer ratio are measured against ``none`` of the same seed.
- ``factored_sets[n][option]`` gives the most common φ over the seeds where the option was learned,
  with how many seeds agree.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from factored_skills.experiments.outputs import Figure
from factored_skills.experiments.plumbing import curve_summary
from factoring import methods as registry
from factoring.metrics import gap_closed as metrics_gap_closed
from factoring.plots import plot_metric_versus

__all__ = [
    "STYLES",
    "TOTAL_REWARD_FIGURE",
    "baseline_labelled",
    "consensus_of",
    "gap_closed",
    "method_labels",
    "method_table",
    "phi_consensus",
    "task_curves",
    "tasks_shown",
    "total_reward_figure",
]


def method_table(
    factored: Mapping[str, np.ndarray],
    baselines: Mapping[str, np.ndarray],
    threshold: float,
    window: int = 10,
) -> dict[str, dict[str, dict[str, dict[str, float]]]]:
    """Metrics per method per number of tasks.

    ``factored`` maps a method label to ``(seeds, tasks, episodes)`` curves, ``baselines`` a compared
    method's name to ``(seeds, episodes)`` (repeated under every number of tasks) or, for the controls
    matched to the learned φ, ``(seeds, tasks, episodes)``; ``baselines['none']`` is the reference of
    jumpstart and transfer ratio.
    """
    none = baselines["none"]
    n_tasks = next(iter(factored.values())).shape[1]
    table: dict[str, dict[str, dict[str, dict[str, float]]]] = {}
    for label, curves in factored.items():
        table[label] = {
            str(n + 1): curve_summary(curves[:, n], none, threshold, window) for n in range(n_tasks)
        }
    for name, curves in baselines.items():
        if curves.ndim == 3:
            table[name] = {
                str(n + 1): curve_summary(curves[:, n], none, threshold, window) for n in range(n_tasks)
            }
            continue
        metrics = curve_summary(curves, none, threshold, window)
        table[name] = {str(n + 1): metrics for n in range(n_tasks)}
    return table


def consensus_of(per_seed: Sequence[Mapping[str, Sequence[str]]]) -> dict[str, dict[str, object]]:
    """Most common φ per option over the seeds' sets, and how many seeds agree."""
    counts: dict[str, Counter[tuple[str, ...]]] = {}
    for sets in per_seed:
        for option, phi in sets.items():
            counts.setdefault(option, Counter())[tuple(phi)] += 1
    result = {}
    for option in sorted(counts):
        phi, agree = counts[option].most_common(1)[0]
        result[option] = {"most_common": list(phi), "seeds": agree, "of": sum(counts[option].values())}
    return result


def phi_consensus(runs: Sequence[Any], n: int, raw: bool = False) -> dict[str, dict[str, object]]:
    """Most common φ per option after ``n`` training tasks, and how many seeds agree."""
    return consensus_of([(run.raw_factored_sets if raw else run.factored_sets)[n - 1] for run in runs])


def method_labels() -> dict[str, str]:
    """Plot label of every method compared with the learned φ (:mod:`factoring.methods`), in table order."""
    return {m.name: m.label for m in registry.compared()}


STYLES = {
    "perfect options": {"color": "goldenrod", "linestyle": "--"},
    "no options": {"color": "black", "linestyle": ":"},
    "unfactored options": {"color": "grey", "linestyle": "-."},
}


def tasks_shown(n_max: int) -> list[int]:
    """The task counts the dissertation's figures single out (1, 3, 6), capped at ``n_max``."""
    return sorted({n for n in (1, 3, 6, n_max) if n <= n_max})


def task_curves(
    label: str, factored: np.ndarray, tasks: Sequence[int], task: str = "task"
) -> dict[str, np.ndarray]:
    """``{'<label>, n tasks': (seeds, episodes)}`` for the given task counts of ``(seeds, tasks, episodes)``.

    ``task`` names what a task is in the legend ("training kitchen" for the kitchen run).
    """
    return {f"{label}, {n} {task}{'s' * (n > 1)}": factored[:, n - 1] for n in tasks}


def baseline_labelled(baselines: Mapping[str, np.ndarray], names: Sequence[str] | None = None):
    """Curves of the compared methods (default: every registered one) under their plot labels."""
    labels = method_labels()
    names = list(labels) if names is None else names
    shown = {}
    for name in names:
        if name not in baselines:
            continue
        curves = baselines[name]
        if curves.ndim == 3:  # matched to the learned φ: shown after the last number of tasks
            shown[f"{labels[name]}, after {curves.shape[1]}"] = curves[:, -1]
        else:
            shown[labels[name]] = curves
    return shown


def gap_closed(table: Mapping, method: str, n: int) -> float | None:
    """(AUC_method - AUC_none) / (AUC_perfect - AUC_none) on the means after ``n`` tasks
    (:func:`factoring.metrics.gap_closed`; None, written as null, where perfect and none tie)."""
    mean = {
        name: table[name][str(n) if name == method else "1"]["total_reward"]["mean"]
        for name in (method, "none", "perfect")
    }
    return metrics_gap_closed(mean[method], mean["none"], mean["perfect"])


TOTAL_REWARD_FIGURE = "total_reward_vs_tasks.png"
"""Total reward against the number of training tasks, per method (every grid transfer experiment, kitchen)."""


def total_reward_figure(out, table: Mapping[str, Mapping[str, Any]], title: str, xlabel: str) -> Figure:
    """The finding in one picture, drawn later: per method, the total reward (area under the learning
    curve) against the number of training tasks — the mean over seeds with its 95 % t interval
    (:func:`factoring.statistics.mean_ci`, as ``summary.json``'s ``ci95``) as error bars. The baselines do
    not depend on the number of tasks and are flat; methods whose points coincide are named in a note,
    and the legend sits beside the axes (:func:`factoring.plots.plot_metric_versus`)."""
    counts = sorted(next(iter(table.values())), key=int)
    series = {}
    single = False
    for method, per_count in table.items():
        entries = [per_count[n]["total_reward"] for n in counts]
        means = np.array([e["mean"] for e in entries], dtype=np.float64)
        bounds = np.array([e["ci95"] for e in entries], dtype=np.float64)  # None (one seed) -> NaN
        single |= bool(np.isnan(bounds).any())
        below, above = np.nan_to_num(means - bounds[:, 0]), np.nan_to_num(bounds[:, 1] - means)
        series[method] = (means, np.vstack([below, above]))
    note = "no interval from a single seed" if single else "bars: 95 % CI over seeds"
    return lambda: plot_metric_versus(
        [int(n) for n in counts],
        series,
        out / TOTAL_REWARD_FIGURE,
        f"{title}: total reward vs training tasks ({note})",
        xlabel,
        "total reward (area under the curve), mean over seeds",
    )
