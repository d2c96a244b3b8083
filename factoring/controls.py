"""What the effects-only control of :mod:`factoring.methods` (``effects_only``) reads: the learned φ cut
down to what the learner says the option *changes*.

The learned φ holds an option's effects and the variables its effects and initiation depend on (and,
after Algorithm 2, whole groups). The effects-only control keeps only the first kind, so the difference
between the learned φ and it is what the learned conditions are worth. What the learner says an option
changes (:func:`learned_effects`):

- the per-option G-test learner (:class:`factoring.phi_learners.cmi.CMIFactorer`): its ``effects_``;
- the trees of Algorithm 1 (:class:`factoring.factorer.OptionFactorer`): Algorithm 1 read on the
  *executed* side of the option's column only — the variables whose tree predicts "changed" where the
  option ran (``branch="any"`` also credits an option split on along a path its rows did not take,
  which is how a condition such as ``hasBlueKey`` reaches φ(openBlueDoor)).

Either way the control is the learned φ (after grouping) intersected with those effects, per option.
"""

from __future__ import annotations

from collections.abc import Mapping

from factoring.factorer import OptionFactorer, factor_options

__all__ = ["effects_only", "learned_effects"]

PhiSets = Mapping[str, frozenset[str]]


def learned_effects(factorer: object) -> dict[str, frozenset[str]]:
    """Per option, the variables a fitted φ learner says the option changes (module docstring)."""
    effects = getattr(factorer, "effects_", None)
    if effects is not None:
        return {name: frozenset(v) for name, v in effects.items()}
    if isinstance(factorer, OptionFactorer):
        return factor_options(
            factorer.trees_, factorer.feature_names_, factorer.option_names_, "executed", factorer.single_leaf
        )
    raise TypeError(f"cannot read the effects of a {type(factorer).__name__}")


def effects_only(learned: PhiSets, effects: PhiSets) -> dict[str, frozenset[str]]:
    """The learned φ of every option restricted to its learned effects."""
    return {name: frozenset(phi) & frozenset(effects.get(name, ())) for name, phi in learned.items()}
