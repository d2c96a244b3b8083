"""The one statistics rule every finding follows: paired differences over seeds, a Student t interval.

Methods are compared on the same seeds and test domains (common random numbers), so the unit of evidence
is the per-seed difference ``d_i = a_i - b_i``. A claim "a > b" is **reproduced** when the 95 % Student t
confidence interval of the mean of ``d``, ``mean ± t(0.975, n - 1) · sd / √n`` (``scipy.stats.t``), lies
entirely above 0 ("a < b": entirely below 0) — the one-sided paired t test at level :data:`ONE_SIDED_LEVEL` (2.5 %), whose
p-value each claim also carries (``p_value``) so that a family of claims can be corrected together
(:func:`holm`, :func:`holm_claims`). A claim that something does *not* change ("flat", "holds") is an
equivalence claim: reproduced when the whole 95 % interval of the difference lies within a stated margin
(``margin`` below, e.g. 10 % of the reference's mean; two one-sided tests, each at 2.5 %).

With fewer than :data:`MIN_SEEDS` seeds no claim is made either way: ``reproduced`` is False (kept as a
bool for callers) and ``verdict`` is ``"too few seeds"`` — never ``"no"``, which is kept for a claim that
had the seeds and failed. :func:`verdict_of` gives the verdict of a finding built from claims.

Why the t interval. The percentile bootstrap used before is anti-conservative at the seed counts the
experiments run. On the same 4,000 null draws per case, one-sided "a > b" false positives (nominal 2.5 %):

=====================  ======  ======  ======  ======
null differences        5       6       10      20
=====================  ======  ======  ======  ======
N(0, 1), bootstrap      8.4 %   6.5 %   5.2 %   3.3 %
N(0, 1), t              2.7 %   1.9 %   2.4 %   2.3 %
exp − exp, bootstrap    8.9 %   7.6 %   6.0 %   4.2 %
exp − exp, t            1.7 %   1.7 %   2.2 %   2.4 %
=====================  ======  ======  ======  ======

(the bootstrap's interval is too narrow: it uses the plug-in sd and normal-like quantiles where the t
quantile with n - 1 degrees of freedom belongs). The t interval is exact for normal differences at every
n ≥ 2 and conservative for the heavier-tailed symmetric difference of two skewed scores (a − b with a, b
exchangeable under the null is symmetric). Its limit: a difference that is itself skewed (centred
exponential) errs on the side away from its long tail — claims "a < b" for a right-skewed d were false
10.9 %, 9.6 %, 7.8 % of the time at 5, 10, 20 seeds (the bootstrap: 18.3 %, 12.5 %, 8.3 %), claims
"a > b" under 0.5 %; no test of a mean is exact there at 5 seeds. ``tests/factoring/test_statistics.py``
checks these rates by simulation. The sign-flip permutation test, the robust alternative, was not
chosen: at 5 seeds its smallest one-sided p-value is 1/32 > 2.5 %, so it could never reproduce a claim at
the project's minimum seed count, its p-values are coarse at 6-10 seeds, it needs symmetry as well, and
it gives no interval for ``ci95``. The t rule is closed form (``scipy.stats.t``'s quantile and tail, by
the ``scipy.special`` functions they call), so it is deterministic — a summary is byte-identical across
reruns — and fast enough to simulate.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Literal

import numpy as np
from scipy import special

__all__ = [
    "LEVEL",
    "MIN_SEEDS",
    "ONE_SIDED_LEVEL",
    "RULE",
    "TOO_FEW_SEEDS",
    "equivalent",
    "finding_p_value",
    "gap_claim",
    "holm",
    "holm_claims",
    "mean_ci",
    "one_sided_p",
    "paired_claim",
    "t_interval",
    "verdict",
    "verdict_of",
]

MIN_SEEDS = 5
LEVEL = 0.95
ONE_SIDED_LEVEL = (1.0 - LEVEL) / 2.0
"""A one-sided claim's error rate: 2.5 %, the tail of the 95 % interval beyond the claimed side."""
TOO_FEW_SEEDS = "too few seeds"
RULE = (
    "paired over seeds (same seeds, same test domains); a claim 'a > b' is reproduced when the 95 % Student t "
    "CI of the mean per-seed difference a - b lies above 0 (a one-sided paired t test at level 2.5 %, its "
    "p-value reported); 'flat' / 'holds' when the whole 95 % t CI lies within the stated margin; with fewer "
    f"than {MIN_SEEDS} seeds no claim is made (verdict 'too few seeds')"
)

Direction = Literal["greater", "less"]


def _t_quantile(df: int) -> float:
    """``scipy.stats.t.ppf(0.975, df)``, by the special function it calls (the distribution object's
    argument checks cost ~0.4 ms a call; the values are the same, see the tests)."""
    return float(special.stdtrit(df, 1.0 - ONE_SIDED_LEVEL))


def t_interval(
    values: Sequence[float] | np.ndarray, axis: int = -1
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean of ``values`` along ``axis`` and its 95 % Student t interval, for a whole batch at once.

    Returns arrays ``(mean, low, high)`` over the other axes; NaN bounds with fewer than 2 values, and
    ``[mean, mean]`` when every value is the same (no spread, no uncertainty).
    """
    x = np.moveaxis(np.asarray(values, dtype=np.float64), axis, -1)
    n = x.shape[-1]
    if n == 0:
        nan = np.full(x.shape[:-1], np.nan)
        return nan, nan.copy(), nan.copy()
    mean = x.mean(axis=-1)
    if n < 2:
        nan = np.full(mean.shape, np.nan)
        return mean, nan, nan.copy()
    half = _t_quantile(n - 1) * x.std(axis=-1, ddof=1) / np.sqrt(n)
    return mean, mean - half, mean + half


def one_sided_p(values: Sequence[float] | np.ndarray, direction: Direction, axis: int = -1) -> np.ndarray:
    """The one-sided paired t test's p-value of "mean > 0" (``greater``) or "mean < 0" (``less``).

    NaN with fewer than 2 values; with no spread 0 (mean on the claimed side), 1 (other side) or 0.5 (0).
    """
    x = np.moveaxis(np.asarray(values, dtype=np.float64), axis, -1)
    n = x.shape[-1]
    if n < 2:
        return np.full(x.shape[:-1], np.nan)
    mean, sd = x.mean(axis=-1), x.std(axis=-1, ddof=1)
    sign = 1.0 if direction == "greater" else -1.0
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(
            sd > 0, sign * mean * np.sqrt(n) / np.where(sd > 0, sd, 1.0), np.sign(sign * mean) * np.inf
        )
    t = np.where(np.isnan(t) & (sd == 0), 0.0, t)  # no spread, mean 0: inf * 0
    return special.stdtr(n - 1, -t)  # scipy.stats.t.sf(t, n - 1)


def mean_ci(values: Sequence[float] | np.ndarray) -> tuple[float, float, float]:
    """Mean of ``values`` and its 95 % Student t interval (NaN bounds for fewer than 2 values)."""
    mean, low, high = t_interval(np.ravel(np.asarray(values, dtype=np.float64)))
    return float(mean), float(low), float(high)


def verdict(reproduced: bool, seeds: int) -> str:
    """``"yes"``, ``"no"``, or ``"too few seeds"`` when fewer than :data:`MIN_SEEDS` seeds were run."""
    if seeds < MIN_SEEDS:
        return TOO_FEW_SEEDS
    return "yes" if reproduced else "no"


def _paired(
    a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray
) -> tuple[np.ndarray, tuple[float, ...]]:
    """The per-seed differences ``a - b`` and their mean with its 95 % t interval."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.shape != b.shape:
        raise ValueError(f"paired values need the same shape, got {a.shape} and {b.shape}")
    d = np.ravel(a - b)
    return d, tuple(float(v) for v in t_interval(d))


def paired_claim(
    a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray, direction: Direction
) -> dict[str, object]:
    """Is ``a`` greater (or less) than ``b``, paired by seed? The difference, its CI, p-value and verdict."""
    d, (mean, low, high) = _paired(a, b)
    holds = bool(low > 0 if direction == "greater" else high < 0) and d.size >= MIN_SEEDS
    return {
        "reproduced": holds,
        "verdict": verdict(holds, d.size),
        "difference": mean,
        "ci95": [low, high],
        "p_value": float(one_sided_p(d, direction)),
        "seeds": int(d.size),
        "claim": f"a {'>' if direction == 'greater' else '<'} b",
    }


def equivalent(
    a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray, margin: float
) -> dict[str, object]:
    """Does ``a`` stay within ``margin`` of ``b`` (the whole CI of the paired difference in ±margin)?"""
    d, (mean, low, high) = _paired(a, b)
    holds = bool(d.size >= MIN_SEEDS and -margin <= low and high <= margin)
    # two one-sided tests: d > -margin and d < margin; the equivalence's p-value is the larger of the two
    tost = max(float(one_sided_p(d + margin, "greater")), float(one_sided_p(d - margin, "less")))
    return {
        "reproduced": holds,
        "verdict": verdict(holds, d.size),
        "difference": mean,
        "ci95": [low, high],
        "p_value": tost,
        "margin": float(margin),
        "seeds": int(d.size),
        "claim": "|a - b| within margin",
    }


def gap_claim(
    learned: Sequence[float] | np.ndarray,
    none: Sequence[float] | np.ndarray,
    reference: Sequence[float] | np.ndarray,
    threshold: float,
) -> dict[str, object]:
    """Does ``learned`` close at least ``threshold`` of the gap from ``none`` to ``reference``, paired by seed?

    "Approaches optimal" as a test: the claim is ``(learned - none) > threshold · (reference - none)`` on the
    mean, i.e. the paired t claim on ``d_i = (learned_i - none_i) - threshold · (reference_i - none_i)``,
    linear in each seed's scores, so its error rate is the rule's. ``gap_closed`` is the ratio of the means,
    ``(mean learned - mean none) / (mean reference - mean none)`` (None where reference and none tie).
    """
    learned, none, reference = (np.asarray(x, dtype=np.float64) for x in (learned, none, reference))
    claim = paired_claim(learned - none, threshold * (reference - none), "greater")
    span = float(reference.mean() - none.mean())
    closed = float(learned.mean() - none.mean()) / span if span != 0 else None
    return {
        **claim,
        "claim": f"gap closed > {threshold:g} (learned - none > {threshold:g} x (reference - none))",
        "threshold": float(threshold),
        "gap_closed": closed,
    }


def finding_p_value(finding: Mapping[str, Any]) -> float:
    """One p-value for a finding made of one claim or several that must all hold (intersection-union).

    A finding's own ``p_value`` if it has one, else the largest ``p_value`` of the claims inside it: a
    finding "A and B" is rejected only when each part is, so its level is that of its weakest part. NaN when
    it holds no p-value.
    """
    if isinstance(finding.get("p_value"), float | int) and not isinstance(finding.get("p_value"), bool):
        return float(finding["p_value"])
    found: list[float] = []

    def walk(entry: Any) -> None:
        if isinstance(entry, Mapping):
            p = entry.get("p_value")
            if isinstance(p, float | int) and not isinstance(p, bool):
                found.append(float(p))
                return
            for value in entry.values():
                walk(value)
        elif isinstance(entry, list | tuple):
            for value in entry:
                walk(value)

    walk(finding)
    return float("nan") if not found or any(np.isnan(found)) else max(found)


def _claim_seeds(entry: Any) -> list[int]:
    """The seed counts of every claim (a mapping with ``difference`` and ``seeds``) inside ``entry``."""
    found: list[int] = []
    if isinstance(entry, Mapping):
        seeds = entry.get("seeds")
        if "difference" in entry and isinstance(seeds, int) and not isinstance(seeds, bool):
            found.append(seeds)
        for value in entry.values():
            found += _claim_seeds(value)
    elif isinstance(entry, list | tuple):
        for value in entry:
            found += _claim_seeds(value)
    return found


def verdict_of(finding: Mapping[str, Any], seeds: int | None = None) -> str:
    """The verdict of a finding with a ``reproduced`` bool, built from one claim or several.

    ``"yes"`` when reproduced; otherwise ``"too few seeds"`` when any claim inside it has fewer than
    :data:`MIN_SEEDS` seeds (a finding that keeps no claim's count: when ``seeds``, the run's seed count,
    is below it), else ``"no"``.
    """
    if finding.get("reproduced") is True:
        return "yes"
    counts = _claim_seeds(finding) or ([int(seeds)] if seeds is not None else [])
    return TOO_FEW_SEEDS if counts and min(counts) < MIN_SEEDS else "no"


def holm(p_values: Sequence[float] | np.ndarray) -> list[float]:
    """Holm's step-down adjusted p-values of a family of claims (NaN counts as 1): reject where ≤ the level.

    Sorted ascending, the ``i``-th smallest (from 0) is multiplied by ``m - i``, capped at 1, and made
    non-decreasing; rejecting where the adjusted value is at most :data:`ONE_SIDED_LEVEL` keeps the chance
    of any false claim in the family at most that level.
    """
    p = np.asarray(p_values, dtype=np.float64).ravel()
    p = np.where(np.isnan(p), 1.0, p)
    m = p.size
    order = np.argsort(p, kind="stable")
    adjusted = np.minimum(1.0, np.maximum.accumulate((m - np.arange(m)) * p[order])) if m else p
    out = np.empty(m)
    out[order] = adjusted
    return [float(v) for v in out]


def holm_claims(
    claims: Mapping[str, Mapping[str, Any]], level: float = ONE_SIDED_LEVEL
) -> dict[str, dict[str, Any]]:
    """The family ``claims`` (name -> :func:`paired_claim` result) with Holm-adjusted verdicts.

    Each is copied with ``p_holm`` (its adjusted p-value) and ``family`` (the family's size) added, and
    ``reproduced`` / ``verdict`` redecided: reproduced when ``p_holm`` ≤ ``level`` and it has the seeds.
    """
    names = list(claims)
    adjusted = holm([claims[name]["p_value"] for name in names])
    result = {}
    for name, p in zip(names, adjusted):
        claim = dict(claims[name])
        holds = bool(p <= level and claim["seeds"] >= MIN_SEEDS)
        claim.update(p_holm=p, family=len(names), reproduced=holds, verdict=verdict(holds, claim["seeds"]))
        result[name] = claim
    return result
