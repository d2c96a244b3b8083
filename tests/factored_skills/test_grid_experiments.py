"""Smoke tests: every grid experiment end to end on a tiny budget, plus bad input and determinism."""

from __future__ import annotations

import json

import numpy as np
import pytest

from factored_skills.cli import main
from factoring.methods import HISTORY_CONTROLS, METHODS, applicable
from tests.factored_skills.test_bad_input import help_text, refuses_a_file_as_out

TINY = "--seeds 1 --train-domains 2 --test-domains 1 --episodes 15 --max-steps 80".split()
#: Every compared method of the registry that needs no hand-given frame: each experiment's table holds
#: them all; the portable readings add the hand-frame control.
ONCE = [m.name for m in applicable(METHODS)]
FRAMED = [m.name for m in applicable(METHODS, ("hand_frame",))]
MATCHED = [m.name for m in HISTORY_CONTROLS]
METRICS = {"total_reward", "jumpstart", "asymptotic", "transfer_ratio", "time_to_threshold"}


def run(tmp_path, command, *extra):
    out = tmp_path / command
    code = main(["grid", command, *TINY, "--workers", "1", "--out", str(out), *extra])
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())
    return out, summary


def check_summary(summary, methods):
    assert summary["n_tasks"] == [1, 2]
    assert set(summary["methods"]) == set(methods)
    for per_n in summary["methods"].values():
        assert set(per_n) == {"1", "2"}
        for metrics in per_n.values():
            assert METRICS <= set(metrics)
            assert set(metrics["total_reward"]) == {"mean", "std", "ci95"}


def test_initial_end_to_end(tmp_path, capsys):
    out, summary = run(tmp_path, "initial")
    check_summary(summary, ["factored", *ONCE, *MATCHED])
    for finding in (
        "learned_phi_beats_random_phi",
        "learned_phi_beats_all_variables",
        "gap_closed_to_oracle",
    ):
        assert finding in summary["findings"]
    names = {p.name for p in out.iterdir()}
    assert {
        "summary.json",
        "curves.npz",
        "factored_sets.json",
        "learning_curves.png",
        "learning_curves_all.png",
        "total_reward_vs_tasks.png",
    } <= names
    assert not any(name.startswith("tree_") for name in names)  # the default G-test learner grows no trees
    curves = np.load(out / "curves.npz")
    assert curves["factored"].shape == (1, 2, 15) and curves["none"].shape == (1, 15)
    printed = capsys.readouterr().out
    assert "phi(get" in printed and "phi(open" in printed
    assert "findings" in summary and "factored_sets" in summary


def test_initial_with_the_dissertations_trees_draws_them(tmp_path):
    out, summary = run(tmp_path, "initial", "--phi-learner", "cart")
    assert summary["args"]["phi_learner"] == "cart"
    names = {p.name for p in out.iterdir()}
    assert sum(name.startswith("tree_has") for name in names) == 2  # after 1 and after 2 domains


def test_grouping_end_to_end(tmp_path):
    out, summary = run(tmp_path, "grouping", "--view-size", "3")
    matched = [f"{m} {t}" for t in ("t=1", "t=50%") for m in MATCHED]
    check_summary(summary, ["factored t=1", "factored t=50%", *ONCE, *matched])
    assert set(summary["findings"]["learned_phi_controls"]) == {"t=1", "t=50%"}
    for name in ("learning_curves_t1.png", "learning_curves_half.png", "grouping_comparison.png"):
        assert (out / name).stat().st_size > 0
    sets = json.loads((out / "factored_sets.json").read_text())
    phi = sets["factored t=1"]["0"]["after_tasks"]["1"]
    # t = 1 grouping: any vision cell in phi brings all 9 of a 3x3 view.
    for names in phi.values():
        cells = [n for n in names if n.startswith("v") and n[1:].isdigit()]
        assert len(cells) in (0, 9)


def test_grouping_with_portable_options(tmp_path):
    out, summary = run(
        tmp_path,
        "grouping",
        "--options",
        "portable",
        "--mapping",
        "role",
        "--explore",
        "own",
        "--initiation",
        "classifier",
    )
    assert summary["args"]["options"] == "portable" and summary["args"]["mapping"] == "role"
    assert "hand_frame" in summary["methods"] and set(ONCE) < set(FRAMED) <= set(summary["methods"])
    hand = summary["findings"]["learned_phi_vs_hand_frame"]
    assert set(hand) >= {"t=1", "t=50%", "reproduced", "role", "p_holm"}  # declared, Holm-adjusted
    assert set(hand["t=1"]) >= {"after_1_task", "after_2_tasks"}
    assert (
        summary["args"]["initiation"] == "classifier" and "egocentric" not in summary["args"]
    )  # default: unrecorded
    sets = json.loads((out / "factored_sets.json").read_text())
    phi = sets["factored t=1"]["0"]["after_tasks"]["1"]
    assert any(name.endswith("Cell") for names in phi.values() for name in names)


def test_default_reading_records_no_portable_settings_and_has_no_hand_frame(tmp_path):
    _, summary = run(tmp_path, "grouping", "--view-size", "3")
    assert not {"options", "egocentric", "initiation", "mapping", "explore"} & set(summary["args"])
    # no frame in this reading: the hand-frame control and its finding are absent, not empty
    assert "hand_frame" not in summary["methods"] and "learned_phi_vs_hand_frame" not in summary["findings"]
    for per in summary["findings"]["learned_phi_controls"].values():
        assert "learned_phi_vs_hand_frame" not in per


def test_gridsize_end_to_end(tmp_path):
    out, summary = run(tmp_path, "gridsize")
    per_view = ["factored"] + [m for m in ONCE + MATCHED if m not in ("perfect", "none")]
    methods = ["perfect", "none"] + [f"{m} {k}x{k}" for k in (3, 5, 7) for m in per_view]
    check_summary(summary, methods)
    assert (out / "total_reward_vs_tasks.png").exists()
    best = summary["findings"]["five_by_five_transfers_best"]
    n_max = str(summary["n_tasks"][-1])
    auc = {k: summary["methods"][f"factored {k}x{k}"][n_max]["total_reward"]["mean"] for k in (3, 5, 7)}
    assert best["best_after_all_tasks"] == "{0}x{0}".format(max(auc, key=auc.get))  # the table's own best
    for k in (3, 7):  # each claim is the table's difference of means, and the verdict is theirs together
        assert best[f"5x5_minus_{k}x{k}_after_all_tasks"]["difference"] == pytest.approx(auc[5] - auc[k])
    claims = [v for key, v in best.items() if key.startswith("5x5_minus_")]
    assert len(claims) == 4 and best["reproduced"] == all(c["reproduced"] for c in claims)


def test_results_do_not_depend_on_the_number_of_workers(tmp_path):
    common = [
        "grid",
        "initial",
        "--seeds",
        "2",
        "--train-domains",
        "2",
        "--test-domains",
        "1",
        "--episodes",
        "10",
    ]
    assert main([*common, "--workers", "1", "--out", str(tmp_path / "one")]) == 0
    assert main([*common, "--workers", "2", "--out", str(tmp_path / "two")]) == 0
    one, two = np.load(tmp_path / "one" / "curves.npz"), np.load(tmp_path / "two" / "curves.npz")
    for key in ("factored", "perfect", "none", "unfactored"):
        np.testing.assert_array_equal(one[key], two[key])


def test_out_must_be_a_directory(tmp_path, capsys):
    refuses_a_file_as_out(["grid", "grouping", *TINY], tmp_path, capsys)


@pytest.mark.parametrize("command", ["initial", "grouping", "gridsize"])
def test_help_lists_every_field_with_its_docstring(command, capsys):
    text = help_text(["grid", command], capsys)
    assert "--preset" in text and "--seeds" in text and "number of seeds" in text
