"""Why an option execution stops: one enum for Python and the numba kernels, and the rule choosing it.

An execution applies the option's policy step by step. After each step it stops at the first rule that
holds, in this order:

1. the episode ended (the goal was reached)                                  → ``EPISODE_END``
2. the new state is in the termination set β                                 → ``TERMINATED``
3. the episode's step cap is used up                                         → ``TRUNCATED``
4. the policy has no action for the new (projected) state — the option is stuck → ``UNKNOWN_STATE``
5. the new latent state was already visited during this execution           → ``LOOP``

Rule 5 is ours (the dissertation is silent): dynamics and policy are deterministic, so a revisit means the
option would cycle for ever, e.g. a projected policy that walks into a wall. Ending it at the revisit gives
the same state the cycle would be stuck in, without burning the episode's step budget.

:func:`first_stop` is that order, written once. It is compiled, so the numba kernels call it, and Python
callers (the reference learner, :mod:`factoring.rollout`) call the same function.

The values are also the column indices of a learner's stop counts, so they are fixed. The kernels read the
plain-int constants below (numba freezes a module-level int at compile time); numba's on-disk cache does
not notice a change to this file, so renumbering would also need the ``__pycache__`` directories cleared.
"""

from __future__ import annotations

from enum import IntEnum
from typing import Final

from numba import njit

__all__ = [
    "CONTINUE",
    "EPISODE_END",
    "LOOP",
    "N_STOP_REASONS",
    "TERMINATED",
    "TRUNCATED",
    "UNKNOWN_STATE",
    "StopReason",
    "first_stop",
]


class StopReason(IntEnum):
    """Why an option execution ended (column index of the learner's stop counts)."""

    TERMINATED = 0
    EPISODE_END = 1
    TRUNCATED = 2
    UNKNOWN_STATE = 3
    LOOP = 4

    @property
    def stuck(self) -> bool:
        """One of the two stuck rules: the policy had no action, or the execution revisited a state."""
        return self in (StopReason.UNKNOWN_STATE, StopReason.LOOP)


TERMINATED: Final = int(StopReason.TERMINATED)
EPISODE_END: Final = int(StopReason.EPISODE_END)
TRUNCATED: Final = int(StopReason.TRUNCATED)
UNKNOWN_STATE: Final = int(StopReason.UNKNOWN_STATE)
LOOP: Final = int(StopReason.LOOP)
N_STOP_REASONS: Final = len(StopReason)
CONTINUE: Final = -1
""":func:`first_stop`'s answer when no rule holds: the execution goes on."""


@njit(cache=True)
def first_stop(
    episode_ended: bool, terminated: bool, out_of_steps: bool, has_action: bool, revisited: bool
) -> int:  # pragma: no cover - compiled; every branch is exercised through its callers
    """The first rule (see the module docstring) that stops the execution after a step, or ``CONTINUE``."""
    if episode_ended:
        return EPISODE_END
    if terminated:
        return TERMINATED
    if out_of_steps:
        return TRUNCATED
    if not has_action:
        return UNKNOWN_STATE
    if revisited:
        return LOOP
    return CONTINUE
