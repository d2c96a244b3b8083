"""Run an experiment's units through :mod:`factoring.sweep`: one store, one executor, one run record.

An experiment's ``main`` does::

    args, execution = parse_args(...)
    with Sweep("grid initial", args, execution, units(args)) as sweep:
        results = sweep.run(run_unit, args, units(args), "grid initial")
    report(args, results, sweep.out)

:class:`Sweep` takes the folder's run lock (held until the outputs are written: :meth:`Sweep.keep_lock`), opens (or resumes) the result store in ``args.out``, builds
the executor the flags ask for,
runs stages of units (a later stage may depend on an earlier one's results, as the kitchen's test kitchens
depend on its training kitchens) and, on exit, writes ``run_info.json``: which executor ran, how many units
were reused, rerun or computed, and how long each stage took. Timings live there, not in
``summary.json``, so the summary is byte-identical whichever executor, worker count or resume produced it.
"""

from __future__ import annotations

import contextlib
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, Self, TypeVar

from factored_skills.experiments.args import config_of
from factored_skills.experiments.command_line import Execution
from factored_skills.experiments.plumbing import prepare_out_dir, write_json
from factored_skills.result_types import RESULT_CODEC
from factoring.sweep import ResultStore, Unit, make_executor, run_units
from factoring.sweep.provenance import provenance
from factoring.sweep.store import lock_store

__all__ = ["Sweep"]

R = TypeVar("R")


class Sweep:
    """One run of ``experiment`` over ``units`` (the whole sweep, every stage) into ``args.out``."""

    def __init__(
        self,
        experiment: str,
        args: Any,
        execution: Execution,
        units: Sequence[Unit],
        layouts: Mapping[str, Any] | None = None,
    ):
        self.experiment = experiment
        self.execution = execution
        ResultStore.check_open(
            args.out, experiment, config_of(args), execution.resume, RESULT_CODEC
        )  # refusals touch nothing
        self.executor = make_executor(
            execution.workers, execution.ray
        )  # a bad --ray fails before --out is made
        self._lock = contextlib.ExitStack()
        try:
            self.out: Path = prepare_out_dir(args.out)
            self._lock.enter_context(lock_store(self.out))  # one run per folder
            self.store = ResultStore.open(
                self.out, experiment, config_of(args), units, execution.resume, RESULT_CODEC, layouts
            )
        except BaseException:
            self._lock.close()
            self.executor.close()
            raise
        if execution.resume:
            _note_software_changes(self.store.manifest)
        self.stages: list[dict[str, Any]] = []
        self.started = time.perf_counter()

    def run(
        self, function: Callable[[Any, Unit], R], payload: Any, units: Sequence[Unit], description: str
    ) -> dict[Unit, R]:
        """Results of ``function(payload, unit)`` for ``units``, reusing the store's on ``--resume``."""
        outcome = run_units(
            function,
            payload,
            units,
            self.store,
            self.executor,
            description,
            resume=self.execution.resume,
            progress_mode="off" if self.execution.quiet else "auto",
        )
        if (outcome.reused or outcome.rerun) and not self.execution.quiet:
            rerun = (
                f", {len(outcome.rerun)} corrupt and rerun ({outcome.rerun[0][1]})" if outcome.rerun else ""
            )
            print(
                f"{description}: {len(outcome.reused)} of {len(units)} units read from {self.store.units_dir}{rerun}"
            )
        self.stages.append(
            {
                "stage": description,
                "units": len(units),
                "reused": [u.id for u in outcome.reused],
                "rerun": [{"unit": u.id, "reason": reason} for u, reason in outcome.rerun],
                "ran": [u.id for u in outcome.ran],
                "seconds": round(outcome.seconds, 3),
            }
        )
        return outcome.results

    def keep_lock(self) -> contextlib.ExitStack:
        """The run lock, handed to the caller: it outlives the sweep (whose exit writes ``run_info.json``)
        until the caller closes what this returns, so the outputs are written under it too."""
        return self._lock.pop_all()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info: object) -> None:
        try:
            write_json(
                self.out / "run_info.json",
                {
                    "experiment": self.experiment,
                    "executor": self.executor.description,
                    "resume": self.execution.resume,
                    "stages": self.stages,
                    "seconds": round(time.perf_counter() - self.started, 3),
                    "finished": exc_info[0] is None,
                },
            )
        finally:
            self._lock.close()
            self.executor.close()


def _note_software_changes(manifest: dict[str, Any]) -> None:
    """On resume, say so if the finished units were computed by other software than this run's.

    Results would then mix two versions; that is allowed (a fix elsewhere in the tree may not matter
    to them), but never silently.
    """
    now = provenance()
    changed = [
        f"{key} {manifest.get(key)} -> {now[key]}"
        for key in ("package_version", "git_commit")
        if manifest.get(key) != now[key]
    ]
    libraries = manifest.get("libraries", {})
    changed += [
        f"{name} {libraries.get(name)} -> {version}"
        for name, version in now["libraries"].items()
        if libraries.get(name) != version
    ]
    if changed:
        print(f"note: resuming units computed by other software ({'; '.join(changed)})", file=sys.stderr)
