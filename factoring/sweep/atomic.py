"""Atomic file writes: write a temporary file in the target's folder, then rename it into place.

A reader (or a resumed sweep) therefore sees either the old file or the complete new one, never a
half-written one, whatever kills the writer. ``os.replace`` is atomic on POSIX within one file system,
which holds because the temporary file is created next to its target.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path

__all__ = ["atomic_write", "write_bytes"]


def atomic_write(path: str | os.PathLike[str], write: Callable[[str], None], suffix: str = "") -> Path:
    """Call ``write(temporary_path)``, then rename the temporary file to ``path``.

    The file gets the mode a plain ``open()`` would give it (``mkstemp`` alone makes it 0600). If
    ``write`` raises, the temporary file is removed and ``path`` is left as it was.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        handle, temporary = tempfile.mkstemp(
            dir=path.parent, prefix=f".{path.stem}.", suffix=suffix or path.suffix
        )
    except OSError as exc:
        raise _naming(exc, path) from None
    os.close(handle)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(temporary, 0o666 & ~umask)
    try:
        write(temporary)
        os.replace(temporary, path)
    except OSError as exc:
        raise _naming(exc, path) from None
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)
    return path


def _naming(error: OSError, path: Path) -> OSError:
    """``error`` as an ``OSError`` of the same kind that names ``path`` (the file being written)."""
    return type(error)(error.errno, f"{error.strerror or error} (writing {path})") if error.errno else error


def write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically, flushed to disk before the rename."""

    def write(temporary: str) -> None:
        with open(temporary, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())

    return atomic_write(path, write)
