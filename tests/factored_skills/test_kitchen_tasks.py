"""`factored-skills kitchen run --task NAME`: layouts hosting the task, validation kept apart, bad input refused."""

from __future__ import annotations

from dataclasses import replace

import pytest

from factored_skills.experiments.kitchen.layouts import (
    layout_record,
    seed_design,
    task_pools,
    validation_count,
)
from factored_skills.experiments.kitchen.report import task_config
from factored_skills.experiments.kitchen.settings import KitchenArgs, tree_variables
from kitchen_sim.tasks import TASKS
from scenes.kitchen_dataset import kitchen_task_split, kitchen_task_splits
from tests.factored_skills.test_bad_input import fails_cleanly

SMALL = ["--seeds", "1", "--workers", "1"]


def test_the_pan_task_keeps_the_dissertation_pools():
    pools = task_pools("PanToStove")
    assert pools["training"] == [f"train/{i}" for i in range(16)]
    assert pools["validation"] == [f"train/{i}" for i in range(16, 20)]
    assert pools["test"] == [f"test/{i}" for i in range(10)]


@pytest.mark.parametrize("task", list(TASKS))
def test_every_task_draws_only_hosting_layouts_and_never_tests_on_validation(task):
    split = kitchen_task_split(task)
    hosting_train = {f"train/{i}" for i in split["train"]}
    hosting_test = {f"test/{i}" for i in split["test"]}
    pools = task_pools(task)
    assert len(pools["validation"]) == validation_count(len(split["train"])) >= 1
    assert set(pools["training"]) | set(pools["validation"]) == hosting_train
    assert not set(pools["validation"]) & (set(pools["training"]) | set(pools["test"]))
    args = KitchenArgs(task=task, train_layouts=len(pools["training"]), test_layouts=len(pools["test"]))
    for seed in range(5):
        design = seed_design(args, seed)
        assert set(design.train_refs) == set(pools["training"])
        assert set(design.test_refs) <= hosting_test
        assert not set(design.test_refs) & set(pools["validation"])
        held = seed_design(replace(args, split="validation", test_layouts=len(pools["validation"])), seed)
        assert set(held.test_refs) == set(pools["validation"]) and not set(held.train_refs) & set(
            held.test_refs
        )


def test_validation_rule_is_about_a_fifth_at_least_one():
    assert [validation_count(n) for n in (2, 4, 7, 11, 20)] == [1, 1, 1, 2, 4]


@pytest.mark.parametrize("task", ["MugToSink", "AppleInFridge"])
def test_the_manifest_records_the_task_its_pools_and_excluded_layouts(task):
    record = layout_record(KitchenArgs(task=task))
    assert record["training_task"] == record["evaluated_task"] == task
    entry = record["tasks"][task]
    assert entry["excluded"] == kitchen_task_splits()[task]["excluded"]
    assert not set(record["validation"]) & set(record["test"])
    assert not set(entry["excluded"]) & (
        set(record["training"]) | set(record["validation"]) | set(record["test"])
    )


def test_unknown_task_is_one_error_line(tmp_path, capsys):
    argv = ["kitchen", "run", "--task", "EggInPan", *SMALL, "--out", str(tmp_path / "o")]
    fails_cleanly(argv, "--task must be one of", capsys, tmp_path)
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    "flags, message",
    [
        (["--task", "MugToSink", "--train-layouts", "7"], "1..6 (training kitchens hosting MugToSink)"),
        (["--task", "BreadToToaster", "--test-layouts", "4"], "1..3 (test kitchens hosting BreadToToaster)"),
        (["--task", "AppleInFridge", "--test-layouts", "2"], "1..1 (test kitchens hosting AppleInFridge)"),
        (
            ["--task", "MugToSink", "--split", "validation", "--test-layouts", "2"],
            "1..1 (validation kitchens",
        ),
    ],
)
def test_too_many_layouts_for_the_task_is_one_error_line(flags, message, tmp_path, capsys):
    out = tmp_path / "o"
    fails_cleanly(["kitchen", "run", *flags, *SMALL, "--out", str(out)], message, capsys, tmp_path)
    assert not out.exists()


def test_the_default_task_is_left_out_of_the_summary_args_and_others_kept():
    assert "task" not in task_config(KitchenArgs())
    assert task_config(KitchenArgs(task="MugToSink"))["task"] == "MugToSink"


def test_tree_variables_name_the_tasks_object_and_target():
    names = ("Pan.isPickedUp", "Pan.visible", "Pan.bearing", "StoveBurner_1.visible", "StoveBurner_2.visible")
    assert tree_variables("PanToStove", names) == tuple(
        "Pan.isPickedUp Pan.visible Pan.bearing StoveBurner_1.visible".split()
    )
    mugs = ("Mug_1.visible", "Mug_2.visible", "Mug_1.isPickedUp", "Mug_1.bearing", "Sink.visible")
    assert tree_variables("MugToSink", mugs) == tuple(
        "Mug_1.isPickedUp Mug_1.visible Mug_1.bearing Sink.visible".split()
    )


def test_a_task_with_its_own_receptacle_is_filmed_in_the_goal_state(tmp_path):
    """The film's world must hold the task's receptacles: the mug in the sink needs the Sink built."""
    import numpy as np

    from factored_skills.experiments.kitchen.rollout import Rollout, film_rollout
    from kitchen_sim.domain import KitchenDomain
    from scenes.kitchen_dataset import load_kitchen_layout

    layout = load_kitchen_layout("train/0")
    domain = KitchenDomain.from_layout(layout, name="train/0", task="MugToSink")
    goal = int(np.flatnonzero(domain.tables.success)[0])
    rollout = Rollout([domain.start, goal], [0], ["placeMug"], 100.0, True, 0)
    written = film_rollout(layout, domain, rollout, tmp_path, size=32)
    assert written["frames"] == 2 and (tmp_path / "agent_001.png").exists()
