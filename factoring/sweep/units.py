"""A unit of work: one piece of an experiment that can run anywhere, in any order."""

from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["Unit"]

_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


@dataclass(frozen=True, order=True)
class Unit:
    """Which piece of an experiment: ``(stage, seed, method, number of training tasks, part)``.

    ``stage`` names the kind of work ("transfer", "baseline", "train", "eval"); ``method`` the method or
    setting it learns with ("factored", "none", "t50", ...; "all" when one unit runs every method);
    ``n_tasks`` the number of training tasks, when a unit covers only one (None: all of them); ``part``
    an index inside the seed, such as which test kitchen (None: the whole seed).
    """

    stage: str
    seed: int
    method: str = "all"
    n_tasks: int | None = None
    part: int | None = None

    def __post_init__(self) -> None:
        for name in ("stage", "method"):
            if not _NAME.match(getattr(self, name)):
                raise ValueError(
                    f"unit {name} must be lower-case letters, digits and '_', got {getattr(self, name)!r}"
                )
        if (
            self.seed < 0
            or (self.n_tasks is not None and self.n_tasks < 1)
            or (self.part is not None and self.part < 0)
        ):
            raise ValueError(f"unit numbers must be non-negative (n_tasks >= 1): {self!r}")

    @property
    def id(self) -> str:
        """A file-name-safe name, unique within an experiment: ``transfer-seed003-factored``."""
        name = f"{self.stage}-seed{self.seed:03d}"
        if self.method != "all":
            name += f"-{self.method}"
        if self.n_tasks is not None:
            name += f"-n{self.n_tasks}"
        if self.part is not None:
            name += f"-part{self.part:02d}"
        return name
