"""JSON handed in by a user (layout files, settings files): bounded in size and depth, strict in syntax.

``json.loads`` on a file as given reads all of it (``/dev/zero`` never ends), recurses once per
nesting level (``"[" * 100000`` is a ``RecursionError``), lets a repeated key silently replace the
first, and accepts ``NaN`` and ``Infinity``, which are not JSON. Every reader of user JSON in the
project goes through :func:`read_capped` and :func:`parse` instead:

- :func:`read_capped` reads at most ``limit`` bytes (default :data:`MAX_BYTES`) and refuses a longer
  file; a named pipe or ``/dev/stdin`` works, as long as it ends within the limit;
- :func:`parse` refuses duplicate keys, non-finite numbers (``NaN``, ``1e999``) and nesting deeper than
  :data:`MAX_DEPTH`, each as one :class:`JSONInputError` line. Syntax errors stay
  ``json.JSONDecodeError`` (line and column), so each reader words them as before.
"""

from __future__ import annotations

import json
import os
from typing import Any

__all__ = ["MAX_BYTES", "MAX_DEPTH", "JSONInputError", "parse", "read_capped"]

MAX_BYTES = 4 * 2**20
"""Largest JSON input file read (a stored layout is about 3 KB, a settings file a few hundred bytes)."""
MAX_DEPTH = 64
"""Deepest nesting of arrays and objects accepted (layouts and settings use at most 4 levels)."""


class JSONInputError(ValueError):
    """JSON input that is too large, too deep, has a repeated key or a non-standard number."""


def read_capped(path: str | os.PathLike[str], limit: int = MAX_BYTES) -> str:
    """The UTF-8 text of ``path``, read without blocking on open and never past ``limit`` bytes.

    Raises ``OSError`` (e.g. ``FileNotFoundError``), ``UnicodeDecodeError`` or :class:`JSONInputError`
    (longer than ``limit``).
    """
    descriptor = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    try:
        os.set_blocking(descriptor, True)
        chunks, size = [], 0
        while size <= limit:
            chunk = os.read(descriptor, min(2**20, limit + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    finally:
        os.close(descriptor)
    if size > limit:
        raise JSONInputError(f"larger than {limit // 2**20} MB, the most a JSON input may be")
    return b"".join(chunks).decode("utf-8")


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    document: dict[str, Any] = {}
    for key, value in pairs:
        if key in document:
            raise JSONInputError(f"duplicate key {key!r}")
        document[key] = value
    return document


def _refuse_constant(name: str) -> Any:
    raise JSONInputError(f"{name} is not a JSON number (numbers must be finite)")


def _finite_float(text: str) -> float:
    value = float(text)
    if value in (float("inf"), float("-inf")):
        raise JSONInputError(f"{text} is too large for a number (numbers must be finite)")
    return value


def _depth(document: Any) -> int:
    """Nesting depth of arrays and objects, without recursion."""
    deepest, stack = 0, [(document, 1)]
    while stack:
        value, depth = stack.pop()
        if isinstance(value, (list, dict)):
            deepest = max(deepest, depth)
            children = value.values() if isinstance(value, dict) else value
            stack.extend((child, depth + 1) for child in children if isinstance(child, (list, dict)))
    return deepest


def parse(text: str, max_depth: int = MAX_DEPTH) -> Any:
    """``text`` parsed as strict JSON (module docstring); ``json.JSONDecodeError`` for bad syntax."""
    try:
        document = json.loads(
            text, object_pairs_hook=_unique_keys, parse_constant=_refuse_constant, parse_float=_finite_float
        )
    except RecursionError:
        raise JSONInputError(f"nested deeper than {max_depth} levels") from None
    except (json.JSONDecodeError, JSONInputError):
        raise
    except ValueError as exc:  # e.g. an integer literal longer than Python converts
        raise JSONInputError(str(exc)) from None
    if _depth(document) > max_depth:
        raise JSONInputError(f"nested deeper than {max_depth} levels")
    return document
