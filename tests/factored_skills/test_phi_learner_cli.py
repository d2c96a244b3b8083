"""`--phi-learner cmi` end to end: the grid learning loop runs with the CMI φ learner and records it;
runs at a block's default learner record nothing new (their summary's args are what they always were),
except grid initial, whose default changed to the learner validation chose and is always recorded."""

from __future__ import annotations

import json

import pytest

from factored_skills.cli import main
from factored_skills.experiments.args import config_of
from factored_skills.experiments.grid.initial import InitialArgs
from factored_skills.experiments.tree_args import GridTreeArgs, KitchenTreeArgs
from factoring.factorer import OptionFactorer
from factoring.phi_learners.cmi import CMIFactorer
from tests.factored_skills.test_bad_input import fails_cleanly

TINY = "grid initial --seeds 1 --train-domains 2 --test-domains 1 --episodes 20 --workers 1 --quiet".split()


def test_grid_initial_runs_with_the_cmi_learner_and_records_it(tmp_path):
    out = tmp_path / "cmi"
    assert main([*TINY, "--phi-learner", "cmi", "--phi-alpha", "0.05", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["args"]["phi_learner"] == "cmi" and summary["args"]["phi_alpha"] == 0.05
    assert "phi_max_parents" not in summary["args"]  # at its default: not recorded
    scores = summary["phi_recovery"]["algorithm_1"]["2"]["mean_over_options"]["relevant"]
    assert 0.0 <= scores["f1"]["mean"] <= 1.0
    phi = json.loads((out / "factored_sets.json").read_text())
    assert phi  # φ of every option per seed and task count was written
    assert not list(out.glob("tree_*.png"))  # no trees to draw


@pytest.mark.parametrize("block", [GridTreeArgs, KitchenTreeArgs])
def test_the_default_learner_records_no_new_setting(block):
    args = block()
    assert not {"phi_learner", "phi_alpha", "phi_max_parents"} & set(config_of(args))
    assert isinstance(args.factorer(0), OptionFactorer)
    chosen = block(phi_learner="cmi", phi_max_parents=2).factorer(0)
    assert isinstance(chosen, CMIFactorer) and chosen.max_parents == 2
    assert config_of(block(phi_learner="cmi"))["phi_learner"] == "cmi"


def test_grid_initial_learns_with_the_cmi_learner_by_default_and_always_records_it():
    """Validation chose the G-test learner for grid initial: its default, recorded (a changed default), so
    a run before the change never reads as one with it; the dissertation's trees stay one flag away."""
    args = InitialArgs()
    assert isinstance(args.factorer(0), CMIFactorer)
    assert config_of(args)["phi_learner"] == "cmi"
    assert not {"phi_alpha", "phi_max_parents"} & set(config_of(args))
    trees = InitialArgs(phi_learner="cart")
    assert isinstance(trees.factorer(0), OptionFactorer) and config_of(trees)["phi_learner"] == "cart"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--phi-learner", "lasso"], "--phi-learner must be one of"),
        (["--phi-learner", "cart", "--phi-alpha", "0.05"], "--phi-alpha applies to --phi-learner cmi only"),
        (["--phi-learner", "cmi", "--phi-max-parents", "9"], "--phi-max-parents must be in 0..8"),
        (["--phi-learner", "cmi", "--phi-alpha", "0.9"], "--phi-alpha must be in"),
    ],
)
def test_bad_phi_learner_settings_are_one_line(tmp_path, capsys, argv, message):
    fails_cleanly([*TINY, *argv, "--out", str(tmp_path / "o")], message, capsys)
