"""What software produced a sweep: package version, git commit and library versions, for the manifest."""

from __future__ import annotations

import importlib.metadata
import platform
import subprocess
from pathlib import Path

__all__ = ["LIBRARIES", "provenance"]

#: Distributions whose versions decide the numbers a sweep produces.
LIBRARIES = (
    "numpy",
    "numba",
    "scikit-learn",
    "networkx",
    "gymnasium",
    "pybullet",
    "trimesh",
    "opencv-python-headless",
    "matplotlib",
    "ray",
)


def _version(distribution: str) -> str | None:
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return None


def _git(*args: str) -> str | None:
    """Ask git about the checkout this package is imported from (None outside a checkout)."""
    try:
        done = subprocess.run(
            ["git", *args],
            cwd=Path(__file__).resolve().parent,
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip()


def provenance(package: str = "factored-skills") -> dict[str, object]:
    """Package version, git commit (and whether the tree had local changes), Python and library versions."""
    status = _git("status", "--porcelain", "--untracked-files=no")
    return {
        "package": package,
        "package_version": _version(package),
        "git_commit": _git("rev-parse", "HEAD"),
        "git_dirty": None if status is None else bool(status),
        "python": platform.python_version(),
        "libraries": {name: _version(name) for name in LIBRARIES},
    }
