"""DOORMAX's part of the outputs of `grid redundant` and `grid noisy`: both variants' budgets, and the
note every table prints beside a number whose curves were partly filled.

The variants a run made (:func:`~factored_skills.experiments.grid.doormax_runs.doormax_variants`) are curves
of their own in every table and figure. A capped run fills its curve after the episodes it ran
(:mod:`factored_skills.experiments.grid.doormax_runs`); :func:`mark_imputed` writes the
:func:`~factored_skills.experiments.grid.doormax_runs.imputed_note` into each metric of such a cell of
``summary.json``'s ``methods`` table, so the terminal table, ``summary.md`` and the reproduce report each
print it beside the number.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from factored_skills.experiments.grid.doormax_runs import DOORMAX_FILL_WINDOW, imputed_note

__all__ = ["LABELS", "doormax_summary", "mark_imputed", "measured_of"]

LABELS = {
    "doormax": "DOORMAX (OO-MDP without the added variables)",
    "doormax_added_in": "DOORMAX (added variables in its OO-MDP)",
}
"""Plot label of each DOORMAX variant."""


def measured_of(runs: Sequence[Any], variant: str) -> np.ndarray:
    """``(seeds, N values, test domains)``: the episodes ``variant`` ran (the rest of a curve is filled)."""
    return np.stack([r.doormax_measured[variant] for r in runs])


def mark_imputed(
    table: Mapping[str, Mapping[str, Mapping[str, dict]]], runs: Sequence[Any], args: Any
) -> None:
    """Write the imputation note into every metric of each DOORMAX cell (variant, N) that was filled."""
    for variant in runs[0].doormax_measured:
        measured = measured_of(runs, variant)
        for i, n in enumerate(args.ns):
            note = imputed_note(measured[:, i], args.episodes)
            if note is not None:
                for entry in table[variant][str(n)].values():
                    entry["note"] = note


def doormax_summary(args: Any, runs: Sequence[Any]) -> dict:
    """``summary.json["doormax"]``: per variant, the episodes and steps run per test domain, whether and
    how its curves were filled, and the attributes DOORMAX declared unlearnable."""
    ns = args.ns
    result: dict[str, Any] = {
        "variants": {
            "doormax": "the OO-MDP of Table 4.1 without the added variables: one run per seed and test domain, "
            "the same OO-MDP at every N",
            "doormax_added_in": "the added variables described in the OO-MDP (noise as Sensor objects, wall "
            "distances as WallDistance objects): run at every N > 0, the run above at N = 0; always in grid "
            "noisy, in grid redundant with --doormax-include-redundant",
        },
        "max_steps_per_noisy_test_domain": args.doormax_noisy_steps or None,
        "fill_rule": f"mean return of the last {DOORMAX_FILL_WINDOW} measured episodes",
    }
    for variant in runs[0].doormax_measured:
        measured = measured_of(runs, variant)
        steps = np.stack([r.doormax_steps[variant] for r in runs])
        unlearnable: dict[str, dict[str, int]] = {}
        for i, n in enumerate(ns):
            merged: Counter[str] = Counter()
            for run in runs:
                merged.update(run.doormax_unlearnable[variant][i])
            unlearnable[str(n)] = dict(sorted(merged.items()))
        result[variant] = {
            "measured_episodes": {
                str(n): {
                    "mean": float(measured[:, i].mean()),
                    "min": int(measured[:, i].min()),
                    "max": int(measured[:, i].max()),
                }
                for i, n in enumerate(ns)
            },
            "curve_filled": bool((measured < args.episodes).any()),
            "imputed": {str(n): imputed_note(measured[:, i], args.episodes) for i, n in enumerate(ns)},
            "mean_steps_per_test_domain": {str(n): float(steps[:, i].mean()) for i, n in enumerate(ns)},
            "unlearnable_test_domains": unlearnable,
        }
    return result
