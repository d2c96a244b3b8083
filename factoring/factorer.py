"""Algorithm 1 (learn option factoring) and the :class:`OptionFactorer` estimator.

Algorithm 1 of the dissertation: for every variable's tree, for every leaf that predicts "changed",
take the traversal from the root to that leaf; every option whose column is split on along it depends on
that variable, so the variable joins the option's *factored state set* φ(o). The result is a set of
variable **names** per option.

Two readings the dissertation leaves open, and the defaults chosen here:

- ``branch="any"`` (default): an option counts wherever its column is split on along the path, whichever
  way the path goes — the pseudocode tests only "o ∈ traversal". This is what puts ``hasBlueKey`` into
  φ(openBlueDoor) (§3.1.1: φ(openBlueDoor) = {hasBlueKey, blueDoorOpen}): the ``hasBlueKey`` tree routes
  the ``getBlueKey`` rows through splits on other option columns. ``branch="executed"`` counts an option
  only where the path takes its "executed" side (column > 0.5).
- ``single_leaf="none"`` (default): a variable whose tree is a single "changed" leaf (it changes under
  every option, like ``x``) has no option on any path and so joins no φ — the dissertation's behaviour.
  ``single_leaf="all"`` adds such a variable to the φ of every option seen in the log instead.

Trajectories of domains with different variables are joined by name first
(:func:`factoring.trajectories.join_trajectories`).

Ties. When the log cannot tell an option's effect from a state condition — e.g. ``getRedKey`` only ever
ran while ``hasRedKey = 0``, so a split on the option column and a split on ``hasRedKey`` separate the
changes equally well — CART breaks the tie by its random feature order (``random_state``), and Algorithm 1
credits the option only if its column won. This is the method's behaviour, kept as is; refinement over
more domains, where factored options run from states their original options never started in, breaks
such confounding (§3.2).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Literal

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.tree import DecisionTreeClassifier
from sklearn.utils import check_random_state

from factoring.models import fit_variable_models, informative_columns, leaf_paths
from factoring.trajectories import MISSING, Trajectories, change_indicators, design_matrix, join_trajectories

__all__ = ["OptionFactorer", "factor_options"]


def factor_options(
    trees: Mapping[str, DecisionTreeClassifier],
    feature_names: Sequence[str],
    option_names: Sequence[str],
    branch: Literal["any", "executed"] = "any",
    single_leaf: Literal["none", "all"] = "none",
) -> dict[str, frozenset[str]]:
    """Algorithm 1: the factored state set φ(o) of every option from the per-variable trees.

    ``feature_names`` names the trees' input columns; columns named in ``option_names`` are option columns.
    Every option of ``option_names`` gets an entry, possibly empty.
    """
    if branch not in ("any", "executed"):
        raise ValueError(f"branch must be 'any' or 'executed', got {branch!r}")
    if single_leaf not in ("none", "all"):
        raise ValueError(f"single_leaf must be 'none' or 'all', got {single_leaf!r}")
    option_column = {i: name for i, name in enumerate(feature_names) if name in set(option_names)}
    factored: dict[str, set[str]] = {name: set() for name in option_names}
    for variable, tree in trees.items():
        if tree.tree_.node_count == 1:
            if single_leaf == "all" and next(leaf_paths(tree))[0]:
                for name in option_names:
                    factored[name].add(variable)
            continue
        for predicts_change, path in leaf_paths(tree):
            if not predicts_change:
                continue
            for feature, went_right in path:
                if feature in option_column and (branch == "any" or went_right):
                    factored[option_column[feature]].add(variable)
    return {name: frozenset(found) for name, found in factored.items()}


class OptionFactorer(BaseEstimator):
    """Learns per-variable transition models from option executions and the φ of every option.

    Follows scikit-learn's estimator conventions: ``__init__`` only stores parameters, :meth:`fit`
    returns ``self``, learned state ends in ``_``.

    Parameters
    ----------
    random_state : int, RandomState, Generator or None
        Seed of the trees (the same for every tree; see :mod:`factoring.models`).
    branch : {"any", "executed"}
        Which option columns on a path count (see the module docstring).
    single_leaf : {"none", "all"}
        What a variable whose tree is a single "changed" leaf joins (see the module docstring).
    criterion, max_depth, min_samples_split, min_samples_leaf, min_impurity_decrease
        Passed to every ``DecisionTreeClassifier`` (defaults: scikit-learn's, fully grown CART trees).
        ``min_impurity_decrease`` prunes splits that explain almost nothing; fully grown trees split on
        the agent's position until every leaf is pure, which puts ``x``, ``y`` and ``direction`` into
        almost every φ (the overfitting of the dissertation's Fig. 4.4a). The grid and kitchen
        experiments set it (see their ``--min-impurity-decrease``).
    fill_value : float
        Value of a variable in rows of domains that lack it, when logs are joined by name.

    Attributes
    ----------
    trees_ : dict[str, DecisionTreeClassifier]
        One fitted tree per variable (name).
    factored_sets_ : dict[str, frozenset[str]]
        φ per option name.
    variable_names_, option_names_ : tuple[str, ...]
        Variables and options of the joined log, canonical order.
    feature_names_ : tuple[str, ...]
        Names of the trees' input columns (constant columns dropped).
    n_samples_ : int
        Number of option executions fitted on.
    """

    def __init__(
        self,
        random_state: int | np.random.RandomState | np.random.Generator | None = None,
        branch: Literal["any", "executed"] = "any",
        single_leaf: Literal["none", "all"] = "none",
        criterion: str = "gini",
        max_depth: int | None = None,
        min_samples_split: int = 2,
        min_samples_leaf: int = 1,
        min_impurity_decrease: float = 0.0,
        fill_value: float = MISSING,
    ) -> None:
        self.random_state = random_state
        self.branch = branch
        self.single_leaf = single_leaf
        self.criterion = criterion
        self.max_depth = max_depth
        self.min_samples_split = min_samples_split
        self.min_samples_leaf = min_samples_leaf
        self.min_impurity_decrease = min_impurity_decrease
        self.fill_value = fill_value

    def _tree_seed(self) -> int:
        if isinstance(self.random_state, np.random.Generator):
            return int(self.random_state.integers(2**31 - 1))
        return int(check_random_state(self.random_state).randint(2**31 - 1))

    def fit(self, trajectories: Trajectories | Iterable[Trajectories], y: None = None) -> OptionFactorer:
        """Fit the per-variable trees on the (joined) log and run Algorithm 1."""
        parts = [trajectories] if isinstance(trajectories, Trajectories) else list(trajectories)
        joined = join_trajectories(parts, fill_value=self.fill_value)
        features, names = design_matrix(joined)
        targets = change_indicators(joined)
        keep = informative_columns(features)
        if keep.size == 0:  # nothing varies: every tree is one leaf, fitted on one (constant) column
            keep = np.zeros(1, dtype=np.int64)
        seed = self._tree_seed()
        self.feature_names_ = tuple(names[i] for i in keep)
        self.variable_names_ = joined.variable_names
        self.option_names_ = joined.option_names
        self.n_samples_ = len(joined)
        params = {
            "criterion": self.criterion,
            "max_depth": self.max_depth,
            "min_samples_split": self.min_samples_split,
            "min_samples_leaf": self.min_samples_leaf,
            "min_impurity_decrease": self.min_impurity_decrease,
        }
        self.trees_ = fit_variable_models(features[:, keep], targets, joined.variable_names, seed, params)
        self.factored_sets_ = factor_options(
            self.trees_, self.feature_names_, joined.option_names, self.branch, self.single_leaf
        )
        return self
