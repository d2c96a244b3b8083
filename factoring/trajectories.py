"""Logged option executions ``(s, o, s')`` and the model inputs built from them.

Only executions of *options* are logged (dissertation §3.1: "We only consider trajectories in which an
option is executed"). A :class:`Trajectories` holds them over named variables, so logs of domains with
different variables (other key colours, other view sizes, added noise) can be joined **by name**
(:func:`join_trajectories`): the joined log has the union of the variables in canonical (sorted) order;
a variable a domain does not have is filled with ``fill_value`` in both ``s`` and ``s'`` of that domain's
rows, so its change indicator there is 0 — a variable that does not exist cannot change.

The model input (:func:`design_matrix`) is ``s`` followed by one one-hot column per option; the targets
(:func:`change_indicators`) are the binary indicators ``s'[v] != s[v]``, one column per variable.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["MISSING", "Trajectories", "change_indicators", "design_matrix", "join_trajectories"]

MISSING = -1.0
"""Default fill value of a variable absent from a domain (documented in :func:`join_trajectories`)."""


@dataclass(frozen=True, eq=False)
class Trajectories:
    """Option executions: row ``i`` says option ``option_names[option[i]]`` ran from ``start[i]`` to ``end[i]``."""

    variable_names: tuple[str, ...]
    option_names: tuple[str, ...]
    start: np.ndarray  # (m, V) float64
    option: np.ndarray  # (m,) int64
    end: np.ndarray  # (m, V) float64

    def __post_init__(self) -> None:
        names = tuple(self.variable_names)
        options = tuple(self.option_names)
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate variable names: {names}")
        if len(set(options)) != len(options):
            raise ValueError(f"duplicate option names: {options}")
        clash = sorted(set(names) & set(options))
        if clash:
            raise ValueError(f"names used both as variable and option: {clash}")
        start = np.asarray(self.start, dtype=np.float64).reshape(-1, len(names))
        end = np.asarray(self.end, dtype=np.float64).reshape(-1, len(names))
        option = np.asarray(self.option, dtype=np.int64).reshape(-1)
        if not (start.shape == end.shape and start.shape[0] == option.shape[0]):
            raise ValueError(f"start {start.shape}, end {end.shape} and option {option.shape} disagree")
        if option.size and (option.min() < 0 or option.max() >= len(options)):
            raise ValueError("option index out of range")
        object.__setattr__(self, "variable_names", names)
        object.__setattr__(self, "option_names", options)
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "end", end)
        object.__setattr__(self, "option", option)

    def __len__(self) -> int:
        return int(self.option.shape[0])

    @classmethod
    def empty(cls, variable_names: Sequence[str], option_names: Sequence[str]) -> Trajectories:
        """A log with no rows."""
        width = len(variable_names)
        return cls(
            tuple(variable_names),
            tuple(option_names),
            np.zeros((0, width)),
            np.zeros(0, np.int64),
            np.zeros((0, width)),
        )


def join_trajectories(parts: Iterable[Trajectories], fill_value: float = MISSING) -> Trajectories:
    """Concatenate logs by variable and option name (canonical sorted order; see the module docstring)."""
    parts = list(parts)
    if not parts:
        raise ValueError("no trajectories to join")
    variables = tuple(sorted({name for part in parts for name in part.variable_names}))
    options = tuple(sorted({name for part in parts for name in part.option_names}))
    starts, ends, chosen = [], [], []
    for part in parts:
        m = len(part)
        start = np.full((m, len(variables)), fill_value, dtype=np.float64)
        end = start.copy()
        where = [variables.index(name) for name in part.variable_names]
        start[:, where] = part.start
        end[:, where] = part.end
        remap = np.array([options.index(name) for name in part.option_names], dtype=np.int64)
        starts.append(start)
        ends.append(end)
        chosen.append(remap[part.option] if m else np.zeros(0, np.int64))
    return Trajectories(variables, options, np.vstack(starts), np.concatenate(chosen), np.vstack(ends))


def design_matrix(trajectories: Trajectories) -> tuple[np.ndarray, tuple[str, ...]]:
    """Model input: the start state followed by a one-hot column per option, with the column names."""
    m = len(trajectories)
    one_hot = np.zeros((m, len(trajectories.option_names)), dtype=np.float64)
    one_hot[np.arange(m), trajectories.option] = 1.0
    features = np.hstack([trajectories.start, one_hot])
    return features, trajectories.variable_names + trajectories.option_names


def change_indicators(trajectories: Trajectories) -> np.ndarray:
    """Targets: ``1`` where a variable changed from ``s`` to ``s'``, else ``0`` (shape ``(m, V)``)."""
    return (trajectories.end != trajectories.start).astype(np.int64)
