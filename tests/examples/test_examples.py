"""Every script in ``examples/`` runs, as a user runs it (a fresh Python process), on a tiny budget.

The scripts are documentation that executes: each test runs one with small arguments and checks the
lines a reader is told to look for, so an API change that breaks an example fails here.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from factored_skills.cli import main
from tests.factored_skills.test_kitchen_transfer import TINY as KITCHEN_TINY

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def run_example(name: str, *args: str) -> str:
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / name), *args],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stderr == "", done.stderr[-3000:]
    return done.stdout


def test_every_example_has_a_test():
    tested = {
        "kitchen_q_learning.py",
        "validate_layouts.py",
        "transfer_to_my_kitchen.py",
        "grid_envs.py",
        "add_a_method.py",
    }
    assert {p.name for p in EXAMPLES.glob("*.py")} == tested


def test_kitchen_q_learning_trains_on_the_train_split_and_evaluates_on_the_test_split():
    out = run_example(
        "kitchen_q_learning.py", "--train-layouts", "1", "--test-layouts", "1", "--episodes", "4",
        "--max-steps", "40", "--starts", "2",
    )  # fmt: skip
    assert "trained on train/0: 4 episodes" in out
    for row in ("train split (learned)", "test split (held out)", "test split, random policy"):
        assert row in out


def test_validate_layouts_shows_a_one_line_error_per_mistake(tmp_path):
    out = run_example("validate_layouts.py", "--out", str(tmp_path))
    lines = out.splitlines()
    assert sum("valid grid layout" in line for line in lines) == 1
    assert sum("valid kitchen layout" in line for line in lines) == 1
    errors = [line for line in lines if "Error: " in line]
    assert len(errors) == 9 and not any("unexpectedly" in line for line in lines)
    assert any("UnsolvableLayoutError" in line and "can never be opened" in line for line in errors)


def test_validate_layouts_checks_the_user_s_files(tmp_path):
    run_example("validate_layouts.py", "--out", str(tmp_path))
    assert "valid grid layout" in run_example("validate_layouts.py", "--grid", str(tmp_path / "my_grid.json"))
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / "validate_layouts.py"), "--kitchen", str(tmp_path / "broken-my_kitchen-no-agent.json")],
        capture_output=True, text=True, timeout=120, check=False,
    )  # fmt: skip
    assert done.returncode == 1 and "missing field 'agent'" in done.stdout


@pytest.fixture(scope="module")
def kitchen_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("kitchen-run")
    assert main(["kitchen", "run", *KITCHEN_TINY, "--quiet", "--out", str(out)]) == 0
    return out


def test_transfer_to_my_kitchen_uses_a_finished_run(kitchen_run, tmp_path):
    out = run_example(
        "transfer_to_my_kitchen.py", "--run", str(kitchen_run), "--starts", "1", "--episodes", "5"
    )
    assert "phi(pickupPan) = {" in out and "phi(placePan) = {" in out
    assert "factored options" in out and "no options" in out and "gain of factored over no options" in out
    assert "'gamma': 0.9, 'alpha': 0.1, 'epsilon': 0.1, 'n_episodes': 5, 'max_steps': 500" in out


def test_transfer_to_my_kitchen_takes_a_layout_file(kitchen_run, tmp_path):
    run_example("validate_layouts.py", "--out", str(tmp_path))
    out = run_example(
        "transfer_to_my_kitchen.py", "--run", str(kitchen_run), "--layout", str(tmp_path / "my_kitchen.json"),
        "--starts", "1", "--episodes", "3", "--after", "1",
    )  # fmt: skip
    assert "phi after 1 training kitchens" in out and "KitchenDomain('test/00'" in out


def test_grid_envs_makes_steps_and_renders_every_id(tmp_path):
    import minigrid_like

    out = run_example("grid_envs.py", "--steps", "5", "--out", str(tmp_path))
    for env_id in minigrid_like.ENV_IDS:
        assert env_id in out
    assert sorted(p.name for p in tmp_path.glob("*.png")) == sorted(
        f"{i.split('/')[-1]}.png" for i in minigrid_like.ENV_IDS
    )


def test_a_method_added_from_a_script_reaches_the_table_and_the_glossary(tmp_path):
    out = run_example("add_a_method.py", "--out", str(tmp_path / "run"), "--episodes", "15")
    assert "empty_phi: total reward after 2 tasks" in out
    assert "glossary: φ = no variable, for every option" in out
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert set(summary["methods"]["empty_phi"]) == {"1", "2"}  # a fixed-φ method, repeated under every n
