"""How a sweep reports progress on standard error: a bar on a terminal, a line per unit otherwise, or nothing.

A tqdm bar redraws itself with carriage returns, which a terminal shows as one moving line but a log
file (``2> run.log``, a scheduler's output, CI) keeps as one ever-growing line. So the default,
``"auto"``, draws the bar only when standard error is a terminal and otherwise writes one plain line as
each unit finishes::

    grid initial: unit 3/8 done (transfer-seed002-factored)

``"off"`` is ``--quiet``: nothing at all. Progress never goes to standard output, which carries the
results.
"""

from __future__ import annotations

import re
import sys
from typing import Literal, Protocol, TextIO

from tqdm import tqdm

from factoring.sweep.units import Unit

__all__ = ["PROGRESS_MODES", "Progress", "ProgressMode", "is_progress_line", "progress"]

ProgressMode = Literal["auto", "bar", "lines", "off"]
PROGRESS_MODES: tuple[str, ...] = ("auto", "bar", "lines", "off")
_LINE = re.compile(r"^.+: unit \d+/\d+ done \(.+\)$")


class Progress(Protocol):
    """Told of every unit as it finishes, and closed at the end (also when the sweep stops early)."""

    def update(self, unit: Unit) -> None: ...

    def close(self) -> None: ...


class _Bar:
    def __init__(self, total: int, done: int, description: str, stream: TextIO):
        self._bar = tqdm(
            total=total, initial=done, desc=description, unit="unit", dynamic_ncols=True, file=stream
        )

    def update(self, unit: Unit) -> None:
        self._bar.update()

    def close(self) -> None:
        self._bar.close()


class _Lines:
    def __init__(self, total: int, done: int, description: str, stream: TextIO):
        self.total, self.done, self.description, self.stream = total, done, description, stream

    def update(self, unit: Unit) -> None:
        self.done += 1
        print(
            f"{self.description}: unit {self.done}/{self.total} done ({unit.id})",
            file=self.stream,
            flush=True,
        )

    def close(self) -> None:
        pass


class _Silent:
    def update(self, unit: Unit) -> None:
        pass

    def close(self) -> None:
        pass


def _is_terminal(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


def progress(
    total: int, done: int, description: str, mode: ProgressMode = "auto", stream: TextIO | None = None
) -> Progress:
    """Progress of ``total`` units of which ``done`` are already finished (e.g. read from the store)."""
    if mode not in PROGRESS_MODES:
        raise ValueError(f"progress must be one of {PROGRESS_MODES}, got {mode!r}")
    stream = sys.stderr if stream is None else stream
    if mode == "off":
        return _Silent()
    if mode == "bar" or (mode == "auto" and _is_terminal(stream)):
        return _Bar(total, done, description, stream)
    return _Lines(total, done, description, stream)


def is_progress_line(line: str) -> bool:
    """Whether a line of standard error is progress (a bar's redraw or a per-unit line), not a message."""
    return "%|" in line or bool(_LINE.match(line.strip()))
