"""The tabular G-test and grow-shrink parent selection on data with known (in)dependences."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import chi2_contingency

from factoring.phi_learners.independence import codes_of, combine, g_test, select_parents


def test_the_marginal_g_statistic_is_scipys_log_likelihood_ratio():
    rng = np.random.default_rng(0)
    x = rng.integers(0, 3, 400)
    y = (rng.random(400) < 0.3 + 0.2 * x).astype(int)
    table = np.zeros((2, 3))
    np.add.at(table, (y, x), 1)
    statistic, p, dof, _ = chi2_contingency(table, correction=False, lambda_="log-likelihood")
    result = g_test(y, x)
    assert result.statistic == pytest.approx(statistic)
    assert result.dof == dof
    assert result.p_value == pytest.approx(p)


def test_dependence_is_found_and_independence_is_not():
    rng = np.random.default_rng(1)
    x = rng.integers(0, 2, 500)
    noise = rng.integers(0, 4, 500)
    assert g_test(x, x).p_value < 1e-10
    assert g_test(x, noise).p_value > 0.01


def test_a_variable_screened_off_by_the_conditioning_set_is_independent():
    rng = np.random.default_rng(2)
    cause = rng.integers(0, 2, 300)
    copy = cause.copy()  # y and w both copy the cause: dependent, but not given it
    assert g_test(cause, copy).p_value < 1e-10
    result = g_test(cause, copy, cause)
    assert (result.dof, result.p_value) == (0, 1.0)


def test_small_strata_are_left_out():
    y = np.array([0, 1, 0, 1, 0, 1])
    x = np.array([0, 1, 0, 1, 0, 1])
    z = np.arange(6) // 2  # three strata of two rows
    assert g_test(y, x, z, min_count=3).dof == 0
    assert g_test(y, x, z, min_count=2).dof == 3


def test_grow_shrink_finds_the_parents_and_drops_the_redundant():
    rng = np.random.default_rng(3)
    a, b = rng.integers(0, 2, 800), rng.integers(0, 2, 800)
    target = a & b
    candidates = [rng.integers(0, 3, 800), a, b, a.copy()]  # noise, a, b, a duplicate
    chosen = select_parents(target, candidates, alpha=0.01, max_parents=3)
    assert chosen in ([1, 2], [2, 3])
    assert select_parents(target, candidates, alpha=0.01, max_parents=1) in ([1], [2], [3])
    assert select_parents(np.ones(800, dtype=int), candidates, alpha=0.01, max_parents=3) == []


@pytest.mark.parametrize(("alpha", "parents"), [(0.0, 1), (1.0, 1), (0.05, -1)])
def test_bad_levels_and_bounds_are_refused(alpha, parents):
    with pytest.raises(ValueError):
        select_parents(np.array([0, 1]), [np.array([0, 1])], alpha, parents)


def test_codes_and_pairs_are_dense():
    assert codes_of(np.array([5.0, -1.0, 5.0])).tolist() == [1, 0, 1]
    assert combine(np.array([0, 0, 1]), np.array([1, 0, 1])).tolist() == [1, 0, 2]
