"""Checking a decoded dataclass's fields against their annotations.

A forged unit whose fields hold the wrong kinds of value (a string where an array is declared, a dict
where a list is) is refused while decoding, as one :class:`~factoring.sweep.codec_format.CodecError`,
rather than failing with a traceback wherever the value is later used.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from typing import Any

import numpy as np

__all__ = ["_conforms", "_field_hints", "_hint_name"]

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
        return isinstance(value, origin) and (
            not parameters or all(_conforms(v, parameters[0]) for v in value)
        )
    if origin is dict:
        key, item = parameters if len(parameters) == 2 else (Any, Any)
        return isinstance(value, dict) and all(
            _conforms(k, key) and _conforms(v, item) for k, v in value.items()
        )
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
