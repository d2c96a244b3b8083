"""The result store: a manifest plus one checksummed file per finished unit, in a sweep's ``--out``.

Layout::

    OUT/manifest.json          experiment, full config and its hash, the unit list, provenance
    OUT/units/<unit id>.unit   one JSON header line, then the pickled result

A unit file's header records the format version, the unit, the config hash, and the size and SHA-256 of
the payload that follows, so a file that was truncated, altered or written for another config is
detected (:class:`CorruptResult`) before a byte of it is unpickled. Files are written atomically
(:func:`factoring.sweep.atomic.write_bytes`), so a crash leaves either the whole file or none.

The rules for opening a store (:meth:`ResultStore.open`) keep finished work from being lost or mixed:

- no manifest: a new sweep starts;
- ``resume``: the manifest must describe the same experiment and config, or :class:`StoreError` names
  what differs; finished units are kept and the rest run;
- no ``resume``: a store of another experiment is refused (its outputs would be overwritten); a store of
  this experiment whose units are all finished is replaced (its results are reproducible from its
  config); an unfinished one is refused, pointing at ``--resume``, so hours of work are not discarded by
  a forgotten flag.

One run at a time: :func:`lock_store` takes a POSIX lock on ``OUT/.lock`` for the life of a run (the
kernel drops it when the process dies, even by SIGKILL, and forked pool workers do not inherit it), so a
second run on the same folder is refused instead of clearing or mixing the first one's units.

Pickle is used for payloads because results hold numpy arrays and fitted scikit-learn trees; the
checksum guards against damage, not against a malicious file: only open stores you or your cluster wrote.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import os
import pickle
from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from factoring.sweep.atomic import write_bytes
from factoring.sweep.provenance import provenance
from factoring.sweep.units import Unit

__all__ = ["CorruptResult", "ResultStore", "StoreError", "config_hash", "lock_store"]

MANIFEST_FORMAT = "factored-skills/sweep-manifest"
UNIT_FORMAT = "factored-skills/unit-result"
VERSION = 1


class StoreError(ValueError):
    """The store cannot be used as asked (bad manifest, other config, unfinished sweep without resume)."""


class CorruptResult(ValueError):
    """A unit file that is truncated, altered, unreadable or written for another config."""


def config_hash(experiment: str, config: Mapping[str, Any]) -> str:
    """SHA-256 of the experiment name and its config as canonical JSON."""
    text = json.dumps({"experiment": experiment, "config": config}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


@contextlib.contextmanager
def lock_store(root: str | os.PathLike[str]) -> Iterator[None]:
    """Hold ``root``'s run lock; :class:`StoreError` at once if another live process holds it."""
    path = Path(root) / ".lock"
    descriptor = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        try:
            fcntl.lockf(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(descriptor, 32, 0).decode(errors="replace").strip() or "?"
            raise StoreError(f"{root} is in use by another run (pid {holder}); wait for it or choose another --out") from None
        os.ftruncate(descriptor, 0)
        os.pwrite(descriptor, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(descriptor)  # closing releases the lock


def _json_bytes(document: Any) -> bytes:
    return (json.dumps(document, indent=2, sort_keys=True) + "\n").encode()


def _differences(old: Mapping[str, Any], new: Mapping[str, Any], limit: int = 3) -> str:
    keys = sorted(set(old) | set(new))
    changed = [k for k in keys if old.get(k, "<absent>") != new.get(k, "<absent>")]
    shown = ", ".join(f"{k}: {old.get(k, '<absent>')!r} there, {new.get(k, '<absent>')!r} here" for k in changed[:limit])
    more = f" and {len(changed) - limit} more" if len(changed) > limit else ""
    return shown + more


class ResultStore:
    """One sweep's manifest and unit files under ``root`` (see the module docstring)."""

    def __init__(self, root: Path, manifest: Mapping[str, Any]):
        self.root = Path(root)
        self.manifest = dict(manifest)
        self.units = [Unit(**u) for u in manifest["units"]]

    # -- opening ------------------------------------------------------------------------------------

    @property
    def manifest_path(self) -> Path:
        return self.root / "manifest.json"

    @property
    def experiment(self) -> str:
        return str(self.manifest["experiment"])

    @property
    def config(self) -> dict[str, Any]:
        return dict(self.manifest["config"])

    @property
    def config_sha256(self) -> str:
        return str(self.manifest["config_sha256"])

    @staticmethod
    def read_manifest(root: str | os.PathLike[str]) -> dict[str, Any] | None:
        """The manifest under ``root``, validated; None if there is none. Raises :class:`StoreError`."""
        path = Path(root) / "manifest.json"
        if not path.exists():
            return None
        try:
            document = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise StoreError(f"{path}: not a readable sweep manifest ({exc})") from None
        problem = _manifest_problem(document)
        if problem:
            raise StoreError(f"{path}: {problem}")
        return document

    @classmethod
    def read(cls, root: str | os.PathLike[str]) -> ResultStore:
        """Open an existing store for reading (``report``); :class:`StoreError` if there is none."""
        manifest = cls.read_manifest(root)
        if manifest is None:
            raise StoreError(f"{root}: no sweep here (no manifest.json)")
        return cls(Path(root), manifest)

    @classmethod
    def open(
        cls,
        root: str | os.PathLike[str],
        experiment: str,
        config: Mapping[str, Any],
        units: Sequence[Unit],
        resume: bool,
    ) -> ResultStore:
        """Open the store for a run of ``experiment`` with ``config`` over ``units`` (module docstring rules)."""
        root = Path(root)
        config = json.loads(json.dumps(dict(config)))  # exactly what the manifest will hold
        old = cls.read_manifest(root)
        if old is not None:
            existing = cls(root, old)
            if old["experiment"] != experiment:
                raise StoreError(
                    f"{root} holds a sweep of '{old['experiment']}', not '{experiment}'; choose another --out"
                )
            if resume:
                if old["config"] != config:
                    raise StoreError(
                        f"--resume: {root} holds a sweep with another config ({_differences(old['config'], config)}); "
                        "use the same settings or another --out"
                    )
                existing.remove_partial_writes()
                return existing
            done = sum(existing.is_complete(unit) for unit in existing.units)
            if done < len(existing.units):
                raise StoreError(
                    f"{root} holds an unfinished sweep ({done} of {len(existing.units)} units done); "
                    "pass --resume to finish it, or choose another --out"
                )
            existing.clear()
        manifest = {
            "format": MANIFEST_FORMAT,
            "version": VERSION,
            "experiment": experiment,
            "config": config,
            "config_sha256": config_hash(experiment, config),
            "units": [_unit_fields(u) for u in units],
            **provenance(),
        }
        store = cls(root, manifest)
        store.units_dir.mkdir(parents=True, exist_ok=True)
        write_bytes(store.manifest_path, _json_bytes(manifest))
        return store

    # -- unit files ---------------------------------------------------------------------------------

    @property
    def units_dir(self) -> Path:
        return self.root / "units"

    def path(self, unit: Unit) -> Path:
        return self.units_dir / f"{unit.id}.unit"

    def save(self, unit: Unit, result: Any) -> Path:
        """Write ``unit``'s result atomically (header line with checksums, then the pickle)."""
        payload = pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL)
        header = {
            "format": UNIT_FORMAT,
            "version": VERSION,
            "unit": unit.id,
            "config_sha256": self.config_sha256,
            "payload_bytes": len(payload),
            "payload_sha256": hashlib.sha256(payload).hexdigest(),
        }
        line = json.dumps(header, sort_keys=True, separators=(",", ":")).encode() + b"\n"
        return write_bytes(self.path(unit), line + payload)

    def load(self, unit: Unit) -> Any:
        """``unit``'s result; :class:`CorruptResult` if its file is missing or fails any check."""
        path = self.path(unit)
        try:
            data = path.read_bytes()
        except FileNotFoundError:
            raise CorruptResult(f"{path}: missing") from None
        except OSError as exc:
            raise CorruptResult(f"{path}: unreadable ({exc.strerror})") from None
        line, newline, payload = data.partition(b"\n")
        try:
            header = json.loads(line.decode()) if newline else None
        except (UnicodeDecodeError, json.JSONDecodeError):
            header = None
        if not isinstance(header, dict) or header.get("format") != UNIT_FORMAT:
            raise CorruptResult(f"{path}: no unit-result header")
        if header.get("version") != VERSION:
            raise CorruptResult(f"{path}: format version {header.get('version')!r}, expected {VERSION}")
        if header.get("unit") != unit.id:
            raise CorruptResult(f"{path}: holds unit {header.get('unit')!r}, expected {unit.id!r}")
        if header.get("config_sha256") != self.config_sha256:
            raise CorruptResult(f"{path}: written for another config")
        expected = header.get("payload_bytes")
        if len(payload) != expected:
            raise CorruptResult(f"{path}: truncated or padded ({len(payload)} of {expected} payload bytes)")
        if hashlib.sha256(payload).hexdigest() != header.get("payload_sha256"):
            raise CorruptResult(f"{path}: checksum mismatch")
        try:
            return pickle.loads(payload)
        except Exception as exc:  # noqa: BLE001 - any unpickling failure means the file is unusable
            raise CorruptResult(f"{path}: cannot be unpickled ({type(exc).__name__}: {exc})") from None

    def is_complete(self, unit: Unit) -> bool:
        """Whether ``unit``'s file exists and passes every check."""
        try:
            self.load(unit)
        except CorruptResult:
            return False
        return True

    def load_all(self, units: Iterable[Unit] | None = None) -> dict[Unit, Any]:
        """Every unit's result (for ``report``); :class:`StoreError` naming the first problem."""
        units = list(self.units if units is None else units)
        results, problems = {}, []
        for unit in units:
            try:
                results[unit] = self.load(unit)
            except CorruptResult as exc:
                problems.append(str(exc))
        if problems:
            raise StoreError(
                f"{self.root}: {len(problems)} of {len(units)} unit results unusable (first: {problems[0]}); "
                "finish the sweep with --resume"
            )
        return results

    def clear(self) -> None:
        """Remove every unit file (a finished sweep being replaced by a new run)."""
        if self.units_dir.is_dir():
            for path in self.units_dir.glob("*.unit"):
                path.unlink()

    def remove_partial_writes(self) -> None:
        """Remove temporary files a killed writer left behind (``.<unit id>.*.unit``, never renamed)."""
        if self.units_dir.is_dir():
            for path in self.units_dir.glob(".*.unit"):
                path.unlink(missing_ok=True)


def _unit_fields(unit: Unit) -> dict[str, Any]:
    return {"stage": unit.stage, "seed": unit.seed, "method": unit.method, "n_tasks": unit.n_tasks, "part": unit.part}


def _manifest_problem(document: Any) -> str | None:
    """What is wrong with a parsed manifest, or None."""
    if not isinstance(document, dict):
        return "not a sweep manifest (not a JSON object)"
    if document.get("format") != MANIFEST_FORMAT:
        return f"not a sweep manifest (format {document.get('format')!r})"
    if document.get("version") != VERSION:
        return f"manifest version {document.get('version')!r}, this program reads {VERSION}"
    for key, kind in (("experiment", str), ("config", dict), ("config_sha256", str), ("units", list)):
        if not isinstance(document.get(key), kind):
            return f"manifest field {key!r} missing or not a {kind.__name__}"
    if document["config_sha256"] != config_hash(document["experiment"], document["config"]):
        return "manifest config does not match its checksum (edited by hand?)"
    try:
        [Unit(**u) for u in document["units"]]
    except (TypeError, ValueError) as exc:
        return f"manifest unit list is malformed ({exc})"
    return None
