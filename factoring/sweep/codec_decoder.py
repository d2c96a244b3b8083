"""The result codec's decoder: plain JSON with tagged objects back to the value, every tag checked.

Split out of :mod:`factoring.sweep.codec`, whose docstring describes the format and what decoding
guarantees. :class:`_Decoder` rebuilds a value from the JSON structure, reading ``.npy`` members
through the ``array`` callable it is given; anything malformed raises :class:`CodecError`. Dataclasses
are rebuilt only from the allow-list (:func:`_allowed_class`), decision trees by
:mod:`factoring.sweep.codec_trees`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from factoring.loading import load
from factoring.sweep.codec_format import _NON_FINITE, _TREE_CLASS, INLINE_LIMIT, CodecError
from factoring.sweep.codec_hints import _conforms, _field_hints, _hint_name
from factoring.sweep.codec_trees import _rebuild_tree


@dataclass
class _Decoder:
    types: tuple[str, ...]
    array: Any  # name -> np.ndarray, reading the archive's member

    def decode(self, value: Any) -> Any:
        if value is None or type(value) in (bool, int, float, str):
            return value
        if type(value) is list:
            return [self.decode(v) for v in value]
        if type(value) is not dict:
            raise CodecError(f"unexpected JSON value {type(value).__name__}")
        tags = [k for k in value if k.startswith("$")]
        if not tags:
            return {k: self.decode(v) for k, v in value.items()}
        tag = tags[0]
        handler = _TAGS.get(tag)
        if handler is None or len(tags) != 1 or (len(value) != 1 and tag not in ("$dataclass", "$tree")):
            raise CodecError(f"unknown or malformed tag {tag!r}")
        return handler(self, value[tag], value)

    def _list_of(self, body: Any, tag: str) -> list:
        if type(body) is not list:
            raise CodecError(f"{tag} must hold a list")
        return [self.decode(v) for v in body]

    def _float(self, body: Any, _: dict) -> float:
        if body not in _NON_FINITE:
            raise CodecError(f"$float {body!r} is not nan, inf or -inf")
        return _NON_FINITE[body]

    def _tuple(self, body: Any, _: dict) -> tuple:
        return tuple(self._list_of(body, "$tuple"))

    def _set(self, body: Any, _: dict) -> set:
        return set(self._list_of(body, "$set"))

    def _frozenset(self, body: Any, _: dict) -> frozenset:
        return frozenset(self._list_of(body, "$frozenset"))

    def _dict(self, body: Any, _: dict) -> dict:
        pairs = self._list_of(body, "$dict")
        if not all(type(p) is list and len(p) == 2 for p in pairs):
            raise CodecError("$dict must hold [key, value] pairs")
        return {k: v for k, v in pairs}

    def _array(self, body: Any, _: dict) -> np.ndarray:
        if type(body) is str:
            array = self.array(body)
            if array.dtype.kind in "OV":
                raise CodecError(f"array of dtype {array.dtype}")
            return array
        if type(body) is not list or len(body) != 3:
            raise CodecError("inline $array must be [dtype, shape, values]")
        dtype, shape, values = _numeric_dtype(body[0]), body[1], body[2]
        if type(shape) is not list or not all(type(n) is int and n >= 0 for n in shape):
            raise CodecError(f"inline array shape {shape!r}")
        if type(values) is not list or len(values) > INLINE_LIMIT or math.prod(shape) != len(values):
            raise CodecError("inline array values do not match its shape")
        if not all(type(v) in (bool, int, float) for v in values):
            raise CodecError("inline array values must be numbers")
        return np.array(values, dtype=dtype).reshape(shape)

    def _scalar(self, body: Any, _: dict) -> np.generic:
        if type(body) is str:
            array = self.array(body)
            if array.shape != () or array.dtype.kind in "OV":
                raise CodecError("$scalar member must be a 0-d array")
            return array[()]
        if type(body) is not list or len(body) != 2:
            raise CodecError("$scalar must be [dtype, value]")
        dtype, item = _numeric_dtype(body[0]), body[1]
        if dtype.kind == "f" and item in _NON_FINITE:
            item = _NON_FINITE[item]
        if type(item) not in (bool, int, float):
            raise CodecError(f"$scalar value {item!r}")
        return dtype.type(item)

    def _dataclass(self, name: Any, value: dict) -> Any:
        fields = value.get("fields")
        if set(value) != {"$dataclass", "fields"} or type(fields) is not dict:
            raise CodecError("$dataclass must hold a name and fields")
        cls = _allowed_class(name, self.types)
        expected = [f.name for f in dataclasses.fields(cls)]
        if sorted(fields) != sorted(expected):
            raise CodecError(f"{name}: fields {sorted(fields)}, expected {sorted(expected)}")
        instance = object.__new__(cls)
        hints = _field_hints(cls)
        for field_name in expected:
            decoded = self.decode(fields[field_name])
            hint = hints.get(field_name, Any)
            if not _conforms(decoded, hint):
                raise CodecError(
                    f"{name}.{field_name}: holds {type(decoded).__name__}, not {_hint_name(hint)}"
                )
            object.__setattr__(instance, field_name, decoded)
        return instance

    def _tree(self, name: Any, value: dict) -> Any:
        if name != _TREE_CLASS:
            raise CodecError(f"$tree of class {name!r}")
        return _rebuild_tree({k: (v if k == "$tree" else self.decode(v)) for k, v in value.items()})


_TAGS = {
    "$float": _Decoder._float,
    "$tuple": _Decoder._tuple,
    "$set": _Decoder._set,
    "$frozenset": _Decoder._frozenset,
    "$dict": _Decoder._dict,
    "$array": _Decoder._array,
    "$scalar": _Decoder._scalar,
    "$dataclass": _Decoder._dataclass,
    "$tree": _Decoder._tree,
}


def _numeric_dtype(text: Any) -> np.dtype:
    """The numpy dtype an inline array or scalar names: booleans, integers or floats of at most 8 bytes."""
    if type(text) is not str or len(text) > 8:
        raise CodecError(f"dtype {text!r}")
    dtype = np.dtype(text)
    if dtype.kind not in "biuf" or dtype.itemsize > 8 or dtype.str != text:
        raise CodecError(f"dtype {text!r} is not a plain number type")
    return dtype


def _allowed_class(name: Any, types: Iterable[str]) -> type:
    """The dataclass ``"module:QualName"`` names, imported only if it is on the allow-list."""
    if type(name) is not str or name not in types:
        raise CodecError(f"result type {name!r} is not among the types this program rebuilds")
    target = load(name)
    if not (isinstance(target, type) and dataclasses.is_dataclass(target)):
        raise CodecError(f"{name} is not a dataclass")
    return target
