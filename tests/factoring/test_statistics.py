"""The statistics rule: paired bootstrap CIs, deterministic, no claim from too few seeds."""

from __future__ import annotations

import numpy as np

from factoring.statistics import MIN_SEEDS, equivalent, mean_ci, paired_claim


def test_a_consistent_paired_gain_is_reproduced_and_the_interval_is_deterministic():
    rng = np.random.default_rng(3)
    base = rng.normal(0, 100, 20)
    better = base + 5 + rng.normal(0, 1, 20)  # unpaired, the spread of base would hide the gain
    claim = paired_claim(better, base, "greater")
    assert claim["reproduced"] and claim["ci95"][0] > 0 and claim["seeds"] == 20
    assert claim == paired_claim(better, base, "greater")
    assert not paired_claim(better, base, "less")["reproduced"]


def test_noise_is_not_a_finding_and_few_seeds_prove_nothing():
    rng = np.random.default_rng(4)
    a, b = rng.normal(0, 1, 30), rng.normal(0, 1, 30)
    assert not paired_claim(a, b, "greater")["reproduced"]
    few = np.arange(MIN_SEEDS - 1, dtype=float)
    assert not paired_claim(few + 100, few, "greater")["reproduced"]
    assert np.isnan(mean_ci([1.0])[1])


def test_equivalence_needs_the_whole_interval_inside_the_margin():
    base = np.linspace(100, 200, 10)
    assert equivalent(base + 1, base, margin=5)["reproduced"]
    assert not equivalent(base + 10, base, margin=5)["reproduced"]
    wobbly = base + np.array([-8, 8] * 5)
    assert not equivalent(wobbly, base, margin=2)["reproduced"]  # mean 0, but too uncertain for ±2
