"""Capture what C code writes to a file descriptor (PyBullet's and OpenCV's messages bypass Python).

Used where a library reports only by printing: PyBullet's EGL plugin names the meshes it cannot draw
on stdout (:mod:`kitchen_sim.rendering`), OpenCV's FFMPEG backend names the codecs it lacks on stderr
(:mod:`kitchen_sim.video`). The descriptor is redirected for the block only; it is process-wide, so
another thread writing to it meanwhile is captured too.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from collections.abc import Iterator

__all__ = ["Captured", "captured_fd"]


class Captured:
    """Text written to the descriptor inside :func:`captured_fd` (complete once the block has ended)."""

    text: str = ""


@contextlib.contextmanager
def captured_fd(fd: int = 1) -> Iterator[Captured]:
    """Redirect file descriptor ``fd`` (1 stdout, 2 stderr) to a temporary file for the block."""
    capture = Captured()
    stream = sys.stdout if fd == 1 else sys.stderr
    with contextlib.suppress(ValueError, OSError, AttributeError):
        stream.flush()
    saved = os.dup(fd)
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), fd)
        try:
            yield capture
        finally:
            with contextlib.suppress(ValueError, OSError, AttributeError):
                stream.flush()
            os.dup2(saved, fd)
            os.close(saved)
            sink.seek(0)
            capture.text = sink.read().decode("utf-8", "replace")
