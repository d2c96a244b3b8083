"""One run at a time per ``--out``: a POSIX lock on ``OUT/.lock`` for the life of a run.

The kernel drops the lock when the process dies, even by SIGKILL, and forked pool workers do not
inherit it, so a second run on the same folder is refused instead of clearing or mixing the first
one's units. The lock file is opened with ``O_NOFOLLOW`` and must be a plain file with one link: a
symbolic or hard link planted at ``OUT/.lock`` is refused, never truncated, so a run cannot be made to
overwrite a file outside ``OUT``.

The lock file is removed when the run ends (normally or by an exception; a killed run leaves it, and
the next run takes it over). It is unlinked while still locked, and a run that acquires a lock checks
that ``OUT/.lock`` is still the file it locked (else it opens the new one), so two runs never hold
locks on different files of the same folder.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import stat
from collections.abc import Iterator
from pathlib import Path

from factoring.sweep.errors import LockError

__all__ = ["LockError", "lock_store"]

_FLAGS = os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC


def _open_lock(path: Path) -> int:
    try:
        descriptor = os.open(path, _FLAGS, 0o666)
    except OSError as exc:
        if path.is_symlink():
            raise LockError(
                f"{path} is a symbolic link; a run's lock must be a plain file (remove the link)"
            ) from None
        raise LockError(f"cannot open the run lock {path} ({exc.strerror})") from None
    info = os.fstat(descriptor)
    if not stat.S_ISREG(info.st_mode) or info.st_nlink != 1:
        os.close(descriptor)
        what = "has other hard links" if stat.S_ISREG(info.st_mode) else "is not a plain file"
        raise LockError(f"{path} {what}; a run's lock must be a plain file of its own (remove it)")
    return descriptor


@contextlib.contextmanager
def lock_store(root: str | os.PathLike[str]) -> Iterator[None]:
    """Hold ``root``'s run lock; :class:`LockError` at once if another live process holds it."""
    path = Path(root) / ".lock"
    for _ in range(100):
        descriptor = _open_lock(path)
        try:
            fcntl.lockf(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(descriptor, 32, 0).decode(errors="replace").strip() or "?"
            os.close(descriptor)
            raise LockError(
                f"{root} is in use by another run (pid {holder}); wait for it or choose another --out"
            ) from None
        if _same_file(descriptor, path):
            break
        os.close(descriptor)  # the holder removed it as we opened it: lock the file now there
    else:  # pragma: no cover - a folder whose lock keeps being replaced
        raise LockError(f"{path} keeps being replaced; is another run starting and ending on {root}?")
    try:
        os.ftruncate(descriptor, 0)
        os.pwrite(descriptor, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        try:
            if _same_file(descriptor, path):
                path.unlink()  # still locked: a run that opened it re-checks and opens a new file
        except OSError:
            pass
        os.close(descriptor)  # closing releases the lock


def _same_file(descriptor: int, path: Path) -> bool:
    """``path`` still names the open file ``descriptor`` (not removed, not replaced)."""
    try:
        named = os.stat(path, follow_symlinks=False)
    except OSError:
        return False
    held = os.fstat(descriptor)
    return (named.st_dev, named.st_ino) == (held.st_dev, held.st_ino)
