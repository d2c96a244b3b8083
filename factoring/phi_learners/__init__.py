"""Learners of the factored state sets φ from logged option executions, selectable by name.

- ``"cart"`` — :class:`factoring.factorer.OptionFactorer`: per-variable CART trees and Algorithm 1 (the
  dissertation's method, the default everywhere);
- ``"cmi"`` — :class:`factoring.phi_learners.cmi.CMIFactorer`: per-option structure learning with tabular
  conditional-independence (G-) tests, :mod:`factoring.phi_learners.independence`.

Both fit on the same logs (one :class:`~factoring.trajectories.Trajectories` or several, joined by name)
and expose what the learning loop (:func:`factoring.learning.learn_factored_sets`) and the experiments
read: ``fit(logs) -> self``, ``factored_sets_``, ``variable_names_``, ``option_names_``,
``feature_names_``, ``n_samples_`` and ``trees_`` (empty for ``"cmi"``); both are scikit-learn
estimators, so :class:`factoring.refinement.Refinement` clones either. :class:`PhiLearner` names that
interface for type hints.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:  # a type hint only: the names of the learners stay importable without NumPy
    from factoring.trajectories import Trajectories

__all__ = ["PHI_LEARNERS", "PhiLearner"]

PHI_LEARNERS: tuple[str, ...] = ("cart", "cmi")
"""The φ learners' names: the trees and Algorithm 1, or the conditional-independence tests."""


class PhiLearner(Protocol):
    """What the learning loop needs of a φ learner (module docstring)."""

    factored_sets_: dict[str, frozenset[str]]
    trees_: Mapping[str, Any]
    feature_names_: tuple[str, ...]

    def fit(self, trajectories: Trajectories | Iterable[Trajectories], y: None = None) -> Any: ...

    def get_params(self, deep: bool = True) -> dict[str, Any]: ...
