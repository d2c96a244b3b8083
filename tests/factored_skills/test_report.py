"""`factored-skills report` on a kitchen run: pure (no PyBullet, no kitchen built), every file rewritten.

One tiny kitchen run (the film is its last stage, a unit whose result is the frames' bytes) serves both
checks: the report rebuilds the same documents and ``frames/`` from the store alone, and the run held
its lock until its last output was written.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from factored_skills.cli import main
from factored_skills.experiments import method_tables as reporting
from tests.factored_skills.test_kitchen_transfer import TINY

ROOT = Path(__file__).resolve().parents[2]
SIMULATOR = ("pybullet", "kitchen_sim.world", "kitchen_sim.dynamics", "kitchen_sim.domain", "cv2")
"""Modules a report must not import: PyBullet, the kitchen's world building, the video writers."""

LOCK_PROBE = """
import fcntl, os, sys
descriptor = os.open(sys.argv[1], os.O_RDWR)
try:
    fcntl.lockf(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
except OSError:
    sys.exit(3)  # held by another process
"""

REPORT = """
import sys
from factored_skills.cli import main
code = main(["report", sys.argv[1], *sys.argv[2:]])
loaded = [name for name in {modules!r} if name in sys.modules]
print("loaded:", ",".join(loaded))
sys.exit(code)
"""


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}


def _lock_held(out: Path) -> bool:
    """Whether another process holds ``out``'s run lock (asked from a child: a POSIX lock is the
    process's, and closing any descriptor of the file in this process would drop it)."""
    probe = subprocess.run([sys.executable, "-c", LOCK_PROBE, str(out / ".lock")], env=_env(), check=False)
    assert probe.returncode in (0, 3), probe
    return probe.returncode == 3


@pytest.fixture(scope="module")
def kitchen(tmp_path_factory) -> tuple[Path, list[bool]]:
    """A tiny kitchen run, and whether its lock was held each time the total-reward figure (its last
    output) was drawn."""
    out = tmp_path_factory.mktemp("kitchen")
    held: list[bool] = []
    real = reporting.plot_metric_versus

    def spy(*args, **kwargs):
        held.append(_lock_held(out))
        return real(*args, **kwargs)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(reporting, "plot_metric_versus", spy)
        assert main(["kitchen", "run", *TINY, "--out", str(out)]) == 0
    return out, held


def _documents(out: Path) -> dict[str, bytes]:
    names = ["summary.json", "factored_sets.json", "summary.md", "manifest.json"]
    frames = sorted(str(p.relative_to(out)) for p in (out / "frames").iterdir())
    return {name: (out / name).read_bytes() for name in names + frames}


def test_the_lock_is_held_until_the_last_output_is_written(kitchen):
    out, held = kitchen
    assert held == [True]
    assert not (out / ".lock").exists() or not _lock_held(out)  # released (and removed) once the run is over


def test_report_rebuilds_every_file_without_the_simulator(kitchen):
    out, _ = kitchen
    before = _documents(out)
    assert any(name.startswith("frames/agent_") for name in before) and "frames/rollout.mp4" in before
    for path in (out / "frames").iterdir():
        path.unlink()
    (out / "summary.json").unlink()
    done = subprocess.run(
        [sys.executable, "-c", REPORT.format(modules=SIMULATOR), str(out), "--quiet"],
        env=_env(),
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert "loaded: \n" in done.stdout, done.stdout  # none of SIMULATOR
    assert _documents(out) == before
    listed = {
        Path(line.strip())
        for line in done.stdout.split("wrote:\n", 1)[1].splitlines()
        if line.startswith("  ")
    }
    for name in before:
        if name != "manifest.json":
            assert out / name in listed, name
    assert {p for p in listed if p.parent == out / "frames"} == set((out / "frames").iterdir())
