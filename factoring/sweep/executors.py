"""Where units run: in this process, in a local process pool, or on a Ray cluster.

Every executor has one method, ``map(function, payload, units)``, which calls ``function(payload, unit)``
for every unit and yields ``(unit, result)`` as each finishes (completion order, not submission order).
Results do not depend on the executor because units draw all their randomness from their own seeds;
the runner stores them by unit, so the order they arrive in does not matter either.

``payload`` (the experiment's config, and for a later stage what an earlier one produced) is sent once
per worker, not once per unit: the pool passes it to each worker's initializer, Ray puts it in its
object store.

Pool workers never outlive the run (:mod:`factoring.sweep.workers`): they die with their parent however
it ends (SIGKILL included), ignore Ctrl-C (the parent decides), and are killed at once when the parent is
interrupted, after the units that had already finished are handed over to be saved. A worker that dies
mid-unit (killed, out of memory) ends the map with :class:`WorkerLost`, one line, instead of a
``BrokenProcessPool`` traceback.
"""

from __future__ import annotations

import gc
import os
import socket
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Protocol

from factoring.cores import default_workers
from factoring.sweep.errors import WorkerLost
from factoring.sweep.units import Unit
from factoring.sweep.workers import bind_to_parent, kill_workers

__all__ = ["Executor", "LocalExecutor", "RayExecutor", "WorkerLost", "default_workers", "make_executor"]

UnitFunction = Callable[[Any, Unit], Any]


class Executor(Protocol):
    """Runs ``function(payload, unit)`` for every unit, yielding results as they finish."""

    description: str

    def map(
        self, function: UnitFunction, payload: Any, units: Sequence[Unit]
    ) -> Iterator[tuple[Unit, Any]]: ...

    def close(self) -> None: ...


# -- local process pool ------------------------------------------------------------------------------------

_worker_state: tuple[UnitFunction, Any] | None = None


def _initialise_worker(function: UnitFunction, payload: Any, parent: int) -> None:
    global _worker_state
    bind_to_parent(parent)
    _worker_state = (function, payload)


def _run_in_worker(unit: Unit) -> tuple[Unit, Any]:
    assert _worker_state is not None, "worker initializer did not run"
    function, payload = _worker_state
    return unit, function(payload, unit)


def _in_process(function: UnitFunction, payload: Any, units: Sequence[Unit]) -> Iterator[tuple[Unit, Any]]:
    """Run the units here, with the garbage collector seeing what a pool worker's sees.

    A pool worker starts from a frozen heap and sends each result away; in this process the heap holds
    everything loaded so far plus every result the runner keeps, and each full collection would scan it
    all again, unit after unit. Freezing before each unit keeps collections to the unit's own objects.
    """
    try:
        for unit in units:
            gc.freeze()
            result = function(payload, unit)
            yield unit, result
    finally:
        gc.unfreeze()


class LocalExecutor:
    """``workers`` processes on this machine (1: in this process, no pool, easiest to debug)."""

    def __init__(self, workers: int):
        if workers < 1:
            raise ValueError(f"--workers must be >= 1, got {workers}")
        self.workers = workers
        self.description = f"local, {workers} worker{'s' * (workers > 1)}"

    def map(self, function: UnitFunction, payload: Any, units: Sequence[Unit]) -> Iterator[tuple[Unit, Any]]:
        units = list(units)
        if self.workers == 1 or len(units) <= 1:
            yield from _in_process(function, payload, units)
            return
        # Forked workers share this process's memory copy-on-write; a garbage collection in a worker
        # would write to every object header and copy it all. Frozen objects are never collected.
        gc.freeze()
        finished = False
        pool = ProcessPoolExecutor(
            max_workers=min(self.workers, len(units)),
            initializer=_initialise_worker,
            initargs=(function, payload, os.getpid()),
        )
        unreported: set[Future] = set()
        try:
            pending = {pool.submit(_run_in_worker, unit) for unit in units}
            unreported = set(pending)
            failure: BaseException | None = None
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    unreported.discard(future)
                    if future.cancelled():
                        continue
                    error = future.exception()
                    if error is None:
                        yield future.result()
                    elif failure is None:
                        # Start nothing new, but let the running units finish: their results are kept.
                        failure = error
                        for waiting in pending:
                            waiting.cancel()
            if isinstance(failure, BrokenProcessPool):
                raise WorkerLost(
                    "a pool worker died mid-unit (killed by a signal, or out of memory)"
                ) from None
            if failure is not None:
                raise failure
            finished = True
        except GeneratorExit:  # the consumer stopped (it was interrupted itself): nothing more to hand over
            kill_workers(pool)
            raise
        except BaseException:
            # Ctrl-C, SIGTERM or a failure above: hand over what already finished, then stop the workers.
            yield from _finished_results(unreported)
            kill_workers(pool)
            raise
        finally:
            # After a clean finish the idle workers exit on their own; waiting for them only adds latency.
            pool.shutdown(wait=not finished, cancel_futures=True)
            gc.unfreeze()

    def close(self) -> None:
        return None


def _finished_results(futures: set[Future]) -> Iterator[tuple[Unit, Any]]:
    """The results of ``futures`` that have already finished successfully (never waits)."""
    for future in list(futures):
        if future.done() and not future.cancelled() and future.exception() is None:
            yield future.result()


# -- Ray ------------------------------------------------------------------------------------------------------


def _run_on_ray(function: UnitFunction, payload: Any, unit: Unit) -> tuple[Unit, Any]:
    return unit, function(payload, unit)


def _check_reachable(address: str, timeout: float = 5.0) -> None:
    """Fail fast, in one line, if nothing listens at a ``host:port`` or ``ray://host:port`` address
    (``ray.init`` itself would keep retrying for a long time)."""
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        raise ValueError(f"--ray {address}: expected 'auto', 'local', host:port or ray://host:port")
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except OSError as exc:
        raise ValueError(
            f"--ray {address}: nothing answers at {host}:{port} ({exc.strerror or exc})"
        ) from None


class RayExecutor:
    """Units as Ray tasks (one CPU each) on the cluster at ``address``.

    ``address`` is what ``ray.init`` takes: ``"auto"`` joins the cluster this machine belongs to (started
    with ``ray start``), ``"ray://host:port"`` or ``"host:port"`` a remote one; ``"local"`` starts a
    private instance on this machine with ``workers`` CPUs. If Ray is already initialised in this
    process (a test, a notebook), that instance is used and left running.
    """

    def __init__(self, address: str, workers: int | None = None):
        try:
            import ray
        except ImportError:
            raise ValueError("--ray needs Ray: pip install 'factored-skills[distributed]'") from None
        self._ray = ray
        self._started_here = False
        if not ray.is_initialized():
            options: dict[str, Any] = {
                "include_dashboard": False,
                "log_to_driver": False,
                "configure_logging": False,
            }
            if address == "local":
                options["num_cpus"] = workers or default_workers()
            else:
                if address != "auto":
                    _check_reachable(address)
                options["address"] = address
            try:
                ray.init(**options)
            except (ConnectionError, RuntimeError, ValueError) as exc:
                first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
                raise ValueError(f"--ray {address}: cannot connect to a Ray cluster ({first})") from None
            self._started_here = True
        cpus = int(ray.cluster_resources().get("CPU", 0))
        self.description = f"ray {address}, {cpus} CPUs"
        self._remote = ray.remote(num_cpus=1, max_retries=2)(_run_on_ray)

    def map(self, function: UnitFunction, payload: Any, units: Sequence[Unit]) -> Iterator[tuple[Unit, Any]]:
        ray = self._ray
        shared = ray.put(payload)
        pending = [self._remote.remote(function, shared, unit) for unit in units]
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                yield ray.get(done[0])
        finally:
            for reference in pending:
                ray.cancel(reference)

    def close(self) -> None:
        if self._started_here and self._ray.is_initialized():
            self._ray.shutdown()
            self._started_here = False


def make_executor(workers: int, ray_address: str | None) -> Executor:
    """The executor the command line asks for: Ray if ``ray_address`` is given, else a local pool."""
    if ray_address:
        return RayExecutor(ray_address, workers)
    return LocalExecutor(workers)
