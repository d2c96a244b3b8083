"""A result codec that cannot run code: JSON for the structure, ``.npy`` members of a zip for the arrays.

A unit's result is whatever the experiment's unit function returns: dataclasses holding numpy arrays,
dicts keyed by strings, ints or tuples, lists, tuples, sets, fitted scikit-learn decision trees. Pickle
stores all of that but runs whatever a file tells it to, so a result store rewritten by someone else
(checksums are easy to recompute) would execute their code on ``report`` or ``--resume``. This codec
stores the same values as data only:

- the payload is a zip archive (stored, not compressed) holding ``structure.json`` and one ``a<i>.npy``
  per array, each read back with ``allow_pickle=False``;
- ``structure.json`` is plain JSON in which tagged objects (``{"$tuple": [...]}``, ``{"$dict": [[k, v],
  ...]}``, ``{"$set": ...}``, ``{"$scalar": [dtype, value]}``, ``{"$array": ...}``, ``{"$dataclass":
  ...}``, ``{"$tree": ...}``) say what to rebuild, so tuples, sets, frozensets, non-string dict keys,
  numpy scalars and non-finite floats round-trip exactly (types, values and dict order);
- small finite numeric arrays sit inline in the JSON (exact: floats are written with ``repr``), the
  rest go to ``.npy`` members;
- dataclasses are rebuilt only if their ``"module:QualName"`` is in :attr:`ResultCodec.types`, the
  allow-list the caller passes in: no other class is ever imported or constructed, and the instance is
  filled field by field (no ``__init__`` or ``__post_init__`` runs, as with pickle);
- a ``DecisionTreeClassifier`` is stored as its parameters and its tree's node arrays (what
  ``Tree.__getstate__`` holds) and rebuilt from them after checking that every node index is in range,
  so a crafted tree cannot make scikit-learn's C code read outside its arrays.

Decoding an arbitrary payload either returns plain data or raises :class:`CodecError`; it allocates no
more than the payload's size (members must be stored uncompressed, and each is read at most once: the
encoder writes one member per array, so a payload naming a member twice is refused rather than let it
expand many times over). A dataclass's fields are checked against their annotations (numpy arrays,
numbers, strings, lists, dicts, tuples of the declared kinds), so a forged unit is one :class:`CodecError`
rather than a traceback wherever the value is later used.
"""

from __future__ import annotations

import io
import json
import zipfile
from dataclasses import dataclass
from typing import Any

import numpy as np

# The encoder, the decoder and the format's constants were split out of this module; INLINE_LIMIT and
# _allowed_class are imported only so that they stay importable from here.
from factoring.sweep.codec_decoder import _allowed_class, _Decoder  # noqa: F401
from factoring.sweep.codec_encoder import _Encoder
from factoring.sweep.codec_format import FORMAT, INLINE_LIMIT, VERSION, CodecError  # noqa: F401

__all__ = ["CodecError", "ResultCodec"]

_STRUCTURE = "structure.json"
_ZIP_TIME = (1980, 1, 1, 0, 0, 0)  # fixed, so equal results give equal bytes


@dataclass(frozen=True)
class ResultCodec:
    """Encode results to bytes and back; ``types`` lists the dataclasses (``"module:QualName"``) allowed."""

    types: tuple[str, ...] = ()

    # -- encoding ---------------------------------------------------------------------------------------

    def encode(self, value: Any) -> bytes:
        """``value`` as payload bytes; ``TypeError`` naming the first part of it the codec cannot store."""
        arrays: list[np.ndarray] = []
        structure = {
            "format": FORMAT,
            "version": VERSION,
            "value": _Encoder(self.types, arrays).encode(value, "result"),
        }
        text = json.dumps(structure, separators=(",", ":"), allow_nan=False).encode()
        buffer = io.BytesIO()
        with zipfile.ZipFile(buffer, "w", zipfile.ZIP_STORED) as archive:
            archive.writestr(zipfile.ZipInfo(_STRUCTURE, _ZIP_TIME), text)
            for i, array in enumerate(arrays):
                with archive.open(zipfile.ZipInfo(f"a{i}.npy", _ZIP_TIME), "w", force_zip64=True) as member:
                    np.lib.format.write_array(member, array, allow_pickle=False)
        return buffer.getvalue()

    # -- decoding ---------------------------------------------------------------------------------------

    def decode(self, data: bytes) -> Any:
        """The value ``data`` encodes; :class:`CodecError` if it is not a well-formed payload."""
        try:
            return self._decode(data)
        except CodecError:
            raise
        except RecursionError:
            raise CodecError("nested too deeply") from None
        except Exception as exc:  # noqa: BLE001 - whatever a crafted payload triggers, it is unusable
            raise CodecError(f"{type(exc).__name__}: {exc}") from None

    def _decode(self, data: bytes) -> Any:
        if not data.startswith(b"PK\x03\x04"):
            raise CodecError("not a result archive (no zip signature)")
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            members = {info.filename: info for info in archive.infolist()}
            for info in members.values():
                if info.compress_type != zipfile.ZIP_STORED or info.file_size > len(data):
                    raise CodecError(f"member {info.filename!r} is compressed or larger than the payload")
            if _STRUCTURE not in members:
                raise CodecError(f"no {_STRUCTURE}")
            structure = json.loads(archive.read(_STRUCTURE), parse_constant=_refuse_constant)
            if not isinstance(structure, dict) or structure.get("format") != FORMAT:
                raise CodecError("not an encoded result")
            if structure.get("version") != VERSION:
                raise CodecError(
                    f"result encoding version {structure.get('version')!r}, this program reads {VERSION}"
                )

            read: set[str] = set()

            def array(name: Any) -> np.ndarray:
                if not isinstance(name, str) or name + ".npy" not in members:
                    raise CodecError(f"array reference {shown(name)} names no member")
                if name in read:  # the encoder writes one member per array: a second reference is forged
                    raise CodecError(f"array member {shown(name)} is referenced more than once")
                read.add(name)
                with archive.open(name + ".npy") as member:
                    return np.lib.format.read_array(member, allow_pickle=False)

            return _Decoder(self.types, array).decode(structure.get("value"))


def shown(value: Any, limit: int = 60) -> str:
    """``repr(value)``, cut to ``limit`` characters (a forged file's strings can be long)."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


def _refuse_constant(name: str) -> Any:
    raise CodecError(f"JSON constant {name} (non-finite floats are tagged)")
