"""The learned_phi_vs_hand_frame finding: it follows its input (it flips when the input flips), it is
declared where a hand-given frame exists, and it is left out where the control did not run."""

from __future__ import annotations

import dataclasses

import numpy as np

from factored_skills.experiments.grid import gridsize, grouping
from factored_skills.experiments.grid.arguments import GRID_PRESETS, GroupingArgs
from factored_skills.experiments.kitchen import run as kitchen_run
from factored_skills.experiments.phi_controls import control_findings, per_setting_finding
from factored_skills.experiments.primary import declare, primary_args

RNG = np.random.default_rng(7)
LEARNED = RNG.normal(-50_000.0, 2_000.0, (20, 6))  # per seed, after 1..6 tasks


def hand_frame_finding(shift: float) -> dict:
    """The finding when the hand frame's per-seed totals are the learned ones moved by ``shift``."""
    hand = LEARNED[:, 0] + shift + RNG.normal(0.0, 500.0, 20)
    return control_findings(LEARNED, {"hand_frame": hand})["learned_phi_vs_hand_frame"]


def test_the_finding_flips_when_its_input_flips():
    above, below = hand_frame_finding(-5_000.0), hand_frame_finding(+5_000.0)
    assert above["reproduced"] and not below["reproduced"]
    assert set(above) >= {"after_1_task", "after_6_tasks", "claim"}
    assert above["after_6_tasks"]["difference"] > 0 > below["after_6_tasks"]["difference"]


def test_the_finding_is_absent_where_the_control_did_not_run():
    assert "learned_phi_vs_hand_frame" not in control_findings(LEARNED, {"none": LEARNED[:, 0]})
    controls = {"t=1": control_findings(LEARNED, {}), "t=50%": control_findings(LEARNED, {})}
    assert per_setting_finding(controls, "learned_phi_vs_hand_frame") is None


def test_per_setting_it_holds_only_when_it_holds_in_every_setting():
    good = control_findings(LEARNED, {"hand_frame": LEARNED[:, 0] - 5_000.0})
    bad = control_findings(LEARNED, {"hand_frame": LEARNED[:, 0] + 5_000.0})
    both = per_setting_finding({"t=1": good, "t=50%": good}, "learned_phi_vs_hand_frame")
    mixed = per_setting_finding({"t=1": good, "t=50%": bad}, "learned_phi_vs_hand_frame")
    assert both["reproduced"] and not mixed["reproduced"]
    assert set(mixed) == {"reproduced", "t=1", "t=50%"}


def test_it_is_declared_where_a_frame_exists_at_a_reading_that_has_the_frame():
    for module in (grouping, gridsize, kitchen_run):
        names = [p.name for p in module.PRIMARY]
        assert "learned_phi_vs_hand_frame" in names, module.__name__
    declared = next(p for p in gridsize.PRIMARY if p.name == "learned_phi_vs_hand_frame")
    wanted = primary_args(gridsize.EXPERIMENT.args, GRID_PRESETS, declared, gridsize.EXPERIMENT.chosen)
    assert wanted.options == "portable"  # gridsize's own primary reading has no frame: the finding's has
    chosen = primary_args(GroupingArgs, GRID_PRESETS, grouping.PRIMARY[-1], grouping.CHOSEN)
    assert chosen.options == "portable"


def test_declared_it_joins_the_holm_family_and_is_primary_at_its_reading():
    found = {
        "learned_phi_vs_hand_frame": per_setting_finding(
            {"t=1": control_findings(LEARNED, {"hand_frame": LEARNED[:, 0] - 5_000.0})},
            "learned_phi_vs_hand_frame",
        )
    }
    args = dataclasses.replace(GroupingArgs(), **grouping.CHOSEN)
    labelled = declare(grouping.PRIMARY, args, GRID_PRESETS, found, grouping.CHOSEN)
    entry = labelled["learned_phi_vs_hand_frame"]
    assert entry["role"] == "primary" and entry["family"] == 1 and entry["verdict"] == "yes"
    quick = dataclasses.replace(args, **GRID_PRESETS["quick"])
    assert (
        declare(grouping.PRIMARY, quick, GRID_PRESETS, found, grouping.CHOSEN)["learned_phi_vs_hand_frame"][
            "role"
        ]
        == "exploratory"
    )
