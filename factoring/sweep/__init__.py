"""Sweeps that scale and survive: units of work, executors, and a result store that loses nothing.

An experiment is cut into :class:`Unit` s (stage, seed, method, number of training tasks, part), each a
pure function of the experiment's config and the unit: every random number a unit draws is derived from
its seed, so a unit computes the same result in any process, on any machine, in any order. That one
property lets the rest be simple:

- :mod:`.executors` runs units in-process, in a local process pool or on a Ray cluster, all behind one
  ``map`` that yields ``(unit, result)`` as units finish;
- :mod:`.store` keeps one file per finished unit (header with checksums, then the result encoded by
  :mod:`.codec` as JSON and ``.npy`` arrays, never pickle; written to a temporary file and renamed into
  place) beside a manifest of the config and the software that ran it, so an interrupted sweep resumes
  where it stopped and a corrupt file is found and recomputed;
- :mod:`.runner` ties them together: take what the store holds, run the rest, save each as it arrives.

This package knows nothing about grids or kitchens; :mod:`factored_skills.experiments` cuts each
experiment into units.
"""

from factoring.sweep.atomic import atomic_write, write_bytes
from factoring.sweep.executors import Executor, LocalExecutor, RayExecutor, make_executor
from factoring.sweep.runner import SweepOutcome, run_units
from factoring.sweep.store import CorruptResult, ResultStore, StoreError
from factoring.sweep.units import Unit

__all__ = [
    "CorruptResult",
    "Executor",
    "LocalExecutor",
    "RayExecutor",
    "ResultStore",
    "StoreError",
    "SweepOutcome",
    "Unit",
    "atomic_write",
    "make_executor",
    "run_units",
    "write_bytes",
]
