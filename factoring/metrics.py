"""Transfer metrics of Taylor & Stone (2009), as used in dissertation §2.5 and §4.2.

All metrics read a learning curve: the undiscounted reward of every episode. Rewards in the grid and the
kitchen are mostly negative (−1 per step), which fixes the sign conventions below so that **larger is
always better**:

- :func:`jumpstart` — mean reward of the first ``window`` episodes with transfer minus the same for the
  no-transfer baseline (> 0: transfer starts better).
- :func:`asymptotic_performance` — mean reward of the last ``window`` episodes (absolute, not a difference;
  compare methods directly).
- :func:`total_reward` — area under the curve: the sum of the episode rewards (one unit per episode).
- :func:`transfer_ratio` — ``(AUC_transfer − AUC_none) / |AUC_none|``. The dissertation's equation (2.3)
  divides by ``AUC_none``; with a negative ``AUC_none`` that would flip the sign, so we divide by its
  magnitude: ``+0.5`` means transfer gained half of the baseline's (negative) area, ``0`` no change.
- :func:`time_to_threshold` — the first episode (0-based) at which the rolling mean (window ``window``)
  reaches ``threshold``; a curve that never reaches it gets its length (a censored value, flagged by
  :func:`reaches_threshold`) so means over seeds stay defined.
- :func:`gap_closed` — ``(AUC − AUC_none) / (AUC_reference − AUC_none)``: the share of the gap between no
  options and a reference (perfect options, the oracle's φ) that a method closes; None where they tie.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from factoring.statistics import mean_ci

__all__ = [
    "asymptotic_performance",
    "gap_closed",
    "jumpstart",
    "reaches_threshold",
    "rolling_mean",
    "summarise",
    "time_to_threshold",
    "total_reward",
    "transfer_ratio",
]


def _curve(curve: Sequence[float] | np.ndarray) -> np.ndarray:
    values = np.asarray(curve, dtype=np.float64)
    if values.ndim != 1 or values.size == 0:
        raise ValueError(f"a learning curve is a non-empty 1-D sequence, got shape {values.shape}")
    return values


def rolling_mean(curve: Sequence[float] | np.ndarray, window: int = 10) -> np.ndarray:
    """Trailing rolling mean; the first ``window - 1`` points average what is available so far."""
    values = _curve(curve)
    if window < 1:
        raise ValueError(f"window must be >= 1, got {window}")
    sums = np.cumsum(values)
    out = np.empty_like(values)
    for i in range(min(window, values.size)):
        out[i] = sums[i] / (i + 1)
    if values.size > window:
        out[window:] = (sums[window:] - sums[:-window]) / window
    return out


def jumpstart(curve: Sequence[float], baseline: Sequence[float], window: int = 10) -> float:
    """Initial performance gain over the baseline: mean of the first ``window`` episodes, difference."""
    a, b = _curve(curve), _curve(baseline)
    return float(a[:window].mean() - b[:window].mean())


def asymptotic_performance(curve: Sequence[float], window: int = 10) -> float:
    """Final performance: mean reward of the last ``window`` episodes."""
    return float(_curve(curve)[-window:].mean())


def total_reward(curve: Sequence[float]) -> float:
    """Area under the learning curve: the sum of the episode rewards."""
    return float(_curve(curve).sum())


def transfer_ratio(curve: Sequence[float], baseline: Sequence[float]) -> float:
    """``(AUC − AUC_baseline) / |AUC_baseline|`` (sign convention in the module docstring)."""
    auc, base = total_reward(curve), total_reward(baseline)
    if base == 0.0:
        raise ValueError("transfer ratio undefined: the baseline's area under the curve is 0")
    return (auc - base) / abs(base)


def time_to_threshold(curve: Sequence[float], threshold: float, window: int = 10) -> int:
    """First episode whose rolling mean reaches ``threshold``; the curve's length if it never does."""
    smooth = rolling_mean(curve, window)
    hits = np.flatnonzero(smooth >= threshold)
    return int(hits[0]) if hits.size else int(smooth.size)


def reaches_threshold(curve: Sequence[float], threshold: float, window: int = 10) -> bool:
    """Whether the rolling mean ever reaches ``threshold``."""
    return bool((rolling_mean(curve, window) >= threshold).any())


def gap_closed(value: float, none: float, reference: float) -> float | None:
    """(value − none) / (reference − none), or None (written as null) when there is no gap to close."""
    gap = float(reference) - float(none)
    return None if gap == 0 or not np.isfinite(gap) else float((float(value) - float(none)) / gap)


def summarise(
    curves: np.ndarray, baselines: np.ndarray, threshold: float, window: int = 10
) -> dict[str, dict[str, float]]:
    """Every metric per seed, then mean, std and the 95 % t interval of the mean over seeds.

    ``curves`` and ``baselines`` are ``(seeds, episodes)``: one curve per seed for the method and for the
    no-transfer baseline of the same seed. Returns ``{metric: {"mean", "std", "ci95": [low, high]}}``
    (:func:`factoring.statistics.mean_ci`; NaN bounds with one seed) plus the fraction of seeds that
    reached the threshold.
    """
    curves = np.atleast_2d(np.asarray(curves, dtype=np.float64))
    baselines = np.atleast_2d(np.asarray(baselines, dtype=np.float64))
    if curves.shape != baselines.shape:
        raise ValueError(f"curves {curves.shape} and baselines {baselines.shape} differ in shape")
    per_seed = {
        "total_reward": [total_reward(c) for c in curves],
        "jumpstart": [jumpstart(c, b, window) for c, b in zip(curves, baselines)],
        "asymptotic": [asymptotic_performance(c, window) for c in curves],
        "transfer_ratio": [transfer_ratio(c, b) for c, b in zip(curves, baselines)],
        "time_to_threshold": [time_to_threshold(c, threshold, window) for c in curves],
    }
    summary = {}
    for name, values in per_seed.items():
        _, low, high = mean_ci(values)
        summary[name] = {"mean": float(np.mean(values)), "std": float(np.std(values)), "ci95": [low, high]}
    reached = [float(reaches_threshold(c, threshold, window)) for c in curves]
    summary["reached_threshold"] = {"mean": float(np.mean(reached)), "std": float(np.std(reached))}
    return summary
