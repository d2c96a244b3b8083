"""A control whose φ is the learned φ itself, for the tests that check every control learns through the
learned φ's own machinery (it must learn exactly what ``factored`` learns)."""

from __future__ import annotations

from factoring.methods import PhiMethod


class LearnedAgain(PhiMethod):
    """The learned φ run as a control."""

    name = "learned_again"
    label = "learned phi, as a control"
    glossary = "the learned φ run as a control (a test's check of the machinery)."
    uses_history = True

    def sets(self, bed, j):
        return bed.learned
