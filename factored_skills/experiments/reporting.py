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

import numpy as np

from factored_skills.experiments.common import curve_summary, format_phi
from factored_skills.experiments.grid_transfer import GridRun

__all__ = [
    "AGENT_VARIABLES",
    "colour_phi_findings",
    "method_table",
    "phi_consensus",
    "print_phi",
    "print_table",
]

AGENT_VARIABLES = frozenset({"x", "y", "direction"})


def method_table(
    factored: Mapping[str, np.ndarray],
    baselines: Mapping[str, np.ndarray],
    threshold: float,
    window: int = 10,
) -> dict[str, dict[str, dict[str, dict[str, float]]]]:
    """Metrics per method per number of tasks.

    ``factored`` maps a method label to ``(seeds, tasks, episodes)`` curves, ``baselines`` a baseline name
    to ``(seeds, episodes)``; ``baselines['none']`` is the reference of jumpstart and transfer ratio.
    """
    none = baselines["none"]
    n_tasks = next(iter(factored.values())).shape[1]
    table: dict[str, dict[str, dict[str, dict[str, float]]]] = {}
    for label, curves in factored.items():
        table[label] = {
            str(n + 1): curve_summary(curves[:, n], none, threshold, window) for n in range(n_tasks)
        }
    for name, curves in baselines.items():
        metrics = curve_summary(curves, none, threshold, window)
        table[name] = {str(n + 1): metrics for n in range(n_tasks)}
    return table


def phi_consensus(runs: Sequence[GridRun], n: int, raw: bool = False) -> dict[str, dict[str, object]]:
    """Most common φ per option after ``n`` training tasks, and how many seeds agree."""
    counts: dict[str, Counter[tuple[str, ...]]] = {}
    for run in runs:
        sets = (run.raw_factored_sets if raw else run.factored_sets)[n - 1]
        for option, phi in sets.items():
            counts.setdefault(option, Counter())[tuple(phi)] += 1
    result = {}
    for option in sorted(counts):
        phi, agree = counts[option].most_common(1)[0]
        result[option] = {"most_common": list(phi), "seeds": agree, "of": sum(counts[option].values())}
    return result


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


def print_phi(title: str, sets: Mapping[str, Sequence[str]]) -> None:
    """Print φ of every option, one per line."""
    print(title)
    for option in sorted(sets):
        print(f"  phi({option}) = {format_phi(sets[option])}")


def print_table(
    table: Mapping[str, Mapping[str, Mapping[str, Mapping[str, float]]]], n_values: Sequence[int]
) -> None:
    """Print total reward (AUC) and asymptotic performance per method and number of tasks."""
    header = f"{'method':<24}" + "".join(f"{'n=' + str(n):>22}" for n in n_values)
    print(header)
    for method, per_n in table.items():
        cells = []
        for n in n_values:
            metrics = per_n[str(n)]
            cells.append(f"{metrics['total_reward']['mean']:>12.0f} ±{metrics['total_reward']['std']:<8.0f}")
        print(f"{method:<24}" + "".join(cells))


BASELINE_LABELS = {"perfect": "perfect options", "none": "no options", "unfactored": "unfactored options"}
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


def baseline_labelled(
    baselines: Mapping[str, np.ndarray], names: Sequence[str] = ("perfect", "none", "unfactored")
):
    """Baseline curves under their plot labels."""
    return {BASELINE_LABELS[name]: baselines[name] for name in names if name in baselines}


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
