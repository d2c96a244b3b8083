"""The stop rule: the first of the five rules that holds wins, and the kernels' constants are the enum's."""

from __future__ import annotations

import itertools

import pytest

from factoring import stops
from factoring.stops import CONTINUE, StopReason, first_stop

RULES = (
    StopReason.EPISODE_END,
    StopReason.TERMINATED,
    StopReason.TRUNCATED,
    StopReason.UNKNOWN_STATE,
    StopReason.LOOP,
)


@pytest.mark.parametrize("flags", list(itertools.product([False, True], repeat=5)))
def test_the_first_rule_that_holds_is_the_reason(flags):
    ended, terminated, out_of_steps, has_action, revisited = flags
    holds = [ended, terminated, out_of_steps, not has_action, revisited]
    expected = next((reason for reason, rule_holds in zip(RULES, holds) if rule_holds), CONTINUE)
    assert first_stop(*flags) == expected
    assert first_stop.py_func(*flags) == expected  # the compiled rule and its source agree


def test_the_values_are_the_stop_count_columns_and_the_constants_match():
    assert [reason.name for reason in StopReason] == [
        "TERMINATED",
        "EPISODE_END",
        "TRUNCATED",
        "UNKNOWN_STATE",
        "LOOP",
    ]
    assert [int(reason) for reason in StopReason] == list(range(5)) and stops.N_STOP_REASONS == 5
    for reason in StopReason:
        assert getattr(stops, reason.name) == reason and type(getattr(stops, reason.name)) is int
    assert CONTINUE not in set(StopReason)


def test_only_the_two_stuck_rules_are_stuck():
    assert {reason for reason in StopReason if reason.stuck} == {StopReason.UNKNOWN_STATE, StopReason.LOOP}
