"""Transfer metrics on hand-made curves."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from factoring import metrics


def test_rolling_mean_is_trailing():
    np.testing.assert_allclose(metrics.rolling_mean([1, 2, 3, 4], 2), [1, 1.5, 2.5, 3.5])
    np.testing.assert_allclose(metrics.rolling_mean([4, 4, 4], 10), [4, 4, 4])


def test_metric_values_and_sign_conventions():
    none = np.array([-500.0] * 5 + [-100.0] * 5)
    ours = np.array([-200.0] * 5 + [50.0] * 5)
    assert metrics.total_reward(ours) == -750.0
    assert metrics.jumpstart(ours, none, window=5) == 300.0
    assert metrics.asymptotic_performance(ours, window=5) == 50.0
    # AUC_none = -3000, AUC_ours = -750: gained three quarters of the baseline's magnitude.
    assert metrics.transfer_ratio(ours, none) == pytest.approx(0.75)
    assert metrics.transfer_ratio(none, none) == 0.0
    assert metrics.time_to_threshold(ours, 0.0, window=1) == 5
    assert metrics.time_to_threshold(none, 0.0, window=1) == 10  # never: censored at the length
    assert not metrics.reaches_threshold(none, 0.0)
    with pytest.raises(ValueError, match="undefined"):
        metrics.transfer_ratio(ours, np.zeros(10))


def test_summarise_over_seeds():
    curves = np.array([[0.0, 10.0], [0.0, 20.0]])
    baselines = np.array([[-10.0, -10.0], [-20.0, -20.0]])
    summary = metrics.summarise(curves, baselines, threshold=5.0, window=1)
    half = stats.t.ppf(0.975, df=1) * 5.0  # t interval of the mean of (10, 20): sd 7.07, standard error 5
    assert summary["total_reward"]["mean"] == 15.0 and summary["total_reward"]["std"] == 5.0
    assert summary["total_reward"]["ci95"] == pytest.approx([15.0 - half, 15.0 + half])
    assert summary["jumpstart"]["mean"] == 15.0
    assert summary["transfer_ratio"]["mean"] == pytest.approx(1.5)
    assert summary["time_to_threshold"]["mean"] == 1.0
    assert summary["reached_threshold"]["mean"] == 1.0
