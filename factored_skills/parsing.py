"""Command-line parsing whose errors are one line and exit code 2, like every other bad input."""

from __future__ import annotations

import argparse
import re

__all__ = ["EXIT_BAD_INPUT", "Parser", "UsageError"]

EXIT_BAD_INPUT = 2


#: A quoted value longer than 60 characters in an argparse message: echoed as its first 60.
_LONG_QUOTE = re.compile(r"('[^'\n]{60})[^'\n]+'")


class UsageError(ValueError):
    """A command line that names no known command or has malformed options."""


class Parser(argparse.ArgumentParser):
    """An argparse parser that raises :class:`UsageError` instead of printing usage and exiting.

    Command modules build their options with this class instead of ``argparse.ArgumentParser``.
    """

    def error(self, message: str):  # type: ignore[override]
        message = _LONG_QUOTE.sub(lambda m: f"{m.group(1)}...' ({len(m.group(0)) - 2:,} characters)", message)
        raise UsageError(f"{self.prog}: {message}")

    def format_help(self) -> str:
        """The help text, with reStructuredText's double backticks (docstrings reused as help) as quotes."""
        return super().format_help().replace("``", "'")
