"""One decision-tree model per state variable (dissertation §3.1).

Each model is a scikit-learn ``DecisionTreeClassifier`` (CART) that predicts, from the start state and
the one-hot option columns, whether the variable changes during the option's execution. Unlike TEXPLORE's
models these split on options rather than primitive actions.

Two details make the models independent of how a domain lays out its variables:

- columns come in canonical order (variables sorted by name, then options sorted by name; see
  :func:`factoring.trajectories.join_trajectories`), so permuting a domain's variables changes nothing;
- columns that are constant over the whole log are dropped before fitting. CART can never split on them,
  but scikit-learn's random visiting order of features depends on the column count, so without this an
  extra constant variable (say, a colour absent from every domain seen) could flip ties between equally
  good splits and change a tree.

Every tree gets the same ``random_state``, again so that one tree does not depend on how many others exist.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from sklearn.tree import DecisionTreeClassifier

__all__ = ["fit_variable_models", "informative_columns", "leaf_paths"]


def informative_columns(features: np.ndarray) -> np.ndarray:
    """Indices of the columns that take more than one value (the only ones CART can split on)."""
    if features.shape[0] == 0:
        return np.zeros(0, dtype=np.int64)
    return np.flatnonzero((features != features[:1]).any(axis=0))


def fit_variable_models(
    features: np.ndarray,
    targets: np.ndarray,
    variable_names: Sequence[str],
    random_state: int | None,
    tree_params: Mapping[str, Any] | None = None,
) -> dict[str, DecisionTreeClassifier]:
    """Fit one ``DecisionTreeClassifier`` per target column (variable), all on the same features."""
    if targets.shape != (features.shape[0], len(variable_names)):
        raise ValueError(
            f"targets {targets.shape} do not match {features.shape[0]} rows x {len(variable_names)}"
        )
    if features.shape[0] == 0:
        raise ValueError("cannot fit models on an empty log: no option was ever executed")
    params = dict(tree_params or {})
    # CART works in float32 (scikit-learn's DTYPE): convert once here rather than once per tree.
    features = np.asarray(features, dtype=np.float32)
    models = {}
    for j, name in enumerate(variable_names):
        tree = DecisionTreeClassifier(random_state=random_state, **params)
        models[name] = tree.fit(features, targets[:, j])
    return models


def leaf_paths(tree: DecisionTreeClassifier):
    """Yield ``(predicts_change, path)`` per leaf; ``path`` lists ``(feature, went_right)`` from the root.

    ``went_right`` means the sample's feature value exceeded the split threshold; for a one-hot option
    column (threshold 0.5) that is "this option was executed".
    """
    structure = tree.tree_
    classes = list(tree.classes_)
    changed = classes.index(1) if 1 in classes else None
    stack: list[tuple[int, tuple[tuple[int, bool], ...]]] = [(0, ())]
    while stack:
        node, path = stack.pop()
        left, right = structure.children_left[node], structure.children_right[node]
        if left == right:  # a leaf
            counts = structure.value[node, 0]
            predicts_change = changed is not None and int(np.argmax(counts)) == changed
            yield predicts_change, path
            continue
        feature = int(structure.feature[node])
        stack.append((int(right), path + ((feature, True),)))
        stack.append((int(left), path + ((feature, False),)))
