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

import dataclasses
import importlib
import io
import json
import math
import types
import typing
import zipfile
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["CodecError", "ResultCodec"]

FORMAT = "factored-skills/result"
VERSION = 1
INLINE_LIMIT = 32
"""Arrays of at most this many finite numbers are written inline in the JSON structure."""

_STRUCTURE = "structure.json"
_ZIP_TIME = (1980, 1, 1, 0, 0, 0)  # fixed, so equal results give equal bytes
_TREE_CLASS = "sklearn.tree:DecisionTreeClassifier"
_NON_FINITE = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}


class CodecError(ValueError):
    """A payload that is not a well-formed encoded result (damaged, crafted or of another format)."""


def _non_finite_name(value: float) -> str:
    return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")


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


def _is_decision_tree(kind: type) -> bool:
    from sklearn.tree import DecisionTreeClassifier

    return kind is DecisionTreeClassifier


# -- encoder ------------------------------------------------------------------------------------------------


@dataclass
class _Encoder:
    types: tuple[str, ...]
    arrays: list[np.ndarray]

    def encode(self, value: Any, where: str) -> Any:
        kind = type(value)
        if value is None or kind in (bool, int, str):
            return value
        if kind is float:
            return value if math.isfinite(value) else {"$float": _non_finite_name(value)}
        if kind is list:
            return [self.encode(v, f"{where}[{i}]") for i, v in enumerate(value)]
        if kind is tuple:
            return {"$tuple": [self.encode(v, f"{where}[{i}]") for i, v in enumerate(value)]}
        if kind in (set, frozenset):
            items = [self.encode(v, f"{where} item") for v in value]
            items.sort(key=lambda item: json.dumps(item, sort_keys=True))
            return {"$set" if kind is set else "$frozenset": items}
        if kind is dict:
            return self._dict(value, where)
        if isinstance(value, np.ndarray) and kind is np.ndarray:
            return self._array(value, where)
        if isinstance(value, np.generic):
            return self._scalar(value, where)
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            return self._dataclass(value, where)
        if kind.__module__.startswith("sklearn.") and _is_decision_tree(kind):
            return self._tree(value, where)
        raise TypeError(f"a unit result cannot hold {kind.__module__}.{kind.__qualname__} (at {where})")

    def _dict(self, value: dict, where: str) -> Any:
        if all(type(k) is str and not k.startswith("$") for k in value):
            return {k: self.encode(v, f"{where}[{k!r}]") for k, v in value.items()}
        return {
            "$dict": [
                [self.encode(k, f"{where} key"), self.encode(v, f"{where}[{k!r}]")] for k, v in value.items()
            ]
        }

    def _array(self, value: np.ndarray, where: str) -> Any:
        if value.dtype.kind in "OV":
            raise TypeError(f"a unit result cannot hold an array of dtype {value.dtype} (at {where})")
        inline = (
            value.dtype.kind in "biuf"
            and value.dtype.itemsize <= 8
            and value.size <= INLINE_LIMIT
            and (value.flags.c_contiguous or not value.flags.f_contiguous)  # Fortran order needs .npy
            and (value.dtype.kind != "f" or bool(np.isfinite(value).all()))
        )
        if inline:
            return {"$array": [value.dtype.str, list(value.shape), value.ravel().tolist()]}
        self.arrays.append(value)
        return {"$array": f"a{len(self.arrays) - 1}"}

    def _scalar(self, value: np.generic, where: str) -> Any:
        dtype = value.dtype
        if dtype.kind in "biu" or (dtype.kind == "f" and dtype.itemsize <= 8):
            item = value.item()
            if dtype.kind == "f" and not math.isfinite(item):
                item = _non_finite_name(item)
            return {"$scalar": [dtype.str, item]}
        if dtype.kind in "OV":
            raise TypeError(f"a unit result cannot hold a numpy {dtype} scalar (at {where})")
        self.arrays.append(np.asarray(value))
        return {"$scalar": f"a{len(self.arrays) - 1}"}

    def _dataclass(self, value: Any, where: str) -> Any:
        kind = type(value)
        name = f"{kind.__module__}:{kind.__qualname__}"
        if name not in self.types:
            raise TypeError(
                f"dataclass {name} is not among the result types the store may rebuild (at {where})"
            )
        names = [f.name for f in dataclasses.fields(value)]
        extra = set(getattr(value, "__dict__", {})) - set(names)
        if extra:
            raise TypeError(f"{name} holds attributes that are not fields: {sorted(extra)} (at {where})")
        fields = {n: self.encode(getattr(value, n), f"{where}.{n}") for n in names}
        return {"$dataclass": name, "fields": fields}

    def _tree(self, value: Any, where: str) -> Any:
        state = dict(vars(value))
        tree = state.pop("tree_", None)
        if tree is None:
            raise TypeError(f"an unfitted decision tree cannot be stored (at {where})")
        _, (n_features, n_classes, n_outputs), tree_state = tree.__reduce__()
        nodes = tree_state["nodes"]
        return {
            "$tree": _TREE_CLASS,
            "attributes": self.encode(state, f"{where} attributes"),
            "n_features": int(n_features),
            "n_classes": self.encode(np.asarray(n_classes), f"{where}.n_classes"),
            "n_outputs": int(n_outputs),
            "max_depth": int(tree_state["max_depth"]),
            "node_count": int(tree_state["node_count"]),
            "nodes": {
                name: self.encode(np.ascontiguousarray(nodes[name]), f"{where}.nodes")
                for name in nodes.dtype.names
            },
            "values": self.encode(tree_state["values"], f"{where}.values"),
        }


# -- decoder ------------------------------------------------------------------------------------------------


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
                raise CodecError(f"{name}.{field_name}: holds {type(decoded).__name__}, not {_hint_name(hint)}")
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


_HINTS: dict[type, dict[str, Any]] = {}


def _field_hints(cls: type) -> dict[str, Any]:
    """``cls``'s field annotations, resolved (``{}`` if they cannot be: then nothing is checked)."""
    if cls not in _HINTS:
        try:
            _HINTS[cls] = typing.get_type_hints(cls)
        except Exception:  # noqa: BLE001 - an annotation naming what the module does not import
            _HINTS[cls] = {}
    return _HINTS[cls]


def _hint_name(hint: Any) -> str:
    return getattr(hint, "__name__", None) or str(hint).replace("typing.", "")


def _conforms(value: Any, hint: Any) -> bool:
    """Whether ``value`` is of the annotated type ``hint`` (containers checked element by element; hints
    the check does not know, such as a model class, accept anything)."""
    if hint is Any or isinstance(hint, typing.TypeVar):
        return True
    origin, parameters = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        return any(_conforms(value, p) for p in parameters)
    if hint is type(None):
        return value is None
    if hint is float:
        return type(value) in (float, int) or isinstance(value, np.floating)
    if hint is int:
        return (type(value) is int) or isinstance(value, np.integer)
    if hint in (str, bool):
        return type(value) is hint or (hint is bool and isinstance(value, np.bool_))
    if hint is np.ndarray:
        return isinstance(value, np.ndarray)
    if origin in (list, set, frozenset):
        return isinstance(value, origin) and (not parameters or all(_conforms(v, parameters[0]) for v in value))
    if origin is dict:
        key, item = parameters if len(parameters) == 2 else (Any, Any)
        return isinstance(value, dict) and all(_conforms(k, key) and _conforms(v, item) for k, v in value.items())
    if origin is tuple:
        if not isinstance(value, tuple):
            return False
        if len(parameters) == 2 and parameters[1] is Ellipsis:
            return all(_conforms(v, parameters[0]) for v in value)
        return not parameters or (len(value) == len(parameters) and all(map(_conforms, value, parameters)))
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        return isinstance(value, hint)
    if origin is typing.Literal:
        return value in parameters
    if isinstance(hint, type):  # a bare list / tuple / dict, or a class such as a decision tree
        return isinstance(value, hint)
    return True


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
    module_name, _, qualname = name.partition(":")
    target: Any = importlib.import_module(module_name)
    for part in qualname.split("."):
        target = getattr(target, part)
    if not (isinstance(target, type) and dataclasses.is_dataclass(target)):
        raise CodecError(f"{name} is not a dataclass")
    return target


def _rebuild_tree(document: dict[str, Any]) -> Any:
    """A fitted ``DecisionTreeClassifier`` from its encoded parameters and node arrays, checked first."""
    from sklearn.tree import DecisionTreeClassifier
    from sklearn.tree._tree import NODE_DTYPE, TREE_LEAF, Tree

    expected = {
        "$tree",
        "attributes",
        "n_features",
        "n_classes",
        "n_outputs",
        "max_depth",
        "node_count",
        "nodes",
        "values",
    }
    if set(document) != expected:
        raise CodecError(f"$tree fields {sorted(document)}")
    attributes, nodes_doc = document["attributes"], document["nodes"]
    allowed = set(DecisionTreeClassifier().get_params()) | {
        "n_features_in_",
        "feature_names_in_",
        "n_outputs_",
        "classes_",
        "n_classes_",
        "max_features_",
    }
    if type(attributes) is not dict or not set(attributes) <= allowed:
        raise CodecError(
            f"tree attributes {sorted(attributes) if type(attributes) is dict else attributes!r}"
        )
    n_features, n_outputs, count = document["n_features"], document["n_outputs"], document["node_count"]
    n_classes, values = document["n_classes"], document["values"]
    if not all(type(n) is int and n >= 0 for n in (n_features, n_outputs, count, document["max_depth"])):
        raise CodecError("tree sizes must be non-negative integers")
    if type(nodes_doc) is not dict or set(nodes_doc) != set(NODE_DTYPE.names):
        raise CodecError("tree nodes must hold every node field")
    if (
        not isinstance(n_classes, np.ndarray)
        or n_classes.shape != (n_outputs,)
        or n_classes.dtype.kind not in "iu"
    ):
        raise CodecError("tree n_classes must be one integer per output")
    if (
        not isinstance(values, np.ndarray)
        or values.dtype != np.float64
        or values.ndim != 3
        or values.shape[:2] != (count, n_outputs)
    ):
        raise CodecError("tree values must be (nodes, outputs, classes)")
    if n_outputs and not (n_classes.min() >= 1 and n_classes.max() == values.shape[2]):
        raise CodecError("tree n_classes does not match its values")
    nodes = np.zeros(count, dtype=NODE_DTYPE)
    for field_name in NODE_DTYPE.names:
        column = nodes_doc[field_name]
        if (
            not isinstance(column, np.ndarray)
            or column.shape != (count,)
            or column.dtype != NODE_DTYPE[field_name]
        ):
            raise CodecError(f"tree node field {field_name!r} has the wrong type or length")
        nodes[field_name] = column
    index = np.arange(count)
    left, right, feature = nodes["left_child"], nodes["right_child"], nodes["feature"]
    leaf = left == TREE_LEAF
    if not np.array_equal(leaf, right == TREE_LEAF):
        raise CodecError("tree node with one child")
    inner = ~leaf
    if np.any(
        (left[inner] <= index[inner])
        | (left[inner] >= count)
        | (right[inner] <= index[inner])
        | (right[inner] >= count)
    ):
        raise CodecError("tree child index out of range")
    if np.any((feature[inner] < 0) | (feature[inner] >= n_features)):
        raise CodecError("tree split feature out of range")
    tree = Tree(n_features, n_classes.astype(np.intp), n_outputs)
    tree.__setstate__(
        {"max_depth": document["max_depth"], "node_count": count, "nodes": nodes, "values": values}
    )
    estimator = object.__new__(DecisionTreeClassifier)
    estimator.__dict__.update(attributes)
    estimator.tree_ = tree
    return estimator
