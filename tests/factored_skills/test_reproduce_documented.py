"""`reproduce --documented true`: the documented commands outside the experiments' blocks, each into its block."""

from __future__ import annotations

import json
from pathlib import Path

from factored_skills import reproduce_documented
from factored_skills.cli import main
from factored_skills.reproduce_documented import DOCUMENTED, command_line, documented_plans


def test_every_documented_command_parses_and_checks(tmp_path):
    plans = documented_plans(tmp_path, [])
    assert [p.name for p in plans] == list(DOCUMENTED)
    assert all(p.out == tmp_path / f"doc-{p.name}" for p in plans)
    assert not tmp_path.joinpath("doc-kitchen-ppo").exists()  # checked, nothing written


def test_a_fresh_kitchen_command_is_written_as_the_benchmark_runs_it():
    shown = command_line(DOCUMENTED["kitchen-fresh7-quick-instance-phi"])
    assert shown == (
        "python -m kitchen_sim.regenerate_layouts --seed 7 --out /tmp/fresh7; python "
        "benchmarks/kitchen_on_layouts.py /tmp/fresh7 --preset quick --variables instance --policy-inputs phi"
    )


def test_documented_commands_run_into_their_blocks(tmp_path, monkeypatch):
    """Two tiny grid grouping runs and their ablation table, and a tool (stubbed), end to end: each command
    runs into its folder and block, the group's table into its own, and only those blocks are checked."""
    from factored_skills import cli
    from factored_skills.experiments.grid import grouping

    tiny = {"seeds": 2, "train_domains": 1, "test_domains": 1, "episodes": 8}
    monkeypatch.setitem(grouping.EXPERIMENT.presets, "quick", tiny)
    monkeypatch.setattr(
        reproduce_documented,
        "DOCUMENTED",
        {
            "grouping-a": ("grid", "grouping", "--preset", "quick"),
            "grouping-b": ("grid", "grouping", "--preset", "quick", "--egocentric", "on"),
            "ppo": ("grid", "ppo", "--seeds", "1"),
        },
    )
    monkeypatch.setattr(
        reproduce_documented, "ABLATIONS", {"ablation": {"a": "grouping-a", "b": "grouping-b"}}
    )
    monkeypatch.setattr("factored_skills.reproduce.DOCUMENTED", reproduce_documented.DOCUMENTED)
    real_main = cli.main

    def fake_tool(argv):
        if argv[:2] != ["grid", "ppo"]:
            return real_main(argv)
        out = Path(argv[argv.index("--out") + 1])
        (out / "ppo.md").write_text(
            "`factored-skills grid ppo`\n\n| method | steps |\n|---|---|\n| ppo | 9 |\n"
        )
        return 0

    monkeypatch.setattr(cli, "main", fake_tool)
    page = tmp_path / "page.md"
    page.write_text("<!-- reproduce:doc-ppo -->\n| old | 1 |\n<!-- /reproduce:doc-ppo -->\n")
    argv = ["reproduce", "--only", "grid-ppo,grid-grouping", "--readings", "false", "--dissertation", "false"]
    argv += ["--documented", "true", "--workers", "1", "--quiet", "--readme", str(page)]
    assert main([*argv, "--out", str(tmp_path / "o")]) == 0
    out = tmp_path / "o"
    report = (out / "REPORT.md").read_text()
    assert (out / "doc-grouping-a" / "summary.json").is_file() and (
        out / "doc-grouping-b" / "curves.npz"
    ).is_file()
    assert (
        "<!-- reproduce:doc-grouping-b -->\n`factored-skills grid grouping --preset quick --egocentric on`"
        in report
    )
    assert "<!-- reproduce:doc-ppo -->\n`factored-skills grid ppo --seeds 1`\n\n| method | steps |" in report
    assert "<!-- reproduce:doc-ablation -->\n| reading | threshold | gap closed" in report
    assert "| b | t=50% |" in report
    record = json.loads((out / "reproduce.json").read_text())
    assert {"doc-grouping-a", "doc-grouping-b", "doc-ppo"} <= set(record["seconds"])
    assert record["unreproduced"] == ["doc-ppo: | old | 1 |"]


def test_a_bad_documented_command_is_refused_before_anything_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(reproduce_documented, "DOCUMENTED", {"bad": ("grid", "grouping", "--seeds", "0")})
    argv = [
        "reproduce",
        "--only",
        "grid-grouping",
        "--documented",
        "true",
        "--readme",
        str(tmp_path / "x.md"),
    ]
    assert main([*argv, "--out", str(tmp_path / "o")]) != 0
    assert not (tmp_path / "o").exists()
    assert "seeds" in capsys.readouterr().err


def test_the_tasks_table_has_a_cell_per_run_and_a_dash_where_none_ran():
    from factored_skills.reproduce_documented import GAIN_TABLES, gain_table

    first, rows = GAIN_TABLES["kitchen-tasks"]
    runs = {run for cells in rows.values() for run in cells.values()}
    assert runs <= set(DOCUMENTED)
    beats = {"auc_gain_over_none": [1.0, 75_300.0], "auc_gain_ci95": [[0, 2], [29_300.0, 121_300.0]]}
    lines = gain_table(first, rows, {run: {"findings": {"factored_beats_none": beats}} for run in runs})
    assert lines[0].startswith("| task | per-instance variables") and len(lines) == 2 + len(rows)
    assert (
        lines[2]
        == "| `PanToStove` | +75.3k [+29.3k, +121.3k] | +75.3k [+29.3k, +121.3k] | +75.3k [+29.3k, +121.3k] |"
    )
    assert "| `AppleInFridge` | +75.3k [+29.3k, +121.3k] | – |" in lines[5]  # not run per instance, portable


def test_fresh_layouts_are_sampled_once_and_the_stored_ones_restored(tmp_path, monkeypatch):
    import scenes.kitchen_dataset as dataset
    from kitchen_sim import regenerate_layouts

    sampled = []

    def fake_regenerate(argv):
        out = Path(argv[argv.index("--out") + 1]) / dataset.CURRENT_VERSION
        out.mkdir(parents=True)
        (out / "manifest.json").write_text("{}")
        sampled.append(argv[argv.index("--seed") + 1])
        return 0

    monkeypatch.setattr(regenerate_layouts, "main", fake_regenerate)
    from factored_skills.experiments.kitchen.settings import _tabulated

    stored = dataset.DATA_ROOT
    for _ in range(2):
        _tabulated("train/0", False, "PanToStove", "")  # a stored kitchen, tabulated in this process
        with reproduce_documented.fresh_layouts(tmp_path, 7):
            assert dataset.DATA_ROOT == (tmp_path / "layouts-seed7").resolve()
            assert _tabulated.cache_info().currsize == 0  # not the stored kitchen under its name
        assert dataset.DATA_ROOT == stored
    assert sampled == ["7"]
    with reproduce_documented.fresh_layouts(tmp_path, None):
        assert dataset.DATA_ROOT == stored
