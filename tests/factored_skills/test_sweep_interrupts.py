"""A sweep stopped from outside: SIGTERM, Ctrl-C, a killed pool worker. One line, finished units kept.

Each test runs the CLI as a real process with a 2-worker pool, stops it part-way, checks the one line
and the exit code, that every unit file written before the stop is still there (and unchanged), that
no worker is left running, and that ``--resume`` then gives the uninterrupted run's summary.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from factored_skills.cli import main
from factoring.sweep.progress import is_progress_line
from tests.factored_skills.conftest import N_UNITS, SWEEP
from tests.factoring.test_sweep_workers import alive, wait_until

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")


def unit_files(out: Path) -> dict[str, bytes]:
    return {p.stem: p.read_bytes() for p in (out / "units").glob("[!.]*.unit")}


def children(pid: int) -> list[int]:
    """Processes whose parent is ``pid``."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (FileNotFoundError, ProcessLookupError):
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def _ctrl_c_reaches_it() -> None:
    """In the child: Ctrl-C's default action, as in a terminal's foreground job. A shell without job control
    starts background jobs with SIGINT ignored, which the child would inherit and Python then keeps."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start_sweep(out: Path) -> tuple[subprocess.Popen, list[int], dict[str, bytes]]:
    """The sweep running in a 2-worker pool, once at least two units are stored."""
    command = [sys.executable, "-m", "factored_skills", *SWEEP, "--workers", "2", "--out", str(out)]
    process = subprocess.Popen(
        command,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_ctrl_c_reaches_it,
    )
    assert wait_until(lambda: len(unit_files(out)) >= 2 or process.poll() is not None, 300)
    workers = [pid for pid in children(process.pid) if alive(pid)]
    return process, workers, unit_files(out)


def stopped_cleanly(process: subprocess.Popen, code: int, needle: str) -> str:
    _, err = process.communicate(timeout=120)
    lines = [
        line for line in err.replace("\r", "\n").splitlines() if line.strip() and not is_progress_line(line)
    ]  # not progress
    assert process.returncode == code, err
    assert "Traceback" not in err, err
    assert len(lines) == 1 and needle in lines[0], err
    return lines[0]


def kept_and_resumable(out: Path, before: dict[str, bytes], workers: list[int], reference: Path) -> None:
    after = unit_files(out)
    assert 2 <= len(before) and all(after.get(name) == data for name, data in before.items()), (
        "a finished unit was lost"
    )
    assert len(after) < N_UNITS, "the sweep was not interrupted part-way"
    assert wait_until(lambda: not any(alive(pid) for pid in workers), 10), "a pool worker outlived the run"
    assert main([*SWEEP, "--workers", "1", "--resume", "--out", str(out)]) == 0
    assert (out / "summary.json").read_bytes() == (reference / "summary.json").read_bytes()


def test_sigterm_ends_a_sweep_like_ctrl_c(reference, tmp_path):
    process, workers, before = start_sweep(tmp_path)
    os.kill(process.pid, signal.SIGTERM)  # the main process only, as `kill PID` or `timeout` sends it
    line = stopped_cleanly(process, 143, "interrupted: SIGTERM; grid initial: ")
    assert "units finished and kept in" in line and "--resume" in line
    kept_and_resumable(tmp_path, before, workers, reference)


def test_ctrl_c_prints_one_line_naming_resume_and_exits_130(reference, tmp_path):
    process, workers, before = start_sweep(tmp_path)
    os.killpg(process.pid, signal.SIGINT)  # a terminal's Ctrl-C reaches the whole process group
    line = stopped_cleanly(process, 130, "interrupted: Ctrl-C; grid initial: ")
    assert "rerun the same command with --resume to finish" in line
    kept_and_resumable(tmp_path, before, workers, reference)


def test_a_killed_pool_worker_is_one_line_and_resume_finishes_the_sweep(reference, tmp_path):
    process, workers, before = start_sweep(tmp_path)
    assert workers, "no pool workers found"
    os.kill(workers[0], signal.SIGKILL)
    line = stopped_cleanly(
        process, 2, "error: a pool worker died mid-unit (killed by a signal, or out of memory)"
    )
    assert "--resume" in line and "BrokenProcessPool" not in line
    kept_and_resumable(tmp_path, before, workers, reference)
