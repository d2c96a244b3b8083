"""Training, validation and test layouts from the user's files (``--train-domains PATH`` and kin).

Every flag is tried with a file, a folder, a bad file, an empty folder and a symbolic link; a resumed run
whose files changed is refused; a tiny grid run from folders records its files. Kitchen layout files are
checked without tabulating a kitchen (the hosting planner is stubbed where a refusal is the point).
"""

from __future__ import annotations

import json
import shutil
from dataclasses import replace
from pathlib import Path

import pytest

from factored_skills.cli import main
from factored_skills.experiments.args import config_of
from factored_skills.experiments.command_line import parse_args
from factored_skills.experiments.grid.initial import InitialArgs
from factored_skills.experiments.grid.layouts import draw_layouts, seed_layouts
from factored_skills.experiments.kitchen import layouts as kitchen_layouts
from factored_skills.experiments.kitchen.layouts import check_kitchen_files, seed_design
from factored_skills.experiments.kitchen.settings import PRESETS, KitchenArgs
from factored_skills.safe_io import input_files
from scenes.grid_files import load_layout, save_layout
from scenes.grid_sampler import suite_layout
from scenes.kitchen_dataset import kitchen_layout_path

GRID = ["grid", "initial", "--seeds", "1", "--episodes", "15", "--workers", "1"]
GRID_FLAGS = ["--train-domains", "--test-domains"]
KITCHEN_FLAGS = ["--train-layouts", "--test-layouts"]


@pytest.fixture
def grids(tmp_path) -> Path:
    """``grids/train`` (suite 3's training layouts 0 and 1, written as 01.json, 00.json) and ``grids/test``."""
    (tmp_path / "train").mkdir()
    (tmp_path / "test").mkdir()
    save_layout(suite_layout(3, "train", 1), tmp_path / "train" / "01.json")
    save_layout(suite_layout(3, "train", 0), tmp_path / "train" / "00.json")
    save_layout(suite_layout(3, "test", 0), tmp_path / "test" / "00.json")
    (tmp_path / "train" / "README.txt").write_text("not a layout: left alone\n")
    return tmp_path


@pytest.fixture
def kitchens(tmp_path) -> Path:
    """``kitchens/train`` (stored train/0, train/1) and ``kitchens/test`` (stored test/0)."""
    for split, indices in (("train", (0, 1)), ("test", (0,))):
        (tmp_path / split).mkdir()
        for i in indices:
            shutil.copy(kitchen_layout_path(split, i), tmp_path / split / f"{i:02d}.json")
    return tmp_path


def refused(argv: list[str], message: str, capsys, out: Path) -> None:
    """``argv`` exits 2 with one error line holding ``message`` and never creates ``out``."""
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error:") and "\n" not in err, err
    assert message in err, err
    assert not out.exists()


# -- listing: sorted, bounded, no links ---------------------------------------------------------------


def test_a_folder_lists_its_json_files_sorted_and_nothing_else(grids):
    assert [p.name for p in input_files(grids / "train", "--x")] == ["00.json", "01.json"]
    assert input_files(grids / "test" / "00.json", "--x") == (grids / "test" / "00.json",)


def test_a_folder_with_too_many_files_is_refused(tmp_path):
    for i in range(4):
        (tmp_path / f"{i}.json").write_text("{}")
    with pytest.raises(ValueError, match="holds more than 3 .json files"):
        input_files(tmp_path, "--x", limit=3)


def test_a_link_inside_a_folder_is_refused(grids):
    (grids / "train" / "02.json").symlink_to(grids / "test" / "00.json")
    with pytest.raises(ValueError, match="02.json: is a symbolic link, which is never followed"):
        input_files(grids / "train", "--x")


# -- grid ---------------------------------------------------------------------------------------------


def test_a_count_is_accepted_as_before():
    args, _ = parse_args(InitialArgs, ["--train-domains", "3", "--test-domains", "2"], "p", {"paper": {}})
    assert (args.train_domains, args.test_domains, args.n_train, args.n_test) == (3, 2, 3, 2)
    assert "layout_files" not in config_of(args) and "validation_layouts" not in config_of(args)
    assert seed_layouts(args, 4)[:2] == draw_layouts(0, 4, 3, 2)


@pytest.mark.parametrize("flag", GRID_FLAGS)
def test_grid_file_and_folder(flag, grids):
    folder = grids / ("train" if flag == "--train-domains" else "test")
    for value, expected in (
        (folder, sorted(folder.glob("*.json"))),
        (folder / "00.json", [folder / "00.json"]),
    ):
        args, _ = parse_args(InitialArgs, [flag, str(value)], "p", {"paper": {}})
        train_ids, test_ids, train, test = seed_layouts(args, 0)
        ids, layouts = (train_ids, train) if flag == "--train-domains" else (test_ids, test)
        assert ids == [str(p) for p in expected]
        assert [layout.to_json() for layout in layouts] == [load_layout(p).to_json() for p in expected]
        name = flag[2:].replace("-", "_")
        assert [entry["file"] for entry in config_of(args)["layout_files"][name]] == [
            str(p) for p in expected
        ]


@pytest.mark.parametrize("flag", GRID_FLAGS)
def test_grid_bad_file_empty_folder_and_link_are_refused(flag, grids, tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"width": 9}))
    refused([*GRID, flag, str(bad)], f"{flag} {bad}:", capsys, tmp_path / "out")
    (tmp_path / "empty").mkdir()
    refused(
        [*GRID, flag, str(tmp_path / "empty")], "the folder holds no .json files", capsys, tmp_path / "out"
    )
    refused([*GRID, flag, str(tmp_path / "nowhere")], "no such file or folder", capsys, tmp_path / "out")
    (tmp_path / "link.json").symlink_to(grids / "test" / "00.json")
    refused([*GRID, flag, str(tmp_path / "link.json")], "is a symbolic link", capsys, tmp_path / "out")


def test_a_test_layout_that_is_also_trained_on_is_refused(grids, tmp_path, capsys):
    argv = [*GRID, "--train-domains", str(grids / "test"), "--test-domains", str(grids / "test" / "00.json")]
    refused(argv, "is also a training layout", capsys, tmp_path / "out")


def test_validation_layouts_are_evaluated_with_split_validation(grids, tmp_path, capsys):
    argv = ["--split", "validation", "--validation-layouts", str(grids / "test")]
    args, _ = parse_args(InitialArgs, argv, "p", {"paper": {}})
    assert seed_layouts(args, 0)[1] == [str(grids / "test" / "00.json")] and args.n_test == 1
    refused(
        [*GRID, "--validation-layouts", str(tmp_path / "empty-or-missing")],
        "--validation-layouts",
        capsys,
        tmp_path / "out",
    )
    refused(
        [*GRID, "--split", "validation", "--test-domains", str(grids / "test")],
        "--validation-layouts PATH",
        capsys,
        tmp_path / "out",
    )


def test_a_config_file_may_name_layout_folders(grids, tmp_path):
    config = tmp_path / "settings.json"
    config.write_text(json.dumps({"train_domains": str(grids / "train"), "test-domains": 1}))
    args, _ = parse_args(InitialArgs, ["--config", str(config)], "p", {"paper": {}})
    assert (args.n_train, args.n_test) == (2, 1)


def test_a_tiny_grid_run_from_folders_records_its_files_and_refuses_other_files_on_resume(
    grids, tmp_path, capsys
):
    out = tmp_path / "out"
    argv = [*GRID, "--train-domains", str(grids / "train"), "--test-domains", str(grids / "test"), "--quiet"]
    assert main([*argv, "--out", str(out)]) == 0
    manifest = json.loads((out / "manifest.json").read_text())
    assert [e["file"] for e in manifest["layouts"]["training"]] == [
        str(grids / "train" / f"0{i}.json") for i in (0, 1)
    ]
    assert all(len(e["sha256"]) == 64 for e in manifest["layouts"]["test"])
    sets = json.loads((out / "factored_sets.json").read_text())
    assert sets["0"]["train_layouts"] == [str(grids / "train" / f"0{i}.json") for i in (0, 1)]
    summary = json.loads((out / "summary.json").read_text())
    assert sorted(summary["methods"]["factored"]) == ["1", "2"]  # one column per training layout given
    save_layout(suite_layout(3, "train", 7), grids / "train" / "01.json")  # same name, other contents
    capsys.readouterr()
    assert main([*argv, "--resume", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "another config" in err and "layout_files" in err


def test_the_added_variable_experiments_run_from_files_too(grids, tmp_path):
    out = tmp_path / "out"
    argv = [
        "grid",
        "redundant",
        "--seeds",
        "1",
        "--episodes",
        "10",
        "--n-values",
        "0,1",
        "--workers",
        "1",
        "--quiet",
    ]
    files = ["--train-domains", str(grids / "train"), "--test-domains", str(grids / "test" / "00.json")]
    assert main([*argv, *files, "--out", str(out)]) == 0
    sets = json.loads((out / "factored_sets.json").read_text())
    assert sets["0"]["test_layouts"] == [str(grids / "test" / "00.json")]
    assert json.loads((out / "manifest.json").read_text())["layouts"]["test"][0]["file"] == str(
        grids / "test" / "00.json"
    )


# -- kitchen ------------------------------------------------------------------------------------------


def kitchen_args(*argv: str) -> KitchenArgs:
    return parse_args(KitchenArgs, list(argv), "p", PRESETS)[0]


@pytest.mark.parametrize("flag", KITCHEN_FLAGS)
def test_kitchen_file_and_folder(flag, kitchens):
    folder = kitchens / ("train" if flag == "--train-layouts" else "test")
    for value in (folder, folder / "00.json"):
        args = kitchen_args(flag, str(value))
        design = seed_design(args, 0)
        refs = design.train_refs if flag == "--train-layouts" else design.test_refs
        expected = sorted(folder.glob("*.json")) if value == folder else [value]
        assert refs == [str(p) for p in expected]
        assert (args.n_train if flag == "--train-layouts" else args.n_test) == len(expected)
    count = seed_design(kitchen_args(), 0)
    assert count.train_refs[0].startswith("train/") and count.test_refs[0].startswith("test/")


@pytest.mark.parametrize("flag", KITCHEN_FLAGS)
def test_kitchen_bad_file_empty_folder_and_link_are_refused(flag, kitchens, tmp_path, capsys):
    base = ["kitchen", "run", "--seeds", "1"]
    bad = tmp_path / "bad.json"
    document = json.loads((kitchens / "test" / "00.json").read_text())
    document["objects"] = [o for o in document["objects"] if o["type"] != "Pan"]
    bad.write_text(json.dumps(document))
    refused([*base, flag, str(bad)], "a kitchen needs exactly one Pan", capsys, tmp_path / "out")
    (tmp_path / "empty").mkdir()
    refused(
        [*base, flag, str(tmp_path / "empty")], "the folder holds no .json files", capsys, tmp_path / "out"
    )
    (tmp_path / "link.json").symlink_to(kitchens / "test" / "00.json")
    refused([*base, flag, str(tmp_path / "link.json")], "is a symbolic link", capsys, tmp_path / "out")


def test_a_kitchen_that_cannot_host_the_task_is_refused(kitchens, monkeypatch):
    import kitchen_sim.tasks.hosting as hosting

    calls = []

    def no_plan(task, layout):
        calls.append(task)
        return "no plan reaches the goal from the layout start"

    monkeypatch.setattr(hosting, "hosting_problem", no_plan)
    args = kitchen_args("--test-layouts", str(kitchens / "test"))
    with pytest.raises(ValueError, match="00.json: cannot host the kitchen task PanToStove .no plan reaches"):
        check_kitchen_files(args)
    assert calls == ["PanToStove"]


def test_a_stored_kitchen_hosts_the_task_by_planning(kitchens):
    check_kitchen_files(kitchen_args("--test-layouts", str(kitchens / "test" / "00.json")))  # no error


def test_kitchen_files_are_recorded_and_other_contents_change_the_config(kitchens):
    args = kitchen_args("--train-layouts", str(kitchens / "train"))
    record = kitchen_layouts.layout_record(args)
    assert [e["file"] for e in record["training"]] == [str(kitchens / "train" / f"0{i}.json") for i in (0, 1)]
    assert record["test"][0] == "test/0"
    before = config_of(args)
    shutil.copy(kitchen_layout_path("train", 5), kitchens / "train" / "01.json")
    assert config_of(replace(args)) != before  # the store's --resume check compares configs


def test_kitchen_validation_layouts(kitchens):
    args = kitchen_args("--split", "validation", "--validation-layouts", str(kitchens / "test"))
    assert seed_design(args, 0).test_refs == [str(kitchens / "test" / "00.json")]
    assert kitchen_layouts.layout_record(args)["validation"][0]["file"] == str(kitchens / "test" / "00.json")
