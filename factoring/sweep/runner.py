"""Run a sweep's units through an executor, keeping what the store already holds."""

from __future__ import annotations

import signal
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from factoring.sweep.errors import WorkerLost
from factoring.sweep.executors import Executor
from factoring.sweep.interrupts import Interrupted, deferred_signals
from factoring.sweep.progress import ProgressMode, progress
from factoring.sweep.store import CorruptResult, ResultStore
from factoring.sweep.units import Unit

__all__ = ["SweepOutcome", "run_units"]


@dataclass
class SweepOutcome:
    """The results of a set of units and where each came from."""

    results: dict[Unit, Any]
    reused: list[Unit] = field(default_factory=list)
    """Units whose results were read from the store."""
    rerun: list[tuple[Unit, str]] = field(default_factory=list)
    """Units whose stored file was corrupt, with the reason, and so were run again."""
    ran: list[Unit] = field(default_factory=list)
    """Units computed in this call (including the rerun ones)."""
    seconds: float = 0.0


def run_units(
    function: Callable[[Any, Unit], Any],
    payload: Any,
    units: Sequence[Unit],
    store: ResultStore,
    executor: Executor,
    description: str,
    resume: bool = True,
    progress_mode: ProgressMode = "auto",
) -> SweepOutcome:
    """Results of ``function(payload, unit)`` for every unit: from the store if there, else computed.

    With ``resume``, valid stored results are reused and corrupt ones recomputed (never read); each new
    result is saved the moment it arrives, so a crash loses at most the units still running. Ctrl-C or
    SIGTERM raises :class:`Interrupted` and a dead pool worker :class:`WorkerLost`, each after every unit
    that had finished is saved, with a message that names ``--resume``. ``progress_mode`` is how progress is
    reported on standard error (:mod:`.progress`: a bar on a terminal, a line per unit otherwise).
    """
    started = time.perf_counter()
    outcome = SweepOutcome(results={})
    todo: list[Unit] = []
    for unit in units:
        if resume and store.path(unit).exists():
            try:
                outcome.results[unit] = store.load(unit)
                outcome.reused.append(unit)
                continue
            except CorruptResult as exc:
                outcome.rerun.append((unit, str(exc)))
        todo.append(unit)
    bar = progress(len(units), len(outcome.reused), description, progress_mode)
    try:
        for unit, result in executor.map(function, payload, todo):
            with deferred_signals():  # an interrupt now would lose a finished unit
                store.save(unit, result)
            outcome.results[unit] = result
            outcome.ran.append(unit)
            bar.update(unit)
    except KeyboardInterrupt as exc:
        signum = int(getattr(exc, "signum", signal.SIGINT))
        kept = _kept(description, len(outcome.reused) + len(outcome.ran), len(units), store)
        raise Interrupted(f"{'SIGTERM' if signum == signal.SIGTERM else 'Ctrl-C'}; {kept}", signum) from None
    except WorkerLost as exc:
        kept = _kept(description, len(outcome.reused) + len(outcome.ran), len(units), store)
        raise WorkerLost(f"{exc}; {kept}") from None
    finally:
        bar.close()
    outcome.results = {unit: outcome.results[unit] for unit in units}
    outcome.seconds = time.perf_counter() - started
    return outcome


def _kept(description: str, done: int, total: int, store: ResultStore) -> str:
    return (
        f"{description}: {done} of {total} units finished and kept in {store.units_dir}; "
        "rerun the same command with --resume to finish"
    )
