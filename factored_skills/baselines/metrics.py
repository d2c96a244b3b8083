"""Learning runs scored at equal environment steps, and the scores summarised over seeds.

A learning run (:class:`factored_skills.baselines.ppo.Run`) is a list of finished episodes, each with its
return and the environment steps taken when it ended. Every method is held to the same step budget:
only episodes that ended within it count.

- ``steps_to_threshold``: the environment steps when the mean return of the last ``window`` finished
  episodes first reached ``threshold`` (None: not within the budget).
- ``final_return``: the mean return of the last ``window`` episodes finished within the budget (None: no
  episode finished).

Over seeds (:func:`summarise`): each seed's held-out layouts are averaged first (the seed is the unit),
then the mean and its 95 % Student t interval over seeds (:func:`factoring.statistics.mean_ci`, the
project's one interval rule). A run that never reached the threshold counts as the whole budget in the
mean of ``steps_to_threshold`` — so that mean is a lower bound when any seed missed — and ``reached``
says how many seeds reached it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from factoring.statistics import mean_ci

__all__ = ["run_metrics", "summarise"]


def run_metrics(ends: np.ndarray, returns: np.ndarray, budget: int, threshold: float, window: int) -> dict:
    """The scores of the module docstring for one run (episodes ended at ``ends`` with ``returns``)."""
    ends = np.asarray(ends, dtype=np.int64)
    returns = np.asarray(returns, dtype=np.float64)
    keep = ends <= budget
    ends, returns = ends[keep], returns[keep]
    steps_to = None
    if len(returns) >= window:
        rolling = np.convolve(returns, np.ones(window) / window, mode="valid")
        hit = np.flatnonzero(rolling >= threshold)
        if hit.size:
            steps_to = int(ends[hit[0] + window - 1])
    return {
        "episodes": int(len(returns)),
        "steps_used": int(ends[-1]) if len(ends) else 0,
        "steps_to_threshold": steps_to,
        "final_return": float(returns[-window:].mean()) if len(returns) else None,
    }


def _seed_value(cases: Sequence[Mapping[str, Any]], key: str, budget: int) -> float | None:
    values = [case[key] for case in cases]
    if key == "steps_to_threshold":
        return float(np.mean([budget if v is None else v for v in values]))
    known = [v for v in values if v is not None]
    return float(np.mean(known)) if known else None


def summarise(per_seed: Mapping[int, Sequence[Mapping[str, Any]]], budget: int) -> dict[str, Any]:
    """Mean, 95 % interval and counts over seeds of one method's scores (``per_seed[seed]``: its cases)."""
    steps = [_seed_value(cases, "steps_to_threshold", budget) for cases in per_seed.values()]
    finals = [_seed_value(cases, "final_return", budget) for cases in per_seed.values()]
    finals = [v for v in finals if v is not None]
    reached = sum(
        all(case["steps_to_threshold"] is not None for case in cases) for cases in per_seed.values()
    )
    mean, low, high = mean_ci(steps)
    f_mean, f_low, f_high = mean_ci(finals) if finals else (None, None, None)
    used = [float(np.mean([case.get("steps_used", 0) for case in cases])) for cases in per_seed.values()]
    return {
        "seeds": len(per_seed),
        "steps_used": int(round(float(np.mean(used)))) if used else 0,
        "reached": int(reached),
        "steps_to_threshold": {
            "mean": mean,
            "ci95": [low, high],
            "censored_at_budget": len(per_seed) - reached,
        },
        "final_return": {"mean": f_mean, "ci95": [f_low, f_high], "seeds": len(finals)},
    }
