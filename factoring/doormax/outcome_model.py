"""What DOORMAX knows about the rewards and termination of one (action, branch): a conjunction per outcome.

Split out of :mod:`factoring.doormax.learner`, whose docstring says how rewards and termination are
learned: per action, separately for transitions that changed nothing and those that changed the state,
over the global condition bits of the state and of the next state. Its predictions use the same
:data:`~factoring.doormax.attribute_model.UNKNOWN` and :data:`~factoring.doormax.attribute_model.TABULAR`
markers as the attribute model.
"""

from __future__ import annotations

from typing import Any

from factoring.doormax.attribute_model import TABULAR, UNKNOWN
from factoring.doormax.conjunction import Conjunction

__all__ = ["OutcomeModel"]


class OutcomeModel:
    """Rewards and termination of one (action, branch): a conjunction per distinct outcome.

    The bits are the global condition of the state followed by that of the next state.
    """

    def __init__(self, n_bits: int):
        self.n_bits = n_bits
        self.outcomes: dict[tuple[float, bool], Conjunction] = {}
        self.unlearnable: str | None = None

    def observe(self, bits: int, outcome: tuple[float, bool]) -> bool:
        if self.unlearnable is not None:
            return False
        conj = self.outcomes.get(outcome)
        wider = Conjunction.exactly(bits, self.n_bits) if conj is None else conj.generalize(bits)
        if wider == conj:
            return False
        self.outcomes[outcome] = wider
        for other, other_conj in self.outcomes.items():
            if other != outcome and wider.overlaps(other_conj):
                self.unlearnable = (
                    f"outcomes {other} and {outcome} (reward, terminated) have overlapping conditions "
                    f"{other_conj.pattern(self.n_bits)} and {wider.pattern(self.n_bits)}"
                )
                break
        return True

    def predict(self, bits: int) -> Any:
        if self.unlearnable is not None:
            return TABULAR
        found = UNKNOWN
        for outcome, conj in self.outcomes.items():
            if conj.matches(bits):
                if found is not UNKNOWN:
                    return UNKNOWN
                found = outcome
        return found
