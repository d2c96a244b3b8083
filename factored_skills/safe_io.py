"""Output folders and result JSON that cannot surprise: checked paths, unique probes, standard JSON.

- :func:`check_out_folder` refuses an ``--out`` that is empty (``Path("")`` would silently mean the
  current folder), a symbolic link that leads nowhere (a loop, a missing target: ``mkdir`` would say
  ``[Errno 17] File exists``) or something that is not a folder, all before anything is written;
  :func:`make_out_folder` then creates the folder and proves it writable with a probe file of a unique
  name (``mkstemp``: created exclusively, never through a link, so two runs started at the same moment
  do not race and a planted ``.write-test`` link is never followed).
- :func:`input_files` lists the JSON files a user names as input (one file, or a folder of them): in
  sorted order, at most a bounded number, never through a symbolic link (a link planted in a folder of
  layouts could point anywhere), each a regular file — all checked before anything is read.
- :func:`finite_json` is what every results JSON file goes through: JSON has no NaN or Infinity, so a
  non-finite number (a standard error over one seed is infinite) is written as ``null``, and the file is
  standard JSON that any reader parses.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path
from typing import Any

__all__ = [
    "MAX_INPUT_FILES",
    "check_out_folder",
    "check_sub_folder",
    "finite_json",
    "input_files",
    "make_out_folder",
    "make_sub_folder",
]

MAX_INPUT_FILES = 200
"""Most files one input folder may hold (the benchmark's whole kitchen dataset is 30 layouts)."""
MAX_FOLDER_ENTRIES = 10_000
"""Most entries of any kind an input folder is read for: listing stops there (and at :data:`MAX_INPUT_FILES`
matching files), so a folder of a million files is refused at once, not listed."""


def check_out_folder(out: str | os.PathLike[str], flag: str = "--out") -> Path:
    """``out`` as a path, if it is usable as an output folder (existing or not); ``ValueError`` if not."""
    text = os.fspath(out)
    if not text:
        raise ValueError(f"{flag} is empty; name a folder ({flag} . for the current one)")
    path = Path(text)
    if path.is_symlink() and not path.exists():
        raise ValueError(
            f"{flag} {text!r} is a symbolic link that leads nowhere (a loop, or its target is missing)"
        )
    if path.exists() and not path.is_dir():
        raise ValueError(f"{flag} {text!r} exists and is not a directory")
    return path


def make_out_folder(out: str | os.PathLike[str], flag: str = "--out") -> Path:
    """Check ``out`` (:func:`check_out_folder`), create it and prove it writable; one-line errors."""
    path = check_out_folder(out, flag)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OSError(f"cannot create {flag} {os.fspath(out)!r}: {exc.strerror or exc}") from None
    try:
        handle, probe = tempfile.mkstemp(dir=path, prefix=".write-test-")
        os.close(handle)
        os.unlink(probe)
    except OSError as exc:
        raise OSError(f"cannot write to {flag} {os.fspath(out)!r}: {exc.strerror or exc}") from None
    return path


def input_files(
    path: str | os.PathLike[str], flag: str, suffix: str = ".json", limit: int = MAX_INPUT_FILES
) -> tuple[Path, ...]:
    """The input files ``path`` names: itself if it is a file, else its ``*suffix`` entries, sorted by name.

    ``ValueError`` (one line naming ``flag``) if ``path`` is missing, is a symbolic link or holds one among
    its ``*suffix`` entries, is neither a file nor a folder, or is a folder without such files or with more
    than ``limit``. Other entries of a folder (a README, subfolders) are left alone.
    """
    text = os.fspath(path)
    if not text:
        raise ValueError(f"{flag} is empty; name a layout file or a folder of them")
    given = Path(text)
    if given.is_symlink():
        raise ValueError(f"{flag} {text}: is a symbolic link; name the file or folder itself")
    if given.is_file():
        return (given,)
    if not given.exists():
        raise ValueError(f"{flag} {text}: no such file or folder")
    if not given.is_dir():
        raise ValueError(f"{flag} {text}: neither a file nor a folder")
    entries: list[Path] = []
    try:
        with os.scandir(given) as listing:
            for seen, entry in enumerate(listing, start=1):
                if entry.name.endswith(suffix):
                    entries.append(given / entry.name)
                if len(entries) > limit:  # stop counting: a folder of a million files is not listed
                    raise ValueError(
                        f"{flag} {text}: the folder holds more than {limit} {suffix} files, at most {limit} are read"
                    )
                if seen > MAX_FOLDER_ENTRIES:
                    raise ValueError(
                        f"{flag} {text}: the folder holds more than {MAX_FOLDER_ENTRIES:,} entries; "
                        f"give a folder of at most {limit} layout files"
                    )
    except OSError as exc:
        raise ValueError(f"{flag} {text}: cannot list the folder ({exc.strerror or exc})") from None
    entries.sort()
    if not entries:
        raise ValueError(f"{flag} {text}: the folder holds no {suffix} files")
    for entry in entries:
        if entry.is_symlink():
            raise ValueError(f"{flag} {entry}: is a symbolic link, which is never followed")
        if not entry.is_file():
            raise ValueError(f"{flag} {entry}: not a regular file")
    return tuple(entries)


def make_sub_folder(root: Path, name: str, flag: str = "--out") -> Path:
    """``root / name``, a folder a run makes for one of its sub-runs, created without following links.

    ``ValueError`` (one line) if the path exists as a symbolic link (planted: the run never made it, and
    a store written through it would land outside ``root``) or as something that is not a folder.
    :func:`check_sub_folder` makes the same checks creating nothing, so a command checks every sub-run
    before the first one starts.
    """
    path = check_sub_folder(root, name, flag)
    try:
        os.mkdir(path)  # mkdir never follows a link at its last component: a link planted now fails here
    except FileExistsError:
        check_sub_folder(root, name, flag)
    except OSError as exc:
        raise OSError(f"cannot create {path}: {exc.strerror or exc}") from None
    return path


def check_sub_folder(root: Path, name: str, flag: str = "--out") -> Path:
    """:func:`make_sub_folder`'s checks, creating nothing."""
    if not name or "/" in name or name in (".", ".."):
        raise ValueError(f"{flag}: {name!r} is not a folder name")
    path = Path(root) / name
    if path.is_symlink():
        raise ValueError(f"{flag} {path}: is a symbolic link, which a run never follows; remove it")
    if os.path.lexists(path) and not path.is_dir():
        raise ValueError(f"{flag} {path}: exists and is not a folder")
    return path


def finite_json(document: Any) -> Any:
    """``document`` with every non-finite float replaced by None (JSON ``null``); the rest unchanged."""
    if isinstance(document, float):
        return document if math.isfinite(document) else None
    if isinstance(document, dict):
        return {key: finite_json(value) for key, value in document.items()}
    if isinstance(document, (list, tuple)):
        return [finite_json(value) for value in document]
    return document
