"""The flat fallback model of DOORMAX: every observed transition, kept exactly, keyed by the full state.

Split out of :mod:`factoring.doormax.learner`: once an (action, attribute) or an (action, branch)'s
outcomes are declared unlearnable, the learner predicts them from this memory instead (unseen states are
unknown). It knows nothing about conditions or effects, only ``(state, action)`` keys and their outcomes.
"""

from __future__ import annotations

from factoring.doormax.oomdp import OOState

__all__ = ["TabularMemory"]


class TabularMemory:
    """Every observed ``(state, action) -> (next_state, reward, terminated)``: the flat fallback model.

    The prediction is the most frequent outcome, ties going to the most recent. Most keys only ever see
    one outcome, so those are stored as a bare ``(outcome, count)`` pair rather than a counter.
    """

    def __init__(self) -> None:
        self._single: dict[tuple[OOState, int], tuple[tuple[OOState, float, bool], int]] = {}
        self._multi: dict[tuple[OOState, int], dict[tuple[OOState, float, bool], int]] = {}

    def __len__(self) -> int:
        return len(self._single) + len(self._multi)

    @staticmethod
    def _mode(counts: dict[tuple[OOState, float, bool], int]) -> tuple[OOState, float, bool]:
        return max(reversed(counts.items()), key=lambda kv: kv[1])[0]

    def add(self, key: tuple[OOState, int], outcome: tuple[OOState, float, bool]) -> bool:
        """Record one observation; returns whether the predicted outcome for ``key`` changed."""
        counts = self._multi.get(key)
        if counts is not None:
            before = self._mode(counts)
            counts[outcome] = counts.get(outcome, 0) + 1
            return self._mode(counts) != before
        single = self._single.get(key)
        if single is None:
            self._single[key] = (outcome, 1)
            return True
        if single[0] == outcome:
            self._single[key] = (outcome, single[1] + 1)
            return False
        del self._single[key]
        counts = self._multi[key] = {single[0]: single[1], outcome: 1}
        return self._mode(counts) != single[0]

    def mode(self, key: tuple[OOState, int]) -> tuple[OOState, float, bool] | None:
        single = self._single.get(key)
        if single is not None:
            return single[0]
        counts = self._multi.get(key)
        return self._mode(counts) if counts else None
