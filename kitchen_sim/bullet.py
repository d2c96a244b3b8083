"""The one place the kitchen imports PyBullet: ``from kitchen_sim.bullet import p``.

PyBullet's C extension prints ``pybullet build time: ...`` when it is imported (to standard output or
standard error, depending on the build). In a sweep that banner lands in the middle of the progress
output and of results a user pipes into a file, so the import runs with file descriptors 1 and 2
pointed at ``/dev/null``, and the C library's buffers are flushed before they are restored (a pipe is
fully buffered: without the flush the banner would appear at exit instead). What Python printed
before is flushed first, so nothing of ours is swallowed; an import error is raised after the
descriptors are restored, so it is still seen.
"""

from __future__ import annotations

import ctypes
import os
import sys
from types import ModuleType

__all__ = ["p"]


def _flush_c_streams() -> None:
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # no C library to ask (not Linux/macOS): nothing buffered by us
        pass


def _import_without_banner() -> ModuleType:
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (AttributeError, OSError, ValueError):
            pass
    try:
        saved = {fd: os.dup(fd) for fd in (1, 2)}
    except OSError:  # a standard stream is closed: nothing to keep clean
        import pybullet

        return pybullet
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in saved:
            os.dup2(devnull, fd)
        import pybullet

        _flush_c_streams()
    finally:
        for fd, copy in saved.items():
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)
    return pybullet


p = sys.modules.get("pybullet") or _import_without_banner()
