"""Layout names, one form for both suites: ``"<split>/<index>"`` (``"train/3"``, ``"test/0"``)."""

from __future__ import annotations

import re

__all__ = ["parse_layout_name"]

_LAYOUT_NAME = re.compile(r"(train|fit|validation|test)/(\d+)")


def parse_layout_name(name: str) -> tuple[str, int] | None:
    """``("train", 3)`` for the layout name ``"train/3"`` (the form both suites use), else ``None``."""
    match = _LAYOUT_NAME.fullmatch(name)
    return (match.group(1), int(match.group(2))) if match else None
