"""Shared by the sweep tests: a small grid sweep and its uninterrupted reference run."""

from __future__ import annotations

from pathlib import Path

import pytest

from factored_skills.cli import main
from factoring import methods as registry

# 3 seeds x (1 transfer + one unit per method the registry evaluates once per seed), a few hundred ms each.
SWEEP = ["grid", "initial", "--seeds", "3", "--train-domains", "2", "--test-domains", "1", "--episodes", "60"]
N_UNITS = 3 * (1 + len(registry.applicable(registry.once())))


@pytest.fixture(scope="session")
def reference(tmp_path_factory) -> Path:
    """The sweep run uninterrupted in this process, one worker."""
    out = tmp_path_factory.mktemp("reference")
    assert main([*SWEEP, "--workers", "1", "--out", str(out)]) == 0
    return out


PRECIOUS = "precious\n"


@pytest.fixture
def planted_probe(tmp_path) -> tuple[Path, Path]:
    """``(precious, out)``: an existing ``--out`` folder whose write probe ``.write-test`` is planted as a
    symbolic link to a file outside it holding :data:`PRECIOUS` (a probe must never write through it)."""
    precious = tmp_path / "precious"
    precious.write_text(PRECIOUS)
    out = tmp_path / "out"
    out.mkdir()
    (out / ".write-test").symlink_to(precious)
    return precious, out
