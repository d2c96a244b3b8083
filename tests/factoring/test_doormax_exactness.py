"""In a deterministic domain DOORMAX predicts every transition it has already seen exactly.

This holds whatever the representation: when the conditions suffice, failure conditions are exact and
learned conjunctions keep covering their examples; when they do not, the contradiction moves the
(action, attribute) to the exact tabular model. Checked as a property over random corridors, random
subsets of the condition terms and random action sequences (gymnasium's Taxi: in the adapter's tests).
"""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from factoring.doormax import DoormaxLearner
from tests.factoring.test_doormax_corridor import ALL_TERMS, Corridor, walk


def assert_exact_on_seen(learner: DoormaxLearner, seen: list[tuple]) -> None:
    for state, action, next_state, reward, terminated in seen:
        prediction = learner.predict(state, action)
        assert prediction is not None, (state, action)
        assert prediction.next_state == next_state
        assert prediction.reward == reward
        assert prediction.terminated == terminated


@settings(max_examples=60, deadline=None)
@given(
    length=st.integers(2, 8),
    interior=st.lists(st.integers(2, 7), max_size=2, unique=True),
    with_goal=st.booleans(),
    term_mask=st.lists(st.booleans(), min_size=len(ALL_TERMS), max_size=len(ALL_TERMS)),
    actions=st.lists(st.integers(0, 1), min_size=1, max_size=80),
    seed=st.integers(0, 2**16),
)
def test_predictions_on_seen_transitions_are_exact(length, interior, with_goal, term_mask, actions, seed):
    interior = tuple(x for x in interior if x < length)
    terms = tuple(t for t, keep in zip(ALL_TERMS, term_mask) if keep)
    corridor = Corridor(length, interior_walls=interior, start=None, terms=terms)
    free = corridor.free_cells()
    if len(free) < 2:
        return
    corridor.goal = free[-1] if with_goal else None
    learner = DoormaxLearner(corridor.description)
    assert_exact_on_seen(learner, walk(corridor, learner, actions, seed))
