"""Figures: learning curves (Fig. 4.2, 4.6-4.8) and decision-tree pictures (Fig. 4.4).

Learning curves are drawn as in the dissertation: each seed's curve is smoothed by a trailing rolling mean
(window 10), then the mean over seeds is plotted with ±1 standard deviation shaded. matplotlib runs on
the Agg backend (no display needed); figures are written atomically (temporary file, then rename).

So that a figure tells its finding on its own: the legend sits outside the data area (right of the axes),
never over a curve; when two methods' data are identical (``unfactored`` = ``none`` when no option is
ever initiable, or φ unchanged between two numbers of training tasks) one line hides the other, so the
plot says so in a note under the legend, or under the axes when the legend is long (:func:`coinciding`);
and every node of a tree picture carries its class, including the single leaf of a tree fitted on one
class, which scikit-learn draws without one.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
from sklearn.tree import DecisionTreeClassifier, plot_tree

from factoring.metrics import rolling_mean

__all__ = [
    "SPLIT_NOTE",
    "coinciding",
    "plot_decision_tree",
    "plot_learning_curves",
    "plot_metric_versus",
    "save_figure",
    "smoothed_band",
]


def save_figure(figure: plt.Figure, path: str | os.PathLike[str], dpi: int = 120) -> Path:
    """Write a figure as PNG atomically and close it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=".png")
    os.close(handle)
    umask = os.umask(0)  # mkstemp makes 0600 files; give the result the mode a plain open() would
    os.umask(umask)
    os.chmod(temporary, 0o666 & ~umask)
    try:
        figure.savefig(temporary, dpi=dpi, bbox_inches="tight", format="png")
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)
        plt.close(figure)
    return path


def smoothed_band(curves: np.ndarray, window: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """Rolling-mean each seed's curve, then mean and std over seeds: ``(mean, std)`` per episode."""
    curves = np.atleast_2d(np.asarray(curves, dtype=np.float64))
    smooth = np.vstack([rolling_mean(c, window) for c in curves])
    return smooth.mean(axis=0), smooth.std(axis=0)


def coinciding(data: Mapping[str, object]) -> list[list[str]]:
    """Groups (two or more labels, in order) whose data are identical arrays: drawn, they coincide."""
    groups: list[list[str]] = []
    arrays = {label: np.asarray(value, dtype=np.float64) for label, value in data.items()}
    for label, values in arrays.items():
        for group in groups:
            first = arrays[group[0]]
            if first.shape == values.shape and np.array_equal(first, values, equal_nan=True):
                group.append(label)
                break
        else:
            groups.append([label])
    return [group for group in groups if len(group) > 1]


LEGEND_ROOM = 8
"""Legend entries that leave room under them, beside the axes, for the note on coinciding curves."""


def _legend_outside(axes: plt.Axes, data: Mapping[str, object]) -> None:
    """The legend right of the axes, and a note naming every group of identical curves: under the legend,
    or under the axes when the legend is too long to leave room beside them (:data:`LEGEND_ROOM`)."""
    axes.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, frameon=False)
    groups = coinciding(data)
    if not groups:
        return
    heading = "identical, drawn on top of each other:"
    style = {"xycoords": "axes fraction", "ha": "left", "fontsize": 7.5, "color": "dimgray"}
    if len(data) <= LEGEND_ROOM:
        lines = [heading]
        for group in groups:
            lines += [group[0], *(f"  = {label}" for label in group[1:])]
        axes.annotate("\n".join(lines), xy=(1.02, 0.0), va="bottom", **style)
    else:
        text = f"{heading} " + "; ".join(" = ".join(group) for group in groups)
        axes.annotate(text, xy=(0.0, -0.14), va="top", wrap=True, **style)


def plot_learning_curves(
    curves: Mapping[str, np.ndarray],
    path: str | os.PathLike[str],
    title: str,
    window: int = 10,
    shade: bool = True,
    styles: Mapping[str, Mapping[str, object]] | None = None,
) -> Path:
    """One line per label (mean over seeds of the smoothed curves), optionally ±1 std shaded."""
    figure, axes = plt.subplots(figsize=(7.5, 4.5))
    for label, data in curves.items():
        mean, std = smoothed_band(data, window)
        episodes = np.arange(mean.size)
        style = dict((styles or {}).get(label, {}))
        (line,) = axes.plot(episodes, mean, label=label, linewidth=1.4, **style)
        if shade:
            axes.fill_between(
                episodes, mean - std, mean + std, color=line.get_color(), alpha=0.15, linewidth=0
            )
    axes.set_xlabel("episode")
    axes.set_ylabel(f"reward per episode (rolling mean, window {window})")
    axes.set_title(title)
    axes.grid(alpha=0.3)
    _legend_outside(axes, curves)
    return save_figure(figure, path)


def plot_metric_versus(
    x: Sequence[float],
    series: Mapping[str, tuple[Sequence[float], Sequence[float]]],
    path: str | os.PathLike[str],
    title: str,
    xlabel: str,
    ylabel: str,
) -> Path:
    """A metric against a setting, one line per method (e.g. Fig. 4.9): ``series`` maps a label to
    ``(means, bars)``, bars symmetric (one value per point: a std) or ``(2, points)`` (below, above: an
    asymmetric interval such as a bootstrap CI)."""
    figure, axes = plt.subplots(figsize=(6.5, 4.2))
    for i, (label, (mean, std)) in enumerate(series.items()):  # past the 10 colours, another marker
        axes.errorbar(x, mean, yerr=std, marker="osD^v"[i // 10 % 5], capsize=3, label=label)
    axes.set_xticks(list(x))  # counts (tasks, variables): no tick between two of them
    axes.set_xlabel(xlabel)
    axes.set_ylabel(ylabel)
    axes.set_title(title)
    axes.grid(alpha=0.3)
    _legend_outside(axes, {label: np.vstack([m, s]) for label, (m, s) in series.items()})
    return save_figure(figure, path)


def _frontier(tree: DecisionTreeClassifier, max_depth: int) -> int:
    """Boxes on the widest row of the drawing: leaves above ``max_depth`` plus nodes cut at it."""
    structure = tree.tree_
    count, stack = 0, [(0, 0)]
    while stack:
        node, depth = stack.pop()
        left, right = structure.children_left[node], structure.children_right[node]
        if left == right or depth == max_depth:
            count += 1
        else:
            stack += [(int(left), depth + 1), (int(right), depth + 1)]
    return count


#: Under every tree picture: what a threshold of CART's means on the 0/1 columns of the logs.
SPLIT_NOTE = (
    "'column <= 0.5' on a 0/1 variable or option column: left = 0 (false / not executed), right = 1\n"
    "'variable <= -0.5': left = -1, the variable absent from that domain (joined logs fill it with -1;\n"
    "a parentReceptacle is -1 while held); 'changed' leaves are where the variable changed"
)


def plot_decision_tree(
    tree: DecisionTreeClassifier,
    feature_names: Sequence[str],
    path: str | os.PathLike[str],
    title: str,
    max_depth: int = 4,
) -> Path:
    """Draw a variable's tree like Fig. 4.4: nodes coloured by majority class (unchanged / changed).

    Deep trees are drawn to ``max_depth`` levels (deeper subtrees shown as "(...)") so the picture stays
    readable; the title says so when that happens.
    """
    depth = min(tree.get_depth(), max_depth)
    width = min(36.0, max(6.0, 1.7 * _frontier(tree, max_depth)))
    figure, axes = plt.subplots(figsize=(width, max(3.0, 1.7 * (depth + 1))))
    class_names = ["unchanged" if c == 0 else "changed" for c in tree.classes_]
    boxes = plot_tree(
        tree,
        feature_names=list(feature_names),
        class_names=class_names,
        filled=True,
        impurity=False,
        max_depth=max_depth,
        fontsize=8,
        ax=axes,
    )
    if len(class_names) == 1:  # scikit-learn labels no class when the tree saw only one (value = 1.0)
        for box in boxes:
            if "samples =" in box.get_text() and "class =" not in box.get_text():
                kept = [line for line in box.get_text().splitlines() if not line.startswith("value =")]
                box.set_text("\n".join([*kept, f"all {class_names[0]}", f"class = {class_names[0]}"]))
    if tree.get_depth() > max_depth:
        title += f" (first {max_depth} of {tree.get_depth()} levels)"
    axes.set_title(title)
    figure.text(  # what CART's splits at 0.5 and -0.5 mean on 0/1 columns
        0.5,
        0.005,
        SPLIT_NOTE,
        ha="center",
        va="bottom",
        fontsize=7,
        color="dimgrey",
    )
    return save_figure(figure, path)
