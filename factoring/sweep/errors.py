"""The result store's errors: each a ``ValueError``, so the CLI answers it with one line and exit 2."""

from __future__ import annotations

__all__ = ["CorruptResult", "LockError", "StoreError", "WorkerLost"]


class StoreError(ValueError):
    """The store cannot be used as asked (bad manifest, other config, unfinished sweep without resume)."""


class CorruptResult(ValueError):
    """A unit file that is truncated, altered, unreadable or written for another config."""


class LockError(StoreError):
    """The folder's lock is held by another run, or its lock file is not a plain file of its own."""


class WorkerLost(ChildProcessError):
    """A pool worker died mid-unit (killed, out of memory): an ``OSError``, so the CLI prints one line."""
