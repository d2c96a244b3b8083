"""Scientific results pinned at small budgets: what any correct implementation must show.

- The ground truth's φ (oracle) does at least as well as the learned φ, which does better than no options
  (grid initial, 5 seeds, deterministic domains, in the mean over seeds).
- "Approaches optimal" flips with its input: factored options as good as perfect close the gap, factored
  options no better than none do not (the finding as grid initial computes it, on constructed curves).

φ recovered exactly on tiny deterministic domains is pinned where the learner is:
``tests/factoring/phi_learners/test_cmi.py`` (corridors and grid layouts whose log covers the states).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from factored_skills.cli import main
from factored_skills.experiments.grid.initial import APPROACH_THRESHOLD
from factoring.statistics import gap_claim

SMALL = ["--seeds", "5", "--train-domains", "2", "--test-domains", "1", "--episodes", "60"]


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("initial")
    argv = ["grid", "initial", *SMALL, "--phi-learner", "cmi", "--workers", "1", "--quiet", "--out", str(out)]
    assert main(argv) == 0
    return json.loads((out / "summary.json").read_text()), np.load(out / "curves.npz")


def test_oracle_at_least_learned_and_learned_above_none(small_run):
    summary, curves = small_run
    oracle, none = curves["oracle"].sum(axis=-1), curves["none"].sum(axis=-1)  # (seeds,)
    learned = curves["factored"].sum(axis=-1)  # (seeds, tasks)
    # in the mean over seeds (one seed's learning run may be luckier with a learned phi than the oracle's)
    assert np.all(oracle.mean() >= learned.mean(axis=0)), "the ground truth's phi is beaten by a learned one"
    assert np.all(learned.mean(axis=0) > none.mean()), "the learned phi is no better than no options"
    finding = summary["findings"]["factored_beats_none_after_1_task"]
    assert finding["difference"] == pytest.approx(learned[:, 0].mean() - none.mean())
    assert finding["difference"] > 0 and finding["role"] == "exploratory"  # not the primary reading


def test_approaches_optimal_flips_with_its_input():
    rng = np.random.default_rng(11)
    none = rng.normal(-30_000.0, 500.0, 8)
    perfect = rng.normal(-6_000.0, 500.0, 8)
    near = perfect - rng.uniform(0.0, 300.0, 8)  # within 1.3 % of the gap of perfect
    half = none + 0.5 * (perfect - none)
    assert gap_claim(near, none, perfect, APPROACH_THRESHOLD)["reproduced"]
    assert not gap_claim(half, none, perfect, APPROACH_THRESHOLD)["reproduced"]
    assert not gap_claim(none, none, perfect, APPROACH_THRESHOLD)["reproduced"]
    closed = gap_claim(half, none, perfect, APPROACH_THRESHOLD)["gap_closed"]
    assert closed == pytest.approx(0.5)


def test_the_run_judges_approaching_optimal_as_gap_closed(small_run):
    summary, curves = small_run
    finding = summary["findings"]["factored_approaches_perfect_by_2_tasks"]
    learned = curves["factored"][:, -1].sum(axis=-1)
    none, perfect = curves["none"].sum(axis=-1), curves["perfect"].sum(axis=-1)
    expected = gap_claim(learned, none, perfect, APPROACH_THRESHOLD)
    assert finding["to_perfect"]["difference"] == pytest.approx(expected["difference"])
    assert finding["to_perfect"]["gap_closed"] == pytest.approx(
        (learned.mean() - none.mean()) / (perfect.mean() - none.mean())
    )
    assert finding["reproduced_unadjusted"] == (
        finding["to_perfect"]["reproduced"] and finding["to_oracle"]["reproduced"]
    )
