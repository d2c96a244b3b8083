"""Algorithm 2 (group factoring, dissertation §3.3 and §4.4.1).

Variables carry group labels given by the domain (agent: x, y, direction; one group per key-door pair;
all vision cells; per kitchen object ...). If an option's factored state set holds at least ``t`` of a
group's variables, the whole group joins it. The dissertation compares two thresholds:

- :data:`HALF_GROUP` — at least 50 % of the group's variables (t = 0.5 in the text);
- :data:`ONE_VARIABLE` — at least one variable of the group (t = 1).

A group counts only variables of the domain whose groups are given; group members are found by name, so
groups may span variables of several domains (e.g. ``v1..v25`` from every local-view domain).
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

__all__ = ["HALF_GROUP", "MAX_COUNT", "ONE_VARIABLE", "GroupThreshold", "group_factored_sets", "groups_of"]

MAX_COUNT = 10_000
"""The largest count threshold a grouping may name (no group holds more variables)."""


@dataclass(frozen=True)
class GroupThreshold:
    """A grouping threshold: a fraction of the group's size, or an absolute count of its variables."""

    fraction: float | None = None
    count: int | None = None

    def __post_init__(self) -> None:
        if (self.fraction is None) == (self.count is None):
            raise ValueError("give exactly one of fraction or count")
        if self.fraction is not None and not 0.0 < self.fraction <= 1.0:
            raise ValueError(f"fraction must be in (0, 1], got {self.fraction}")
        if self.count is not None and self.count < 1:
            raise ValueError(f"count must be >= 1, got {self.count}")

    def required(self, group_size: int) -> int:
        """How many of a group's ``group_size`` variables must be in φ for the group to join."""
        if self.count is not None:
            return self.count
        assert self.fraction is not None
        return max(1, math.ceil(self.fraction * group_size - 1e-9))

    @classmethod
    def parse(cls, text: str) -> GroupThreshold:
        """``'half'`` / ``'0.5'`` / ``'50%'`` → fraction; ``'one'`` / ``'1'`` → one variable."""
        value = text.strip().lower()
        echo = repr(text) if len(text) <= 40 else repr(text[:40]) + "..."
        if value in ("one", "1"):
            return ONE_VARIABLE
        if value in ("half", "0.5", "50%"):
            return HALF_GROUP
        if value.endswith("%"):
            return cls(fraction=float(value[:-1]) / 100.0)
        try:
            number = float(value)
        except ValueError:
            raise ValueError(
                f"unknown grouping threshold {echo} (use 'half', 'one', a fraction or N%)"
            ) from None
        if not math.isfinite(number) or number <= 0:
            raise ValueError(f"grouping threshold {echo} must be a fraction in (0, 1] or a whole count >= 1")
        if number < 1:
            return cls(fraction=number)
        if number != int(number) or number > MAX_COUNT:
            raise ValueError(
                f"grouping threshold {echo}: a count of variables must be a whole number in 1..{MAX_COUNT}"
            )
        return cls(count=int(number))

    @property
    def label(self) -> str:
        if self.count is not None:
            return f"t={self.count}"
        return f"t={self.fraction:g}"


HALF_GROUP = GroupThreshold(fraction=0.5)
ONE_VARIABLE = GroupThreshold(count=1)


def groups_of(variable_groups: Mapping[str, str]) -> dict[str, frozenset[str]]:
    """Invert ``variable -> group`` into ``group -> variables``."""
    members: dict[str, set[str]] = defaultdict(set)
    for variable, group in variable_groups.items():
        members[group].add(variable)
    return {group: frozenset(names) for group, names in members.items()}


def group_factored_sets(
    factored_sets: Mapping[str, Iterable[str]],
    variable_groups: Mapping[str, str],
    threshold: GroupThreshold,
) -> dict[str, frozenset[str]]:
    """Algorithm 2: add a whole group to φ(o) when φ(o) holds at least ``threshold`` of its variables."""
    groups = groups_of(variable_groups)
    grouped: dict[str, frozenset[str]] = {}
    for option, phi in factored_sets.items():
        result = set(phi)
        for members in groups.values():
            if len(members & set(phi)) >= threshold.required(len(members)):
                result |= members
        grouped[option] = frozenset(result)
    return grouped
