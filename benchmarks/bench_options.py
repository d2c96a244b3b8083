"""The command line every benchmark script shares, from a table of its options.

A script declares ``OPTIONS = {"name": (default, help), ...}`` and calls ``parse_options(__doc__,
OPTIONS)``: each entry is one ``--name`` flag (underscores become dashes) whose type is its default's. A
``bool`` default makes a switch, a ``tuple`` default the choices with the first as the default. Every
integer option is a count or a seed, so it must be at least 1 when its default is positive and at least
0 otherwise; a bad value is one argparse error line. The description is the first paragraph of the
script's docstring.

The scripts run as ``python benchmarks/<name>.py``, so this module is found beside them on ``sys.path``.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping
from typing import Any

__all__ = ["parse_options"]


def parse_options(doc: str | None, options: Mapping[str, tuple[Any, str]]) -> argparse.Namespace:
    """The parsed command line of a benchmark whose options are ``options`` (module docstring)."""
    parser = argparse.ArgumentParser(description=(doc or "").split("\n\n")[0])
    for name, (default, help_text) in options.items():
        flag = "--" + name.replace("_", "-")
        if isinstance(default, bool):
            parser.add_argument(flag, action="store_true", help=help_text)
        elif isinstance(default, tuple):
            parser.add_argument(flag, choices=default, default=default[0], help=help_text)
        else:
            parser.add_argument(flag, type=type(default), default=default, help=help_text)
    parsed = parser.parse_args()
    for name, (default, _) in options.items():
        if isinstance(default, int) and not isinstance(default, bool):
            least = 1 if default > 0 else 0
            if getattr(parsed, name) < least:
                parser.error(f"--{name.replace('_', '-')} must be at least {least}")
    return parsed
