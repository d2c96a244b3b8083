"""How many cores this process may use: the default number of local workers.

A module of its own, on the standard library only, so that a command line can show its ``--workers``
default without importing the sweep machinery (and its numeric stack) behind it.
"""

from __future__ import annotations

import os

__all__ = ["default_workers"]


def default_workers() -> int:
    """The cores this process may use (its CPU affinity), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)
