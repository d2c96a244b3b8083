"""`factored-skills kitchen cross-task`: skills factored on one task, carried to another by a learned binding."""

from __future__ import annotations

import json

import pytest

from factored_skills.cli import main
from factored_skills.experiments.kitchen.layouts import task_pools
from factoring.methods import HISTORY_CONTROLS, METHODS
from tests.factored_skills.test_bad_input import fails_cleanly
from tests.factored_skills.test_kitchen_transfer import TINY

TINY_CROSS = [*TINY, "--source", "PanToStove", "--target", "MugToSink"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cross-task")
    assert main(["kitchen", "cross-task", *TINY_CROSS, "--out", str(out)]) == 0
    return out


def test_a_tiny_budget_run_learns_on_the_source_and_tests_on_the_target(run):
    summary = json.loads((run / "summary.json").read_text())
    assert summary["experiment"] == "kitchen cross-task"
    assert summary["args"]["source"] == "PanToStove" and summary["args"]["target"] == "MugToSink"
    assert summary["binding"]["options"] == {"pickupPan": "pickupMug", "placePan": "placeMug"}  # learned
    assert (
        summary["binding"]["classes"]["Pan"] == "Mug"
        and summary["binding"]["classes"]["StoveBurner"] == "Sink"
    )
    units = [unit for entry in summary["bindings"] for unit in entry["units"]]  # every test kitchen, once
    assert "0/0" in units and len(units) == len(set(units))
    assert summary["bindings"][0]["binding"] == summary["binding"]
    assert set(summary["methods"]) == {"factored", *(m.name for m in METHODS + HISTORY_CONTROLS)}
    assert "pickupPan" in summary["factored_sets"]["2"]  # phi is learned on the source's skills
    carried = set(summary["stuck"]["2"]) | {o.split(":")[0] for o in summary["skipped_test_options"]["2"]}
    assert carried and carried <= {"pickupMug", "placeMug"}  # and run as the target's
    for metrics in summary["methods"]["factored"].values():
        assert set(metrics["total_reward"]) == {"mean", "std", "ci95"}
    design = json.loads((run / "factored_sets.json").read_text())["0"]
    assert set(design["train_layouts"]) <= set(task_pools("PanToStove")["training"])
    assert set(design["test_layouts"]) <= set(task_pools("MugToSink")["test"])


def test_the_manifest_records_both_tasks_and_keeps_validation_out_of_test(run):
    layouts = json.loads((run / "manifest.json").read_text())["layouts"]
    assert layouts["training_task"] == "PanToStove" and layouts["evaluated_task"] == "MugToSink"
    assert set(layouts["tasks"]) == {"PanToStove", "MugToSink"}
    assert not set(layouts["validation"]) & set(layouts["test"])
    assert layouts["test"] == task_pools("MugToSink")["test"]


@pytest.mark.parametrize(
    "flags, message",
    [
        (["--source", "MugToSink", "--target", "MugToSink"], "--source and --target are both MugToSink"),
        (["--target", "AppleInFridge", "--test-layouts", "2"], "1..1 (test kitchens hosting AppleInFridge)"),
        (
            ["--source", "BreadToToaster", "--train-layouts", "4"],
            "1..3 (training kitchens hosting BreadToToaster)",
        ),
        (["--target", "Omelette"], "--target must be one of"),
        (["--variables", "instance"], "use --variables lifted (learned binding) or --policy-inputs phi"),
        (["--variables", "objects"], "--variables must be one of"),
    ],
)
def test_bad_tasks_and_counts_are_one_error_line(flags, message, tmp_path, capsys):
    out = tmp_path / "o"
    fails_cleanly(
        ["kitchen", "cross-task", *flags, "--seeds", "1", "--out", str(out)], message, capsys, tmp_path
    )
    assert not out.exists()
