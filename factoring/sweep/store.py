"""The result store: a manifest plus one checksummed file per finished unit, in a sweep's ``--out``.

Layout::

    OUT/manifest.json          experiment, full config and its hash, the unit list, provenance
    OUT/units/<unit id>.unit   one JSON header line, then the encoded result

A unit file's header records the format version, the unit, the config hash, and the size and SHA-256 of
the payload that follows, so a file that was truncated, altered or written for another config is
detected (:class:`CorruptResult`) from its header and bytes alone: deciding whether a unit is finished
(a plain rerun, ``--resume``) never decodes it. The payload is written by
:class:`factoring.sweep.codec.ResultCodec`: JSON and ``.npy`` arrays, never pickle, so opening a store
runs no code from it whoever wrote it; the store is opened with the codec of the program that wrote it,
which lists the only dataclasses a result may be rebuilt as. Files are written atomically
(:func:`factoring.sweep.atomic.write_bytes`), so a crash leaves either the whole file or none. Files in
the store are read without following symbolic links, and never past their own size.

The rules for opening a store (:meth:`ResultStore.open`) keep finished work from being lost or mixed:

- no manifest: a new sweep starts;
- ``resume``: the manifest must describe the same experiment and config, or :class:`StoreError` names
  what differs; finished units are kept and the rest run;
- no ``resume``: a store of another experiment is refused (its outputs would be overwritten); a finished
  store of this experiment and config is run again, each unit's file replaced atomically as it is
  recomputed (never cleared first, so a rerun that fails part-way loses nothing); a finished store with
  other settings is refused (its results are kept; choose another ``--out``); an unfinished one is
  refused, pointing at ``--resume``, so hours of work are not discarded by a forgotten flag.

One run at a time: :func:`factoring.sweep.lock.lock_store` takes a POSIX lock on ``OUT/.lock`` for the
life of a run, so a second run on the same folder is refused instead of clearing or mixing the first
one's units.

Stores of format 1 held pickles; they are refused with one line (rerun without ``--resume`` to replace
them), never unpickled. The checksums guard against damage, not against someone who rewrites a file:
such a file can make ``report`` print wrong numbers, but it cannot run code.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from factoring.sweep.atomic import write_bytes
from factoring.sweep.codec import CodecError, ResultCodec
from factoring.sweep.errors import CorruptResult, StoreError
from factoring.sweep.lock import lock_store
from factoring.sweep.provenance import provenance
from factoring.sweep.store_files import (  # noqa: F401 - the store's formats and file helpers, re-exported
    _READ,
    HEADER_LIMIT,
    MANIFEST_FORMAT,
    MANIFEST_LIMIT,
    MAX_STORE_BYTES,
    OLD_VERSIONS,
    UNIT_FORMAT,
    VERSION,
    Config,
    PathLike,
    _differences,
    _finite_config,
    _json_bytes,
    _manifest_problem,
    _open_regular,
    _refuse_constant,
    _root,
    _unit_fields,
    config_hash,
)
from factoring.sweep.units import Unit

__all__ = ["CorruptResult", "ResultStore", "StoreError", "config_hash", "lock_store"]

Codec = ResultCodec | None


class ResultStore:
    """One sweep's manifest and unit files under ``root`` (see the module docstring)."""

    def __init__(self, root: Path, manifest: Mapping[str, Any], codec: ResultCodec | None = None):
        self.root = Path(root)
        self.manifest = dict(manifest)
        self.units = [Unit(**u) for u in manifest["units"]]
        self.codec = codec or ResultCodec()
        if self.units_dir.is_symlink():
            raise StoreError(f"{self.units_dir} is a symbolic link; a store's units must be its own folder")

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
    def read_manifest(root: str | os.PathLike[str], *, old_ok: bool = False) -> dict[str, Any] | None:
        """The manifest under ``root``, validated; None if there is none. Raises :class:`StoreError`.

        A manifest of an old format (:data:`OLD_VERSIONS`) is refused unless ``old_ok`` (a run that will
        replace it), in which case it is returned as it is.
        """
        path = _root(root) / "manifest.json"
        if not os.path.lexists(path):
            return None
        try:
            with _open_regular(path) as handle:
                data = handle.read(MANIFEST_LIMIT + 1)
            if len(data) > MANIFEST_LIMIT:
                raise ValueError(f"larger than {MANIFEST_LIMIT // 2**20} MB")
            document = json.loads(data.decode("utf-8"), parse_constant=_refuse_constant)
        except OSError as exc:
            raise StoreError(f"{path}: not a readable sweep manifest ({exc.strerror or exc})") from None
        except RecursionError:
            raise StoreError(f"{path}: not a readable sweep manifest (nested too deeply)") from None
        except ValueError as exc:  # UnicodeDecodeError, JSONDecodeError, size, constants
            raise StoreError(f"{path}: not a readable sweep manifest ({exc})") from None
        problem = _manifest_problem(document, old_ok)
        if problem:
            raise StoreError(f"{path}: {problem}")
        return document

    @classmethod
    def read(cls, root: str | os.PathLike[str], codec: ResultCodec | None = None) -> ResultStore:
        """Open an existing store for reading (``report``); :class:`StoreError` if there is none."""
        manifest = cls.read_manifest(root)
        if manifest is None:
            raise StoreError(f"{root}: no sweep here (no manifest.json)")
        return cls(Path(root), manifest, codec)

    @classmethod
    def open(
        cls,
        root: str | os.PathLike[str],
        experiment: str,
        config: Mapping[str, Any],
        units: Sequence[Unit],
        resume: bool,
        codec: ResultCodec | None = None,
        layouts: Mapping[str, Any] | None = None,
    ) -> ResultStore:
        """Open the store for a run of ``experiment`` with ``config`` over ``units`` (module docstring rules).

        ``layouts`` (which layouts are trained on, held out for validation and evaluated on) is recorded in
        the manifest for the reader; it is decided by the config, so it takes no part in its checks.
        """
        config = _finite_config(config)  # exactly what the manifest will hold
        existing = cls._existing(root, experiment, config, resume, codec)
        root = Path(root)
        if existing is not None:
            if resume:
                existing.remove_partial_writes()
                return existing
            if existing.manifest["version"] != VERSION:
                existing.clear()  # of an old format this program cannot read: nothing it could keep
            # A finished sweep of the same config is not cleared: every unit is recomputed and replaces
            # its file atomically, so a rerun that fails part-way leaves every finished result in place.
        manifest = {
            "format": MANIFEST_FORMAT,
            "version": VERSION,
            "experiment": experiment,
            "config": config,
            "config_sha256": config_hash(experiment, config),
            "units": [_unit_fields(u) for u in units],
            **({"layouts": json.loads(json.dumps(dict(layouts)))} if layouts is not None else {}),
            **provenance(),
        }
        store = cls(root, manifest, codec)
        store.units_dir.mkdir(parents=True, exist_ok=True)
        write_bytes(store.manifest_path, _json_bytes(manifest))
        return store

    @classmethod
    def check_open(
        cls, root: PathLike, experiment: str, config: Config, resume: bool, codec: Codec = None
    ) -> None:
        """Raise the :class:`StoreError` that :meth:`open` would, touching nothing: a run checks this
        before it creates ``--out`` or takes its lock, so a refused run leaves the folder as it was."""
        cls._existing(root, experiment, _finite_config(config), resume, codec)

    @classmethod
    def _existing(
        cls, root: PathLike, experiment: str, config: Config, resume: bool, codec: Codec
    ) -> ResultStore | None:
        """The store under ``root`` that a run may reuse or replace, None if there is none; refusals
        (module docstring) raise :class:`StoreError`. Reads only."""
        old = cls.read_manifest(root, old_ok=not resume)
        if old is None:
            return None
        root = Path(root)
        existing = cls(root, old, codec)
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
            return existing
        if old["version"] == VERSION:
            done = sum(existing.is_complete(unit) for unit in existing.units)
            if done < len(existing.units):
                raise StoreError(
                    f"{root} holds an unfinished sweep ({done} of {len(existing.units)} units done); "
                    "pass --resume to finish it, or choose another --out"
                )
            if old["config"] != config:
                raise StoreError(
                    f"{root} holds a finished sweep with other settings ({_differences(old['config'], config)}); "
                    "its results are kept: choose another --out, or remove the folder to replace them"
                )
        return existing

    # -- unit files ---------------------------------------------------------------------------------

    @property
    def units_dir(self) -> Path:
        return self.root / "units"

    def path(self, unit: Unit) -> Path:
        return self.units_dir / f"{unit.id}.unit"

    def save(self, unit: Unit, result: Any) -> Path:
        """Write ``unit``'s result atomically (header line with checksums, then the encoded result)."""
        payload = self.codec.encode(result)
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

    def _verified(self, unit: Unit, keep: bool) -> bytes:
        """``unit``'s payload after every header and checksum check (empty unless ``keep``)."""
        path = self.path(unit)
        try:
            with _open_regular(path) as handle:
                size = os.fstat(handle.fileno()).st_size
                line = handle.readline(HEADER_LIMIT)
                header = self._header(path, unit, line, size)
                if keep and header["payload_bytes"] > MAX_STORE_BYTES:
                    raise CorruptResult(
                        f"{path}: a payload of {header['payload_bytes']:,} bytes, more than any unit holds"
                    )
                digest, kept = hashlib.sha256(), []
                while chunk := handle.read(2**20):
                    digest.update(chunk)
                    if keep:
                        kept.append(chunk)
        except FileNotFoundError:
            raise CorruptResult(f"{path}: missing") from None
        except OSError as exc:
            raise CorruptResult(f"{path}: unreadable ({exc.strerror or exc})") from None
        if digest.hexdigest() != header.get("payload_sha256"):
            raise CorruptResult(f"{path}: checksum mismatch")
        return b"".join(kept)

    def _header(self, path: Path, unit: Unit, line: bytes, size: int) -> dict[str, Any]:
        try:
            header = (
                json.loads(line.decode(), parse_constant=_refuse_constant) if line.endswith(b"\n") else None
            )
        except (ValueError, RecursionError):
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
        if type(expected) is not int or size - len(line) != expected:
            raise CorruptResult(
                f"{path}: truncated or padded ({size - len(line)} of {expected} payload bytes)"
            )
        return header

    def load(self, unit: Unit) -> Any:
        """``unit``'s result; :class:`CorruptResult` if its file is missing or fails any check."""
        payload = self._verified(unit, keep=True)
        try:
            return self.codec.decode(payload)
        except CodecError as exc:
            raise CorruptResult(f"{self.path(unit)}: cannot be decoded ({exc})") from None

    def is_complete(self, unit: Unit) -> bool:
        """Whether ``unit``'s file exists and passes every header and checksum check (nothing is decoded)."""
        try:
            self._verified(unit, keep=False)
        except CorruptResult:
            return False
        return True

    def load_all(self, units: Iterable[Unit] | None = None) -> dict[Unit, Any]:
        """Every unit's result (for ``report``); :class:`StoreError` naming the first problem."""
        units = list(self.units if units is None else units)
        results, problems, total = {}, [], 0
        for unit in units:
            try:
                payload = self._verified(unit, keep=True)
                total += len(payload)
                if total > MAX_STORE_BYTES:
                    raise StoreError(
                        f"{self.root}: its unit results add up to more than {MAX_STORE_BYTES // 2**30} GB, "
                        "more than any sweep of this program writes; not read"
                    )
                results[unit] = self.codec.decode(payload)
            except CodecError as exc:
                problems.append(f"{self.path(unit)}: cannot be decoded ({exc})")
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
