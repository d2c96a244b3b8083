"""The dataclasses a unit result may hold, and the codec every result store of this program uses.

A result store never unpickles (see :mod:`factoring.sweep.codec`): a dataclass in a unit file is
rebuilt only if it is listed here, so a store written by someone else can name no other class. A new
experiment whose unit function returns a new dataclass adds it here; saving a result that holds an
unlisted one fails loudly at once (``TypeError``), before the sweep goes on.
"""

from __future__ import annotations

from factoring.sweep.codec import ResultCodec

__all__ = ["RESULT_CODEC", "RESULT_TYPES"]

RESULT_TYPES: tuple[str, ...] = (
    "factored_skills.experiments.grid.transfer:GridRun",
    "factored_skills.experiments.grid.doormax_runs:DoormaxCurve",
    "factored_skills.experiments.kitchen.settings:KitchenTraining",
    "factored_skills.experiments.kitchen.settings:SeedDesign",
    "factored_skills.experiments.kitchen.settings:EvalResult",
)

RESULT_CODEC = ResultCodec(RESULT_TYPES)
