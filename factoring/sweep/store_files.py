"""The result store's formats and the file-level helpers it reads and writes with: the manifest's and a
unit file's format names and version, the size bounds, the config checksum, and the checks of a parsed
manifest (:mod:`factoring.sweep.store` is the store itself)."""

from __future__ import annotations

import hashlib
import json
import math
import os
import stat
from collections.abc import Mapping
from pathlib import Path
from typing import Any, BinaryIO

from factoring.sweep.errors import StoreError
from factoring.sweep.units import Unit

MANIFEST_FORMAT = "factored-skills/sweep-manifest"
UNIT_FORMAT = "factored-skills/unit-result"
VERSION = 2
OLD_VERSIONS = {1: "pickled results"}
"""Store formats this program recognises but will not read (it only replaces them)."""
MANIFEST_LIMIT = 16 * 2**20
HEADER_LIMIT = 64 * 2**10
MAX_STORE_BYTES = 4 * 2**30
"""The most unit payload bytes :meth:`ResultStore.load_all` reads (a paper-scale kitchen sweep holds well
under 1 GB; decoding reads each array once, so results take about what their files hold)."""
PathLike = str | os.PathLike[str]
Config = Mapping[str, Any]
_READ = os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC


def config_hash(experiment: str, config: Mapping[str, Any]) -> str:
    """SHA-256 of the experiment name and its config as canonical JSON."""
    text = json.dumps({"experiment": experiment, "config": config}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _json_bytes(document: Any) -> bytes:
    return (json.dumps(document, indent=2, sort_keys=True, allow_nan=False) + "\n").encode()


def _root(root: str | os.PathLike[str]) -> Path:
    """``root`` as a path; an empty one is refused (``Path("")`` would silently mean the current folder)."""
    if not os.fspath(root):
        raise StoreError("--out is empty; name a folder (--out . for the current one)")
    return Path(root)


def _open_regular(path: Path) -> BinaryIO:
    """``path`` opened for reading without following a symbolic link; it must be a regular file."""
    descriptor = os.open(path, _READ)
    if not stat.S_ISREG(os.fstat(descriptor).st_mode):
        os.close(descriptor)
        raise OSError(0, "not a regular file", str(path))
    os.set_blocking(descriptor, True)
    return os.fdopen(descriptor, "rb")


def _refuse_constant(name: str) -> Any:
    raise ValueError(f"non-standard JSON constant {name}")


def _finite_config(config: Mapping[str, Any]) -> dict[str, Any]:
    """``config`` as the manifest will hold it (a JSON round trip); a non-finite number is refused."""
    for key, value in config.items():
        if isinstance(value, float) and not math.isfinite(value):
            raise StoreError(f"--{key.replace('_', '-')} {value}: settings must be finite numbers")
    try:
        return json.loads(json.dumps(dict(config), allow_nan=False))
    except (TypeError, ValueError) as exc:
        raise StoreError(f"the config cannot be stored as JSON ({exc})") from None


def _differences(old: Mapping[str, Any], new: Mapping[str, Any], limit: int = 3) -> str:
    keys = sorted(set(old) | set(new))
    changed = [k for k in keys if old.get(k, "<absent>") != new.get(k, "<absent>")]
    shown = ", ".join(
        f"{k}: {old.get(k, '<absent>')!r} there, {new.get(k, '<absent>')!r} here" for k in changed[:limit]
    )
    more = f" and {len(changed) - limit} more" if len(changed) > limit else ""
    return shown + more


def _unit_fields(unit: Unit) -> dict[str, Any]:
    return {
        "stage": unit.stage,
        "seed": unit.seed,
        "method": unit.method,
        "n_tasks": unit.n_tasks,
        "part": unit.part,
    }


def _manifest_problem(document: Any, old_ok: bool = False) -> str | None:
    """What is wrong with a parsed manifest, or None (an old format counts as wrong unless ``old_ok``)."""
    if not isinstance(document, dict):
        return "not a sweep manifest (not a JSON object)"
    if document.get("format") != MANIFEST_FORMAT:
        return f"not a sweep manifest (format {document.get('format')!r})"
    version = document.get("version")
    if type(version) is int and version in OLD_VERSIONS and not old_ok:
        return (
            f"a store of format {version} ({OLD_VERSIONS[version]}), which this program does not open; "
            "rerun without --resume to replace it, or choose another --out"
        )
    if version != VERSION and not (old_ok and type(version) is int and version in OLD_VERSIONS):
        return f"manifest version {version!r}, this program reads {VERSION}"
    for key, kind in (("experiment", str), ("config", dict), ("config_sha256", str), ("units", list)):
        if not isinstance(document.get(key), kind):
            return f"manifest field {key!r} missing or not a {kind.__name__}"
    if document["config_sha256"] != config_hash(document["experiment"], document["config"]):
        return "manifest config does not match its checksum (edited by hand?)"
    if not all(isinstance(u, dict) for u in document["units"]):
        return "manifest unit list is malformed (an entry is not an object)"
    try:
        [Unit(**u) for u in document["units"]]
    except (TypeError, ValueError) as exc:
        return f"manifest unit list is malformed ({exc})"
    return None
