"""The figure of the finding: total reward against the number of training tasks, with 95 % CIs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from factored_skills.experiments import method_tables as reporting
from factored_skills.experiments.method_tables import TOTAL_REWARD_FIGURE, total_reward_figure


def entry(mean: float, low: float, high: float) -> dict:
    return {"total_reward": {"mean": mean, "ci95": [low, high], "std": 1.0}}


TABLE = {
    "factored": {"1": entry(10.0, 8.0, 11.0), "2": entry(20.0, 15.0, 26.0)},
    "none": {"1": entry(-5.0, -6.0, -1.0), "2": entry(-5.0, -6.0, -1.0)},
    "unfactored": {"1": entry(-5.0, -6.0, -1.0), "2": entry(-5.0, -6.0, -1.0)},
}


@pytest.fixture
def drawn(monkeypatch):
    """The arguments :func:`total_reward_figure` hands to the plot."""
    calls = []
    monkeypatch.setattr(reporting, "plot_metric_versus", lambda *a: calls.append(a) or a[2])
    return calls


def test_points_are_the_mean_and_bars_the_asymmetric_interval(tmp_path, drawn):
    assert total_reward_figure(tmp_path, TABLE, "grid initial", "tasks")() == tmp_path / TOTAL_REWARD_FIGURE
    x, series, _, title, xlabel, _ = drawn[0]
    assert x == [1, 2] and xlabel == "tasks" and "95 % CI" in title
    means, bars = series["factored"]
    assert list(means) == [10.0, 20.0]
    assert bars.tolist() == [[2.0, 5.0], [1.0, 6.0]]  # below, above: an interval need not be symmetric


def test_one_seed_draws_no_bars_and_says_so(tmp_path, drawn):
    single = {"factored": {"1": {"total_reward": {"mean": 3.0, "ci95": [None, None]}}}}
    total_reward_figure(tmp_path, single, "kitchen run", "kitchens")()
    _, series, _, title, _, _ = drawn[0]
    assert series["factored"][1].tolist() == [[0.0], [0.0]] and "single seed" in title
    assert not math.isnan(series["factored"][0][0])


def test_the_png_is_written_with_a_note_on_coinciding_methods(tmp_path, monkeypatch):
    notes = []
    real = reporting.plot_metric_versus.__globals__["_legend_outside"]

    def spy(axes, data):
        notes.append(reporting.plot_metric_versus.__globals__["coinciding"](data))
        real(axes, data)

    monkeypatch.setitem(reporting.plot_metric_versus.__globals__, "_legend_outside", spy)
    path = total_reward_figure(tmp_path, TABLE, "grid initial", "number of training tasks")()
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert notes == [[["none", "unfactored"]]]
    assert np.asarray(TABLE["none"]["1"]["total_reward"]["ci95"]).size == 2  # the table is left as it was
