"""The validation split: recorded in the manifest, never trained on, never among the test layouts."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from factored_skills.cli import main
from factored_skills.experiments.grid.initial import InitialArgs
from factored_skills.experiments.grid.layouts import draw_layouts
from factored_skills.experiments.kitchen.layouts import seed_design
from factored_skills.experiments.kitchen.settings import KitchenArgs
from scenes.grid_sampler import sample_suite

GRID = ["grid", "initial", "--seeds", "1", "--train-domains", "1", "--test-domains", "1", "--episodes", "5"]


@pytest.mark.parametrize("split", ["test", "validation"])
def test_the_grid_manifest_records_disjoint_layouts(tmp_path, split):
    assert main([*GRID, "--split", split, "--workers", "1", "--out", str(tmp_path)]) == 0
    layouts = json.loads((tmp_path / "manifest.json").read_text())["layouts"]
    assert layouts["evaluated_on"] == split
    assert len(layouts["validation"]) == 10 and len(layouts["training"]) == 40
    assert not set(layouts["validation"]) & (set(layouts["training"]) | set(layouts["test"]))
    # Validation layouts are distinct grids from every test layout, not only distinct names.
    suite = sample_suite(0)
    validation = {suite.train[int(ref.split("/")[1])] for ref in layouts["validation"]}
    assert not validation & set(suite.test)


def test_no_seed_trains_on_a_validation_layout():
    suite = sample_suite(0)
    for seed in range(30):
        train, test = draw_layouts(0, seed, 40, 10, "validation")
        assert not set(train) & set(suite.validation_indices)
        assert set(test) <= set(suite.validation_indices)
        train, _ = draw_layouts(0, seed, 6, 5, "test")
        assert set(train) <= set(suite.fit_indices)


def test_kitchen_seeds_never_train_or_test_on_validation_kitchens():
    validation = {f"train/{i}" for i in range(16, 20)}
    for seed in range(20):
        design = seed_design(KitchenArgs(), seed)
        assert not set(design.train_refs) & validation and not set(design.test_refs) & validation
        held = seed_design(replace(KitchenArgs(), split="validation", train_layouts=16, test_layouts=4), seed)
        assert set(held.test_refs) == validation and not set(held.train_refs) & validation


def test_the_kitchen_manifest_records_disjoint_layouts():
    from factored_skills.experiments.kitchen.layouts import layout_record

    record = layout_record(KitchenArgs(split="validation"))
    assert record["validation"] == [f"train/{i}" for i in range(16, 20)]
    assert not set(record["validation"]) & (set(record["training"]) | set(record["test"]))


def test_the_validation_split_bounds_the_evaluation_layouts(capsys):
    assert main([*GRID, "--split", "validation", "--test-domains", "11", "--out", "unused"]) == 2
    assert "--test-domains must be in 1..10 for the validation split" in capsys.readouterr().err
    with pytest.raises(
        ValueError,
        match=r"--test-layouts in 1..4 \(validation kitchens hosting PanToStove\) for the validation split",
    ):
        seed_design(replace(KitchenArgs(), split="validation", test_layouts=5), 0)
    assert InitialArgs(split="validation").split == "validation"
