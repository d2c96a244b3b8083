"""The one reader of ``"module:QualName"`` references: the CLI's command table, the report's experiment
lookup and the result codec's allow-list all name objects this way."""

from __future__ import annotations

import importlib
from typing import Any

__all__ = ["load"]


def load(reference: str) -> Any:
    """The object ``"package.module:Name.Attribute"`` names, importing the module (and only it)."""
    module_name, sep, qualname = reference.partition(":")
    if not sep or not module_name or not qualname:
        raise ValueError(f"{reference!r} is not a 'module:name' reference")
    target: Any = importlib.import_module(module_name)
    for part in qualname.split("."):
        target = getattr(target, part)
    return target
