"""The statistics rule: paired t intervals with their stated error rate, deterministic, no claim from too few
seeds ("too few seeds", not "no"), Holm's correction over a family of claims."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy import stats

from factoring.statistics import (
    MIN_SEEDS,
    ONE_SIDED_LEVEL,
    RULE,
    TOO_FEW_SEEDS,
    equivalent,
    holm,
    holm_claims,
    mean_ci,
    paired_claim,
    t_interval,
    verdict_of,
)

REPLICATIONS = 4000
"""Null draws per case: the false-positive rate's standard error is 0.25 points, a quarter of the tolerance."""


def test_a_consistent_paired_gain_is_reproduced_and_the_interval_is_deterministic():
    rng = np.random.default_rng(3)
    base = rng.normal(0, 100, 20)
    better = base + 5 + rng.normal(0, 1, 20)  # unpaired, the spread of base would hide the gain
    claim = paired_claim(better, base, "greater")
    assert claim["reproduced"] and claim["verdict"] == "yes" and claim["ci95"][0] > 0 and claim["seeds"] == 20
    assert claim["p_value"] < ONE_SIDED_LEVEL
    assert json.dumps(claim) == json.dumps(paired_claim(better, base, "greater"))  # byte-identical on rerun
    against = paired_claim(better, base, "less")
    assert not against["reproduced"] and against["verdict"] == "no"
    assert against["p_value"] == pytest.approx(1 - claim["p_value"])


def test_noise_is_not_a_finding_and_few_seeds_prove_nothing():
    rng = np.random.default_rng(4)
    a, b = rng.normal(0, 1, 30), rng.normal(0, 1, 30)
    assert not paired_claim(a, b, "greater")["reproduced"]
    assert paired_claim(a, b, "greater")["verdict"] == "no"
    few = np.arange(MIN_SEEDS - 1, dtype=float)
    claim = paired_claim(few + 100, few, "greater")
    assert not claim["reproduced"] and claim["verdict"] == TOO_FEW_SEEDS
    assert equivalent(few, few, margin=1)["verdict"] == TOO_FEW_SEEDS
    assert np.isnan(mean_ci([1.0])[1])
    assert np.isnan(paired_claim([1.0], [0.0], "greater")["p_value"])


def test_equivalence_needs_the_whole_interval_inside_the_margin():
    base = np.linspace(100, 200, 10)
    assert equivalent(base + 1, base, margin=5)["reproduced"]
    assert not equivalent(base + 10, base, margin=5)["reproduced"]
    wobbly = base + np.array([-8, 8] * 5)
    held = equivalent(wobbly, base, margin=2)
    assert not held["reproduced"] and held["verdict"] == "no"  # mean 0, but too uncertain for ±2


def test_the_interval_and_p_value_are_scipys_one_sample_t_test():
    rng = np.random.default_rng(5)
    for n in (2, 5, 6, 13):
        d = rng.normal(0.3, 1.0, n)
        mean, low, high = mean_ci(d)
        reference = stats.ttest_1samp(d, 0.0)
        assert [low, high] == pytest.approx(list(reference.confidence_interval(0.95)), rel=1e-12)
        for direction in ("greater", "less"):
            p = paired_claim(d, np.zeros(n), direction)["p_value"]
            assert p == pytest.approx(stats.ttest_1samp(d, 0.0, alternative=direction).pvalue, rel=1e-10)
    batch = rng.normal(size=(7, 9))
    means, lows, highs = t_interval(batch)
    assert [lows[3], highs[3]] == pytest.approx(list(mean_ci(batch[3])[1:]), rel=1e-14)
    assert "Student t" in RULE and "too few seeds" in RULE


def test_no_spread_is_no_uncertainty():
    claim = paired_claim(np.full(6, 3.0), np.zeros(6), "greater")
    assert claim["ci95"] == [3.0, 3.0] and claim["p_value"] == 0.0 and claim["reproduced"]
    tie = paired_claim(np.ones(6), np.ones(6), "greater")
    assert tie["p_value"] == 0.5 and not tie["reproduced"]


def _null(kind: str, n: int) -> np.ndarray:
    """``REPLICATIONS`` rows of ``n`` null paired differences (mean 0), from a fixed Generator."""
    rng = np.random.default_rng(20240 + n)
    if kind == "normal":
        return rng.normal(0.0, 1.0, (REPLICATIONS, n))
    if kind == "exponential_pair":  # a - b, each exponential: skewed scores, a symmetric difference
        return rng.exponential(1.0, (REPLICATIONS, n)) - rng.exponential(1.0, (REPLICATIONS, n))
    return rng.exponential(1.0, (REPLICATIONS, n)) - 1.0  # a skewed difference: centred exponential


def _rate(draws: np.ndarray, direction: str) -> float:
    zeros = np.zeros(draws.shape[1])
    return float(np.mean([paired_claim(row, zeros, direction)["reproduced"] for row in draws]))


@pytest.mark.parametrize("n", [5, 10, 20])
@pytest.mark.parametrize("kind", ["normal", "exponential_pair"])
def test_the_false_positive_rate_is_the_stated_one(kind, n):
    """Null paired differences through the verdicts' own path: a claim "a > b" reproduced 2.5 % ± 1 point of
    the time for normal differences; for differences of skewed (exponential) scores — heavier tails than
    normal — at most 2.5 % + 1 point (the t test is conservative there: 1.5 % at 5 seeds)."""
    rate = _rate(_null(kind, n), "greater")
    if kind == "normal":
        assert abs(rate - ONE_SIDED_LEVEL) <= 0.01, f"{kind}, {n} seeds: {rate:.2%} false positives"
    else:
        assert 0.01 <= rate <= ONE_SIDED_LEVEL + 0.01, f"{kind}, {n} seeds: {rate:.2%} false positives"


@pytest.mark.parametrize("n", [5, 10, 20])
def test_a_skewed_difference_errs_on_its_long_tail_side_only(n):
    """The rule's known limit: when the difference itself is right-skewed (centred exponential), claims
    toward the long tail stay under nominal, claims against it exceed it (10.9 %, 9.6 %, 7.8 % at 5, 10, 20
    seeds; the old percentile bootstrap gave 18.3 %, 12.5 %, 8.3 % on the same kind of draws)."""
    draws = _null("centred_exponential", n)[: REPLICATIONS // 2]
    assert _rate(draws, "greater") <= ONE_SIDED_LEVEL
    assert _rate(draws, "less") <= 0.125


def test_a_true_effect_of_one_sd_is_found_at_20_seeds_as_often_as_the_power_says():
    from factored_skills.power import power

    rng = np.random.default_rng(7)
    draws = rng.normal(1.0, 1.0, (2000, 20))
    rate = _rate(draws, "greater")
    assert rate > 0.8
    assert rate == pytest.approx(power(1.0, 20), abs=0.01)


def test_holm_adjusts_step_down():
    assert holm([0.01, 0.04, 0.03, 0.005]) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert holm([0.02, float("nan")]) == pytest.approx([0.04, 1.0])
    assert holm([]) == []
    rng = np.random.default_rng(8)
    base = rng.normal(0, 1, 10)
    family = {
        "clear": paired_claim(base + 3, base, "greater"),
        "marginal": paired_claim(base + rng.normal(0.75, 1, 10), base, "greater"),
        "few": paired_claim(base[:3] + 3, base[:3], "greater"),
    }
    adjusted = holm_claims(family)
    assert adjusted["clear"]["verdict"] == "yes" and adjusted["few"]["verdict"] == TOO_FEW_SEEDS
    assert all(c["family"] == 3 and c["p_holm"] >= family[name]["p_value"] for name, c in adjusted.items())
    assert adjusted["marginal"]["reproduced"] == (adjusted["marginal"]["p_holm"] <= ONE_SIDED_LEVEL)
    assert family["clear"].get("p_holm") is None  # the claims are copied, not changed


def test_a_finding_of_several_claims_has_one_verdict():
    few = paired_claim(np.arange(3.0) + 1, np.arange(3.0), "greater")
    enough = paired_claim(np.arange(6.0), np.arange(6.0), "greater")
    assert verdict_of({"reproduced": False, "after_1": few, "after_2": few}) == TOO_FEW_SEEDS
    assert verdict_of({"reproduced": False, "per_n": {"0": enough}}) == "no"
    assert verdict_of({**enough, "reproduced": True}) == "yes"
    assert verdict_of({"reproduced": False, "auc_gain": [1.0]}) == "no"  # keeps no seed count ...
    assert verdict_of({"reproduced": False, "auc_gain": [1.0]}, seeds=2) == TOO_FEW_SEEDS  # ... unless told
