"""A sweep on a real local Ray instance gives the same bytes as the process pool."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from factored_skills.cli import main
from tests.factored_skills.conftest import N_UNITS, SWEEP

ray = pytest.importorskip("ray")


@pytest.fixture(scope="module")
def ray_instance():
    """A real local Ray instance with two CPUs (all its processes run on this machine)."""
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    yield ray
    ray.shutdown()


def test_a_ray_sweep_is_byte_identical_to_the_process_pool(reference, ray_instance, tmp_path):
    assert main([*SWEEP, "--ray", "auto", "--out", str(tmp_path)]) == 0
    info = json.loads((tmp_path / "run_info.json").read_text())
    assert info["executor"].startswith("ray auto, 2 CPUs")
    assert len(info["stages"][0]["ran"]) == N_UNITS
    for name in ("summary.json", "factored_sets.json"):
        assert (tmp_path / name).read_bytes() == (reference / name).read_bytes()
    assert ray_instance.is_initialized()  # an instance the caller started is left running


def test_ray_local_starts_its_own_instance_from_the_command_line(reference, tmp_path):
    """`--ray local` as a user types it: a private two-CPU instance, started and shut down by the run."""
    env = {k: v for k, v in os.environ.items() if k != "RAY_ADDRESS"}  # never join the fixture's instance
    command = [sys.executable, "-m", "factored_skills.cli", *SWEEP, "--ray", "local", "--workers", "2"]
    done = subprocess.run(
        [*command, "--out", str(tmp_path)], capture_output=True, text=True, env=env, timeout=600
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert json.loads((tmp_path / "run_info.json").read_text())["executor"] == "ray local, 2 CPUs"
    assert (tmp_path / "summary.json").read_bytes() == (reference / "summary.json").read_bytes()
