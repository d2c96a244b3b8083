"""Error types shared by every layout kind (grid and kitchen).

Every problem with a layout is a ``ValueError`` subclass, so the CLI turns it into one line
``error: ...`` and exit code 2. The message always names the problem, e.g.
``missing field 'goal'`` or ``key 'red' at (12, 3) outside the 10x10 grid``.

- :class:`LayoutError` is the base: catch it to handle any layout problem.
- :class:`InvalidLayoutError`: a layout document or object is malformed (missing or mistyped field,
  a position outside the grid, two objects on one cell, an unknown colour).
- :class:`UnsolvableLayoutError`: the layout is well formed but the task cannot be completed in it
  (checked by search over the dynamics, never assumed).
- :class:`SamplingError`: a sampler used up its bounded number of attempts without finding a valid
  layout.
"""

from __future__ import annotations

__all__ = ["LayoutError", "InvalidLayoutError", "UnsolvableLayoutError", "SamplingError"]


class LayoutError(ValueError):
    """Base class of every layout problem; a ``ValueError`` so the CLI reports it as bad input."""


class InvalidLayoutError(LayoutError):
    """A layout is malformed: a missing or mistyped field, an out-of-grid position, overlapping objects."""


class UnsolvableLayoutError(LayoutError):
    """A well-formed layout in which the task cannot be completed (e.g. the goal is not reachable)."""


class SamplingError(LayoutError):
    """A layout sampler did not find a valid layout within its bounded number of attempts."""
