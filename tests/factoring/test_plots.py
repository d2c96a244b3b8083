"""Figures are written as PNG files (Agg backend, atomic)."""

from __future__ import annotations

import numpy as np
from sklearn.tree import DecisionTreeClassifier

from factoring import plots
from factoring.factorer import OptionFactorer
from factoring.plots import (
    coinciding,
    plot_decision_tree,
    plot_learning_curves,
    plot_metric_versus,
    smoothed_band,
)
from tests.factoring.test_factorer import known_dependency_log

PNG = b"\x89PNG\r\n\x1a\n"


def test_learning_curves_and_trees_are_png(tmp_path):
    curves = {"a": np.arange(40.0).reshape(2, 20), "b": -np.ones((2, 20))}
    path = plot_learning_curves(curves, tmp_path / "curves.png", "test")
    assert path.read_bytes().startswith(PNG)
    factorer = OptionFactorer(random_state=0).fit(known_dependency_log(np.random.default_rng(0)))
    tree = plot_decision_tree(factorer.trees_["a"], factorer.feature_names_, tmp_path / "tree.png", "a")
    assert tree.read_bytes().startswith(PNG)
    versus = plot_metric_versus([0, 4], {"m": ([1, 2], [0.1, 0.2])}, tmp_path / "v.png", "t", "N", "AUC")
    assert versus.read_bytes().startswith(PNG)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["curves.png", "tree.png", "v.png"]


def test_band_smooths_each_seed_then_averages():
    mean, std = smoothed_band(np.array([[0.0, 2.0], [2.0, 4.0]]), window=2)
    np.testing.assert_allclose(mean, [1.0, 2.0])
    np.testing.assert_allclose(std, [1.0, 1.0])


class Drawn:
    """The figures a plot function saved, kept open for inspection (``save_figure`` replaced)."""

    def __init__(self, monkeypatch):
        self.figures = []
        monkeypatch.setattr(
            plots, "save_figure", lambda figure, path, dpi=120: self.figures.append(figure) or path
        )

    def texts(self) -> list[str]:
        axes = self.figures[-1].axes[0]
        return [child.get_text() for child in axes.get_children() if hasattr(child, "get_text")]

    def legend_is_right_of_the_axes(self) -> bool:
        figure = self.figures[-1]
        figure.canvas.draw()
        axes = figure.axes[0]
        legend = axes.get_legend().get_window_extent()
        return legend.x0 >= axes.get_window_extent().x1


def test_the_legend_is_outside_the_data_area(monkeypatch, tmp_path):
    drawn = Drawn(monkeypatch)
    plot_learning_curves({"a": np.zeros((2, 30)), "b": np.ones((2, 30))}, tmp_path / "c.png", "t")
    assert drawn.legend_is_right_of_the_axes()
    plot_metric_versus([0, 4], {"m": ([1, 2], [0.1, 0.2])}, tmp_path / "v.png", "t", "N", "AUC")
    assert drawn.legend_is_right_of_the_axes()


def test_identical_curves_are_named_on_the_plot(monkeypatch, tmp_path):
    drawn = Drawn(monkeypatch)
    same = -np.arange(60.0).reshape(2, 30)
    curves = {
        "factored, 3 kitchens": same,
        "factored, 4 kitchens": same.copy(),
        "none": same * 2,
        "unfactored": same * 2,
    }
    plot_learning_curves(curves, tmp_path / "c.png", "t")
    note = " ".join(next(text for text in drawn.texts() if text.startswith("identical")).split())
    assert "factored, 3 kitchens = factored, 4 kitchens" in note and "none = unfactored" in note
    plot_learning_curves({"a": same, "b": same + 1}, tmp_path / "d.png", "t")
    assert not any(text.startswith("identical") for text in drawn.texts())


def test_coinciding_groups_only_identical_arrays():
    a = np.arange(4.0)
    assert coinciding({"x": a, "y": a.copy(), "z": a + 1e-12, "w": a + 1e-12}) == [["x", "y"], ["z", "w"]]
    assert coinciding({"x": a, "y": a[:3]}) == []


def test_a_single_leaf_tree_picture_names_its_class(monkeypatch, tmp_path):
    drawn = Drawn(monkeypatch)
    tree = DecisionTreeClassifier().fit(np.zeros((5, 2)), np.ones(5))
    plot_decision_tree(tree, ["o1", "o2"], tmp_path / "t.png", "x")
    boxes = [text for text in drawn.texts() if "samples =" in text]
    assert boxes and all("class = changed" in text for text in boxes)
    log_tree = DecisionTreeClassifier(random_state=0).fit(
        np.array([[0, 0], [1, 0], [0, 1]]), np.array([0, 1, 1])
    )
    plot_decision_tree(log_tree, ["o1", "o2"], tmp_path / "u.png", "x")
    boxes = [text for text in drawn.texts() if "samples =" in text]
    assert len(boxes) == log_tree.tree_.node_count and all("class = " in text for text in boxes)


def test_a_tree_picture_says_what_splits_at_half_and_minus_half_mean(monkeypatch, tmp_path):
    drawn = Drawn(monkeypatch)
    tree = DecisionTreeClassifier(random_state=0).fit(np.array([[-1.0], [0.0], [1.0]]), np.array([0, 0, 1]))
    plot_decision_tree(tree, ["hasBlueKey"], tmp_path / "t.png", "tree of hasBlueKey")
    notes = " ".join(text.get_text() for text in drawn.figures[-1].texts)
    assert "'column <= 0.5'" in notes and "left = 0" in notes
    assert "'variable <= -0.5'" in notes and "absent from that domain" in notes and "-1" in notes
    assert drawn.figures[-1].axes[0].get_title() == "tree of hasBlueKey"


def test_a_long_legend_puts_the_note_under_the_axes_and_bars_may_be_asymmetric(monkeypatch, tmp_path):
    drawn = Drawn(monkeypatch)
    series = {f"m{i}": ([float(i), float(i)], [[0.5, 0.5], [1.0, 2.0]]) for i in range(plots.LEGEND_ROOM)}
    series["copy"] = series["m0"]
    plot_metric_versus([1, 2], series, tmp_path / "v.png", "t", "tasks", "AUC")
    figure = drawn.figures[-1]
    figure.canvas.draw()
    axes = figure.axes[0]
    note = next(
        c for c in axes.get_children() if hasattr(c, "get_text") and c.get_text().startswith("identical")
    )
    assert "m0 = copy" in note.get_text()
    assert note.get_window_extent().y1 < axes.get_window_extent().y0  # below the axes, clear of the legend
    assert [tick for tick in axes.get_xticks()] == [1, 2]  # counts: no ticks between them
    bars = axes.containers[1].lines[2][0].get_segments()  # m1's vertical bars, one per point
    np.testing.assert_allclose(
        [segment[:, 1] for segment in bars], [[0.5, 2.0], [0.5, 3.0]]
    )  # 0.5 below, 1 / 2 above
    assert drawn.legend_is_right_of_the_axes()
