"""The result codec's encoder: a value to plain JSON with tagged objects, its big arrays set aside.

Split out of :mod:`factoring.sweep.codec`, whose docstring describes the format. :class:`_Encoder`
turns a value into the JSON structure and appends each array that does not sit inline to ``arrays``
(the ``a<i>.npy`` members); :meth:`~factoring.sweep.codec.ResultCodec.encode` writes the archive. A
value the codec cannot store raises ``TypeError`` naming where in the result it is.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from factoring.sweep.codec_format import _TREE_CLASS, INLINE_LIMIT, _non_finite_name


def _is_decision_tree(kind: type) -> bool:
    from sklearn.tree import DecisionTreeClassifier

    return kind is DecisionTreeClassifier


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
