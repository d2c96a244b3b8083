"""Pool workers die with their parent; interrupts hand over what finished and stop the workers.

These run real processes: a parent that starts a pool and is then killed from outside.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from concurrent.futures import Future
from pathlib import Path

import pytest

from factoring.sweep import Unit
from factoring.sweep.executors import _finished_results

ROOT = Path(__file__).resolve().parents[2]

POOL_PARENT = """
import os, sys, time
from pathlib import Path
from factoring.sweep import LocalExecutor, Unit

folder = Path(sys.argv[1])

def sleepy(payload, unit):
    (folder / f"worker-{os.getpid()}").write_text("")
    time.sleep(600)

for _ in LocalExecutor(2).map(sleepy, None, [Unit("work", s) for s in range(4)]):
    pass
"""

WATCHED_CHILD = """
import os, sys, time
from factoring.sweep.workers import watch_parent

child = os.fork()
if child == 0:  # the child guards itself with the watchdog alone (no parent-death signal)
    watch_parent(os.getppid(), interval=0.05)
    print(os.getpid(), flush=True)
    time.sleep(600)
    os._exit(0)
time.sleep(600)
"""


def alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie waiting to be reaped counts as gone)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return False
    return state not in ("Z", "X")


def wait_until(condition, seconds: float = 60.0) -> bool:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.02)
    return condition()


def start(code: str, *args: str, **options) -> subprocess.Popen:
    environment = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-c", code, *args], env=environment, **options)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_pool_workers_die_when_their_parent_is_killed(tmp_path):
    parent = start(POOL_PARENT, str(tmp_path))
    try:
        assert wait_until(lambda: len(list(tmp_path.glob("worker-*"))) == 2), "the pool did not start"
        workers = [int(p.name.split("-")[1]) for p in tmp_path.glob("worker-*")]
        assert all(alive(pid) for pid in workers)
        parent.kill()  # SIGKILL to the parent only, as the out-of-memory killer or `kill -9 PID` sends
        parent.wait()
        assert wait_until(lambda: not any(alive(pid) for pid in workers), 10), "workers outlived their parent"
    finally:
        parent.kill()
        for path in tmp_path.glob("worker-*"):
            pid = int(path.name.split("-")[1])
            if alive(pid):
                os.kill(pid, signal.SIGKILL)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_the_watchdog_alone_ends_a_process_whose_parent_died(tmp_path):
    parent = start(WATCHED_CHILD, stdout=subprocess.PIPE, text=True)
    try:
        child = int(parent.stdout.readline())
        assert alive(child)
        parent.kill()
        parent.wait()
        assert wait_until(lambda: not alive(child), 10), "the watchdog did not end the orphan"
    finally:
        parent.kill()


def test_an_interrupt_hands_over_exactly_the_units_that_had_finished():
    done, failed, cancelled, running = Future(), Future(), Future(), Future()
    done.set_result((Unit("work", 0), "result"))
    failed.set_exception(RuntimeError("unit failed"))
    cancelled.cancel()
    running.set_running_or_notify_cancel()
    assert list(_finished_results({done, failed, cancelled, running})) == [(Unit("work", 0), "result")]


def _pid() -> int:
    return os.getpid()


@pytest.mark.parametrize("method", ["fork", "forkserver", "spawn"])
def test_bound_workers_run_under_every_start_method(method):
    """The worker's parent is the fork server under ``forkserver`` (Python 3.14's default): still fine."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from factoring.sweep.workers import bind_to_parent

    context = multiprocessing.get_context(method)
    with ProcessPoolExecutor(
        1, mp_context=context, initializer=bind_to_parent, initargs=(os.getpid(),)
    ) as pool:
        assert pool.submit(_pid).result(timeout=120) != os.getpid()
