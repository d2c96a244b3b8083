"""Interrupts that end a sweep cleanly: nothing finished is lost, and the caller learns how to go on.

Ctrl-C raises ``KeyboardInterrupt`` in the main thread; the command line turns SIGTERM into the same
(an exception with ``signum = SIGTERM``), so ``kill PID``, ``timeout`` and schedulers stop a run the way
Ctrl-C does. The runner re-raises either as :class:`Interrupted`, whose message says how many units are
kept and that ``--resume`` finishes the sweep.

:func:`deferred_signals` guards the one moment an interrupt could lose a finished unit: while its result
is being saved. A SIGINT or SIGTERM that arrives then is recorded and delivered right after the save.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from typing import Any

__all__ = ["Interrupted", "deferred_signals"]

_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(KeyboardInterrupt):
    """A run stopped by Ctrl-C (``signum`` SIGINT) or SIGTERM; the message says what was kept."""

    def __init__(self, message: str, signum: int = signal.SIGINT):
        super().__init__(message)
        self.signum = int(signum)


@contextlib.contextmanager
def deferred_signals() -> Iterator[None]:
    """Hold SIGINT and SIGTERM until the block ends, then deliver the first that came (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []

    def record(signum: int, frame: Any) -> None:
        caught.append(signum)

    previous = {signum: signal.signal(signum, record) for signum in _SIGNALS}
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        if caught:
            signal.raise_signal(caught[0])
