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
    "factored_skills.experiments.grid_transfer:GridRun",
    "factored_skills.experiments.doormax_runs:DoormaxCurve",
    "factored_skills.experiments.kitchen_units:KitchenTraining",
    "factored_skills.experiments.kitchen_units:SeedDesign",
    "factored_skills.experiments.kitchen_units:EvalResult",
)

RESULT_CODEC = ResultCodec(RESULT_TYPES)
