"""The one statistics rule every finding follows: paired differences over seeds with a bootstrap CI.

Methods are compared on the same seeds and test domains (common random numbers), so the unit of evidence
is the per-seed difference ``d_i = a_i - b_i``. A claim "a > b" is **reproduced** when the 95 % percentile
bootstrap confidence interval of the mean of ``d`` lies entirely above 0 ("a < b": entirely below 0). With
one seed there is no interval and no claim holds. A claim that something does *not* change ("flat",
"holds") is an equivalence claim: reproduced when the whole interval of the difference lies within a
stated margin (``margin`` below, e.g. 10 % of the reference's mean).

The bootstrap resamples seeds with replacement, :data:`RESAMPLES` times, from a Generator seeded with
:data:`BOOTSTRAP_SEED`: the rule is deterministic, so a summary is byte-identical across reruns.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np

__all__ = [
    "BOOTSTRAP_SEED",
    "LEVEL",
    "MIN_SEEDS",
    "RESAMPLES",
    "RULE",
    "equivalent",
    "mean_ci",
    "paired_claim",
]

RESAMPLES = 10_000
MIN_SEEDS = 5
LEVEL = 0.95
BOOTSTRAP_SEED = 20221  # fixed, so the rule gives the same interval every time
RULE = (
    "paired over seeds (same seeds, same test domains); a claim 'a > b' is reproduced when the 95 % percentile "
    f"bootstrap CI ({RESAMPLES} resamples of seeds) of the mean per-seed difference a - b lies above 0; "
    "'flat' / 'holds' when the whole CI lies within the stated margin; no claim holds with fewer than "
    f"{MIN_SEEDS} seeds"
)


def mean_ci(values: Sequence[float] | np.ndarray) -> tuple[float, float, float]:
    """Mean of ``values`` and its 95 % percentile bootstrap interval (NaN bounds for fewer than 2 values)."""
    x = np.asarray(values, dtype=np.float64)
    if x.size == 0:
        return float("nan"), float("nan"), float("nan")
    if x.size < 2:
        return float(x.mean()), float("nan"), float("nan")
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    means = x[rng.integers(0, x.size, size=(RESAMPLES, x.size))].mean(axis=1)
    tail = (1.0 - LEVEL) / 2.0
    low, high = np.quantile(means, [tail, 1.0 - tail])
    return float(x.mean()), float(low), float(high)


def paired_claim(
    a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray, direction: Literal["greater", "less"]
) -> dict[str, object]:
    """Is ``a`` greater (or less) than ``b``, paired by seed? The difference, its CI and the verdict."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.shape != b.shape:
        raise ValueError(f"paired values need the same shape, got {a.shape} and {b.shape}")
    mean, low, high = mean_ci(a - b)
    holds = low > 0 if direction == "greater" else high < 0
    return {
        "reproduced": bool(holds) and a.size >= MIN_SEEDS,
        "difference": mean,
        "ci95": [low, high],
        "seeds": int(a.size),
        "claim": f"a {'>' if direction == 'greater' else '<'} b",
    }


def equivalent(a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray, margin: float) -> dict[str, object]:
    """Does ``a`` stay within ``margin`` of ``b`` (the whole CI of the paired difference in ±margin)?"""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    mean, low, high = mean_ci(a - b)
    holds = a.size >= MIN_SEEDS and -margin <= low and high <= margin
    return {
        "reproduced": bool(holds),
        "difference": mean,
        "ci95": [low, high],
        "margin": float(margin),
        "seeds": int(a.size),
        "claim": "|a - b| within margin",
    }
