"""Pool workers that never outlive the run that started them.

A sweep's pool workers are forked from the main process. If that process is killed (``kill PID``,
``timeout``, a scheduler, the out-of-memory killer), a plain worker is reparented to init and waits on
its pipe forever, holding its share of memory. So each worker, in its initializer:

- asks Linux to send it SIGKILL when its parent dies (``prctl(PR_SET_PDEATHSIG)``, through ctypes), and
  checks the run is still alive (it may have died before the request);
- starts a watchdog thread that exits the worker once its parent changes or the run's main process is
  gone: the fallback where ``prctl`` is not available, and a second guard where it is.

The worker's parent is the main process under the ``fork`` start method (Linux's default up to Python
3.13) and the fork server under ``forkserver`` (the default from 3.14), which itself exits when the main
process does; both are covered, since the worker watches its actual parent and the main process.
- ignores Ctrl-C (the terminal sends SIGINT to the whole process group; the parent decides what an
  interrupt means, see :mod:`factoring.sweep.executors`) and restores the default SIGTERM action (a fork
  inherits the parent's Python handler, which would turn the parent's "stop" into a traceback here).

:func:`kill_workers` is what the parent calls when it is interrupted: running units are abandoned at once
(their results would arrive after the run has already decided to stop; ``--resume`` recomputes them).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import signal
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor

__all__ = ["bind_to_parent", "kill_workers", "set_parent_death_signal", "watch_parent"]

_PR_SET_PDEATHSIG = 1


def set_parent_death_signal(signum: int = signal.SIGKILL) -> bool:
    """Have the kernel send ``signum`` to this process when its parent exits; False where unsupported."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(signum), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # it exists, under another user
        return True
    return True


def watch_parent(main: int, interval: float = 0.5) -> threading.Thread:
    """A daemon thread that ends this process (exit status 1) once its parent changes or ``main`` is gone."""
    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent and _alive(main):
            time.sleep(interval)
        os._exit(1)

    thread = threading.Thread(target=watch, name="parent-watchdog", daemon=True)
    thread.start()
    return thread


def bind_to_parent(main: int) -> None:
    """Make this worker die with the run whose main process is ``main``; see the module docstring."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    parent = os.getppid()
    set_parent_death_signal(signal.SIGKILL)
    if os.getppid() != parent or not _alive(main):  # the run died before the request took effect
        os._exit(1)
    watch_parent(main)


def kill_workers(pool: ProcessPoolExecutor) -> None:
    """SIGKILL every live worker process of ``pool`` (the parent is stopping; their units are abandoned)."""
    processes = getattr(pool, "_processes", None) or {}
    for process in list(processes.values()):
        if process.is_alive():
            try:
                process.kill()
            except (OSError, ValueError):  # already gone, or already closed
                pass
