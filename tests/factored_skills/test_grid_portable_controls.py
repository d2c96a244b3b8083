"""Under the grid's portable options every control matched to the learned φ runs, through the learned φ's
own machinery: a control given the learned φ itself reproduces the factored curve exactly."""

from __future__ import annotations

import numpy as np

from factored_skills.cli import main
from factoring import methods as registry
from factoring.methods import HISTORY_CONTROLS
from tests.factored_skills.learned_again import LearnedAgain

SMALL = "--seeds 1 --train-domains 2 --test-domains 1 --episodes 30 --max-steps 300".split()
PORTABLE = ["--options", "portable", "--mapping", "role", "--explore", "own"]


def test_matched_controls_run_under_portable_options_and_share_the_learned_machinery(tmp_path):
    registry.register(LearnedAgain())
    try:
        out = tmp_path / "grouping"
        argv = ["grid", "grouping", *SMALL, *PORTABLE, "--workers", "1", "--quiet", "--out", str(out)]
        assert main(argv) == 0
    finally:
        registry.unregister("learned_again")
    curves = np.load(out / "curves.npz")
    for threshold, key in (("t=1", "factored_t1"), ("t=50%", "factored_half")):
        for control in HISTORY_CONTROLS:
            assert curves[f"{control.name} {threshold}"].shape == curves[key].shape
        assert np.array_equal(curves[f"learned_again {threshold}"], curves[key])
    assert np.unique(curves["factored_t1"]).size > 1  # a curve that learns something, not a constant
