"""What DOORMAX knows about one (action, object class, attribute): its effects, failure conditions, or
that it is unlearnable; and the two markers a prediction returns when it has no value to give.

Split out of :mod:`factoring.doormax.learner`, whose docstring describes the rules this model follows
(how a change generalises a prediction's conjunction, when an effect type is dropped, when the whole
attribute is declared unlearnable). Kept apart from the learner because it is the unit DOORMAX learns
per attribute and can be read and tested on its own; :class:`~factoring.doormax.learner.DoormaxLearner`
keeps one per (action, class, attribute) it has seen.
"""

from __future__ import annotations

from collections.abc import Hashable
from typing import Any

from factoring.doormax.conjunction import Conjunction
from factoring.doormax.effects import EffectType

__all__ = ["TABULAR", "UNKNOWN", "AttributeModel"]


class _Marker:
    def __init__(self, name: str):
        self._name = name

    def __repr__(self) -> str:
        return self._name


#: An attribute or outcome the model cannot predict yet (planned optimistically).
UNKNOWN: Any = _Marker("UNKNOWN")
#: An attribute or outcome declared unlearnable: ask the flat tabular model.
TABULAR: Any = _Marker("TABULAR")


class AttributeModel:
    """What DOORMAX knows about one (action, class, attribute); see the module docstring."""

    def __init__(self, effect_types: tuple[EffectType, ...], k: int, n_bits: int):
        self.types: dict[str, EffectType] = {t.name: t for t in effect_types}
        self.k = k
        self.n_bits = n_bits
        self.predictions: dict[str, list[tuple[Hashable, Conjunction]]] = {t: [] for t in self.types}
        self.removed: dict[str, str] = {}
        self.failures: set[int] = set()
        self.changed_conditions: set[int] = set()
        self.unlearnable: str | None = None

    def _remove(self, type_name: str, reason: str) -> None:
        del self.predictions[type_name]
        self.removed[type_name] = reason

    def observe(self, bits: int, old: Any, new: Any) -> bool:
        """Learn from one observed value change; returns whether the model changed."""
        if self.unlearnable is not None:
            return False
        if old == new:
            if bits in self.changed_conditions:
                self.unlearnable = (
                    f"condition {Conjunction.exactly(bits, self.n_bits).pattern(self.n_bits)} was seen both "
                    "with and without a change: the conditions do not determine the effect "
                    "(noise, a stochastic effect or a missing condition)"
                )
                return True
            if bits in self.failures:
                return False
            self.failures.add(bits)
            return True
        if bits in self.failures:
            self.unlearnable = (
                f"condition {Conjunction.exactly(bits, self.n_bits).pattern(self.n_bits)} was seen both "
                "with and without a change: the conditions do not determine the effect "
                "(noise, a stochastic effect or a missing condition)"
            )
            return True
        changed = bits not in self.changed_conditions
        self.changed_conditions.add(bits)
        for type_name in list(self.predictions):
            changed |= self._learn_effect(type_name, bits, old, new)
        if not self.predictions:
            reasons = "; ".join(f"{t}: {r}" for t, r in self.removed.items())
            self.unlearnable = f"no effect type fits the observed changes ({reasons})"
            changed = True
        return changed

    def _learn_effect(self, type_name: str, bits: int, old: Any, new: Any) -> bool:
        effect_type = self.types[type_name]
        effect = effect_type.effect(old, new)
        if effect is None:
            self._remove(type_name, f"cannot express the change {old!r} -> {new!r}")
            return True
        preds = self.predictions[type_name]
        for j, (known, conj) in enumerate(preds):
            if known == effect:
                wider = conj.generalize(bits)
                if wider == conj:
                    return False
                preds[j] = (known, wider)
                break
        else:
            preds.append((effect, Conjunction.exactly(bits, self.n_bits)))
            j = len(preds) - 1
            if len(preds) > self.k:
                self._remove(type_name, f"more than k={self.k} different effects")
                return True
        mine = preds[j]
        for i, other in enumerate(preds):
            if i != j and mine[1].overlaps(other[1]):
                self._remove(
                    type_name,
                    f"effects {other[0]!r} and {mine[0]!r} have overlapping conditions "
                    f"{other[1].pattern(self.n_bits)} and {mine[1].pattern(self.n_bits)}",
                )
                break
        return True

    def predict(self, bits: int, old: Any) -> Any:
        """The predicted new value, :data:`UNKNOWN`, or :data:`TABULAR` if declared unlearnable."""
        if self.unlearnable is not None:
            return TABULAR
        if bits in self.failures:
            return old
        result = UNKNOWN
        for type_name, preds in self.predictions.items():
            effect_type = self.types[type_name]
            for effect, conj in preds:
                if conj.matches(bits):
                    value = effect_type.apply(old, effect)
                    if result is UNKNOWN:
                        result = value
                    elif value != result:
                        return UNKNOWN  # effect types disagree: DOORMAX cannot tell which is right
        return result
