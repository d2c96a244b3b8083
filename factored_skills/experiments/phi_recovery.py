"""φ against the ground truth in a run's outputs: precision, recall and F1 per option and number of training
domains, mean and 95 % CI over seeds (:mod:`factoring.phi_scores`), and the φ-recovery figure.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from factoring.plots import plot_metric_versus
from factoring.statistics import mean_ci


def recovery_of(per_seed: Sequence[Mapping[str, Mapping[str, Mapping[str, float]]]]) -> dict[str, Any]:
    """φ scores of one task count over seeds: per option and averaged over options, each score's mean and
    95 % CI over the seeds that have the option (:func:`factoring.phi_scores.phi_scores` per seed)."""
    by_option: dict[str, dict[str, dict[str, list[float]]]] = {}
    means: dict[str, dict[str, list[float]]] = {}
    for scores in per_seed:
        for option, against in scores.items():
            for truth, values in against.items():
                for name, value in values.items():
                    by_option.setdefault(option, {}).setdefault(truth, {}).setdefault(name, []).append(value)
        for truth in ("effects", "relevant", "policy"):
            for name in ("precision", "recall", "f1"):
                values = [against[truth][name] for against in scores.values() if truth in against]
                if values:
                    means.setdefault(truth, {}).setdefault(name, []).append(float(np.mean(values)))

    def summary(values: Sequence[float]) -> dict[str, Any]:
        mean, low, high = mean_ci(values)
        return {"mean": mean, "ci95": [low, high], "seeds": len(values)}

    result: dict[str, Any] = {
        option: {t: {n: summary(v) for n, v in names.items()} for t, names in truths.items()}
        for option, truths in sorted(by_option.items())
    }
    result["mean_over_options"] = {t: {n: summary(v) for n, v in names.items()} for t, names in means.items()}
    return result


def phi_recovery(runs: Sequence[Any], n_max: int) -> dict[str, dict[str, Any]]:
    """The φ-recovery curve: per number of tasks, φ's precision / recall / F1 against each option's effects
    and effects ∪ preconditions, for Algorithm 1's φ and for φ after grouping."""
    return {
        kind: {
            str(n): recovery_of([getattr(run, field)[n - 1] for run in runs if getattr(run, field)])
            for n in range(1, n_max + 1)
        }
        for kind, field in (("algorithm_1", "phi_scores"), ("after_grouping", "phi_scores_grouped"))
    }


def recovery_figure(out, name: str, recovery: Mapping[str, Any], title: str, xlabel: str = "training tasks"):
    """The φ-recovery curve, drawn later: mean precision and recall over options against the number of
    training tasks, against effects and against effects ∪ preconditions (bars: 95 % CI half-widths)."""
    counts = sorted(recovery, key=int)
    series = {}
    for truth in ("effects", "relevant", "policy"):
        for score in ("precision", "recall"):
            entries = [recovery[n]["mean_over_options"].get(truth, {}).get(score) for n in counts]
            if any(e is None for e in entries):
                continue
            means = [e["mean"] for e in entries]
            half = [
                0.0 if not np.isfinite(e["ci95"][0]) else (e["ci95"][1] - e["ci95"][0]) / 2 for e in entries
            ]
            against = {"effects": "effects", "relevant": "effects + preconditions", "policy": "policy truth"}
            series[f"{score} vs {against[truth]}"] = (
                means,
                half,
            )
    return lambda: plot_metric_versus(
        [int(n) for n in counts],
        series,
        out / f"{name}.png",
        title,
        xlabel,
        "score (mean over options and seeds)",
    )
