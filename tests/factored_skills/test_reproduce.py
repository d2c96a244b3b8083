"""`factored-skills reproduce`: a tiny variant end to end, and the comparison with (and pasting into) the
documentation pages that hold the reproduce blocks."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from factored_skills.cli import main
from factored_skills.reproduce import paste_blocks, unreproduced
from factored_skills.reproduce_tables import MAX_DETAILS, findings_table


def test_reproduce_one_experiment_with_the_dissertation_beside(tmp_path, monkeypatch):
    from factored_skills import reproduce
    from factored_skills.experiments.grid import initial

    tiny = {"seeds": 2, "train_domains": 1, "test_domains": 1, "episodes": 8, "min_impurity_decrease": 0.02}
    monkeypatch.setitem(initial.EXPERIMENT.presets, "quick", tiny)
    docs = tmp_path / "docs"
    (docs / "experiments").mkdir(parents=True)
    page = docs / "experiments" / "grid-initial.md"
    page.write_text(
        "# Grid\n<!-- reproduce:grid-initial -->\n| factored | 1 |\n<!-- /reproduce:grid-initial -->\n"
    )
    (docs / "index.md").write_text("# Home: no blocks here\n")
    out = tmp_path / "out"
    argv = [
        "reproduce",
        "--preset",
        "quick",
        "--only",
        "grid-initial",
        "--readings",
        "false",
        "--workers",
        "1",
        "--readme",
        str(docs),
    ]
    assert main([*argv, "--out", str(out)]) == 0
    report = (out / "REPORT.md").read_text()
    assert (
        "<!-- reproduce:grid-initial -->" in report
        and "dissertation's settings: min_impurity_decrease=0.0" in report
    )
    assert (out / "grid-initial" / "summary.json").exists() and (
        out / "grid-initial-dissertation" / "summary.json"
    ).exists()
    record = json.loads((out / "reproduce.json").read_text())
    assert record["unreproduced"] == ["grid-initial: | factored | 1 |"]
    lacks = {k: v for k, v in initial.EXPERIMENT.chosen.items() if getattr(initial.InitialArgs(), k) != v}
    chosen = {reproduce._reading_folder("grid-initial", lacks)} if lacks else set()  # the choice's own run
    assert set(record["seconds"]) == {"grid-initial", "grid-initial-dissertation", *chosen}
    assert "## Wall time" in report
    # pasting the report's blocks into the docs folder makes every line reproduced; other pages stay as they were
    index_before = (docs / "index.md").stat()
    assert main([*argv, "--out", str(out), "--resume", "--paste-into", str(docs)]) == 0
    assert "| factored | 1 |" not in page.read_text() and page.read_text().startswith("# Grid\n")
    assert unreproduced(page.read_text(), (out / "REPORT.md").read_text()) == []
    assert (docs / "index.md").stat().st_mtime_ns == index_before.st_mtime_ns
    assert json.loads((out / "reproduce.json").read_text())["unreproduced"] == [
        "grid-initial: | factored | 1 |"
    ]
    assert (
        main([*argv, "--out", str(out), "--resume"]) == 0
    )  # compared with the pasted pages: nothing missing
    assert json.loads((out / "reproduce.json").read_text())["unreproduced"] == []


def _stub_runs(monkeypatch):
    """Replace the runs by a stub (one method, one column): what is checked is where the blocks go."""
    from types import SimpleNamespace

    from factored_skills import reproduce

    def fake_run(spec, args, execution):
        total = {"mean": 7.0, "ci95": [6.0, 8.0]}
        return SimpleNamespace(
            summary={"methods": {"factored": {"0": {"total_reward": total}}}, "findings": {}}
        )

    monkeypatch.setattr(reproduce, "run_parsed", fake_run)


def test_paste_into_several_files_and_folders(tmp_path, monkeypatch, capsys):
    _stub_runs(monkeypatch)
    docs = tmp_path / "docs"
    (docs / "sub").mkdir(parents=True)
    initial = docs / "sub" / "initial.md"
    initial.write_text("a\n<!-- reproduce:grid-initial -->\nold\n<!-- /reproduce:grid-initial -->\nb\n")
    plain = docs / "plain.md"
    plain.write_bytes(b"no blocks\r\n")
    noisy = tmp_path / "noisy.md"
    noisy.write_text("<!-- reproduce:grid-noisy -->\nold\n<!-- /reproduce:grid-noisy -->\n")
    argv = ["reproduce", "--only", "grid-initial,grid-noisy", "--readings", "false", "--readme", "none"]
    argv += ["--out", str(tmp_path / "out"), "--paste-into", str(docs), str(noisy), str(initial)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert (
        "pasted 1 block(s) into" in out and out.count("pasted 1 block(s)") == 2
    )  # initial.md once, not twice
    assert "old" not in initial.read_text() and "| factored | 7.00 [6.00, 8.00] |" in initial.read_text()
    assert "old" not in noisy.read_text()
    assert plain.read_bytes() == b"no blocks\r\n"


@pytest.mark.parametrize("kind", ["link", "not utf-8", "unclosed"])
def test_a_folder_with_a_bad_page_is_refused_before_anything_runs(tmp_path, capsys, kind):
    docs = tmp_path / "docs"
    docs.mkdir()
    good = docs / "good.md"
    good.write_text("<!-- reproduce:grid-initial -->\nold\n<!-- /reproduce:grid-initial -->\n")
    if kind == "link":
        (docs / "link.md").symlink_to(good)
    elif kind == "not utf-8":
        (docs / "bad.md").write_bytes(b"\xff\xfe")
    else:
        (docs / "bad.md").write_text("<!-- reproduce:grid-noisy -->\nold\n")
    out = tmp_path / "out"
    code = main(
        [
            "reproduce",
            *"--only grid-initial --readme none".split(),
            "--out",
            str(out),
            "--paste-into",
            str(docs),
        ]
    )
    message = {"link": "not a regular file", "not utf-8": "not UTF-8 text", "unclosed": "has no closing"}[
        kind
    ]
    assert code == 2 and message in capsys.readouterr().err and not out.exists()
    assert "old" in good.read_text()


def test_the_docs_pages_hold_a_block_for_every_experiment():
    """The default comparison, the documentation folder, has one reproduce block per experiment and per
    documented tuning (``reproduce --tuning true``); every other block is a documented command's."""
    from factored_skills.reproduce import DOCS, EXPERIMENTS, paste_targets
    from factored_skills.reproduce_blocks import _blocks
    from factored_skills.reproduce_documented import ABLATIONS, DOCUMENTED, GAIN_TABLES
    from factored_skills.reproduce_tuning import TUNING

    names = [name for _, text in paste_targets([DOCS], "--readme") for name in _blocks(text)]
    expected = [f"{s}-{c}" for s, c in EXPERIMENTS] + [f"tune-{name}" for name in TUNING]
    documented = {f"doc-{name}" for name in [*DOCUMENTED, *ABLATIONS, *GAIN_TABLES]}
    assert sorted(n for n in names if not n.startswith("doc-")) == sorted(expected)
    assert {n for n in names if n.startswith("doc-")} <= documented  # reproduce --documented true


def test_a_line_present_in_both_is_reproduced():
    block = "<!-- reproduce:x -->\n*x, preset `paper`*\n| a | 1 |\n<!-- /reproduce:x -->\n"
    assert unreproduced(block, block) == []
    assert unreproduced(block, block.replace("| a | 1 |", "| a | 2 |")) == ["x: | a | 1 |"]


def test_only_the_blocks_a_run_made_are_checked():
    """`--only grid-initial` says nothing about the kitchen's lines: they are not reported as missing."""
    docs = "<!-- reproduce:x -->\n| a | 1 |\n<!-- /reproduce:x -->\n<!-- reproduce:y -->\n| b |\n<!-- /reproduce:y -->\n"
    report = "<!-- reproduce:x -->\n| a | 2 |\n<!-- /reproduce:x -->\n"
    assert unreproduced(docs, report) == ["x: | a | 1 |", "y: | b |"]
    assert unreproduced(docs, report, ran=["x"]) == ["x: | a | 1 |"]
    assert unreproduced(docs, report, ran=[]) == []


def test_unknown_experiments_are_one_line(tmp_path, capsys):
    assert main(["reproduce", "--only", "grid-everything", "--out", str(tmp_path / "o")]) == 2
    assert "unknown experiments ['grid-everything']" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_every_verdict_shows_its_paired_differences():
    claim = {"claim": "a > b", "difference": 1234.0, "ci95": [200.0, 2500.0], "reproduced": True, "seeds": 5}
    findings = {
        "grid_style": {"reproduced": True, "per_n": {"3": claim}},
        "kitchen_style": {
            "reproduced": False,
            "auc_gain_over_none": [10.5, -300.0],
            "auc_gain_ci95": [[-1.0, 20.0], [-500.0, -100.0]],
            "auc_rise_last_minus_first": 7.0,
            "auc_rise_ci95": [1.0, 9.0],
        },
        "many": {"reproduced": False, **{f"m{i}": claim for i in range(MAX_DETAILS + 2)}},
        "not_a_verdict": {"note": "no reproduced key"},
        "declared": {**claim, "role": "primary", "p_value": 0.004, "p_holm": 0.012},
    }
    rows = findings_table(findings, ["1", "4"])
    assert rows[2] == "| declared | primary | yes | 0.004 / 0.012 | a - b: 1,234 [200, 2,500] |"  # first
    assert rows[3] == "| grid_style | exploratory | yes | – | per_n/3: 1,234 [200, 2,500] |"
    assert "auc_gain_over_none n = 4: -300 [-500, -100]" in rows[4]
    assert "auc_rise_last_minus_first: 7.00 [1.00, 9.00]" in rows[4]
    assert rows[5].endswith("; 2 more in summary.json |")
    assert len(rows) == 6


def test_paste_replaces_blocks_keeps_the_rest_and_drops_figures():
    report = "<!-- reproduce:x -->\n| a | 2 |\n![f](x/f.png)\n<!-- /reproduce:x -->\n"
    target = "intro\n<!-- reproduce:x -->\n| a | 1 |\n<!-- /reproduce:x -->\n<!-- reproduce:y -->\nold\n<!-- /reproduce:y -->\nend\n"
    text, pasted = paste_blocks(report, target)
    assert pasted == ["x"]
    assert (
        text
        == "intro\n<!-- reproduce:x -->\n| a | 2 |\n<!-- /reproduce:x -->\n<!-- reproduce:y -->\nold\n<!-- /reproduce:y -->\nend\n"
    )
    with pytest.raises(ValueError, match="no closing"):
        paste_blocks(report, "<!-- reproduce:x -->\n| a | 1 |\n")


def test_paste_into_a_link_is_refused_before_anything_runs(tmp_path, capsys):
    (tmp_path / "real.md").write_text("x\n")
    (tmp_path / "link.md").symlink_to(tmp_path / "real.md")
    out = tmp_path / "out"
    code = main(
        ["reproduce", "--only", "grid-initial", "--out", str(out), "--paste-into", str(tmp_path / "link.md")]
    )
    assert code != 0 and "not a regular file" in capsys.readouterr().err and not out.exists()


def test_quiet_reaches_every_experiment(tmp_path, monkeypatch, capsys):
    from factored_skills import reproduce
    from factored_skills.experiments.grid import initial

    tiny = {"seeds": 1, "train_domains": 1, "test_domains": 1, "episodes": 8}
    monkeypatch.setitem(initial.EXPERIMENT.presets, "quick", tiny)
    seen = []
    real = reproduce.run_parsed

    def recording(spec, args, execution):
        seen.append(execution.quiet)
        return real(spec, args, execution)

    monkeypatch.setattr(reproduce, "run_parsed", recording)
    argv = [
        "reproduce",
        "--only",
        "grid-initial",
        "--dissertation",
        "false",
        "--readings",
        "false",
        "--workers",
        "1",
        "--readme",
        "none",
    ]
    assert main([*argv, "--out", str(tmp_path / "loud")]) == 0
    loud = capsys.readouterr().out
    assert main([*argv, "--quiet", "--out", str(tmp_path / "quiet")]) == 0
    quiet = capsys.readouterr()
    runs = len(seen) // 2  # the default run, and the validation choice's where the defaults lack it
    assert seen == [False] * runs + [True] * runs and runs >= 1
    assert "reproduce: grid-initial" in loud and "reproduce: grid-initial" not in quiet.out
    assert "grid initial: 1 seeds" in loud and "grid initial: 1 seeds" not in quiet.out
    assert quiet.err == "" and "REPORT.md" in quiet.out


def test_every_reading_is_a_valid_setting_of_its_experiment_and_has_its_folder():
    from dataclasses import replace

    from factored_skills.cli import resolve_spec
    from factored_skills.experiments.args import config_of
    from factored_skills.reproduce import READINGS, _reading_folder

    for (suite, command), readings in READINGS.items():
        spec = resolve_spec(suite, command)
        base = spec.args(**spec.presets["quick"])
        for reading in readings:
            args = replace(base, **reading)
            assert all(config_of(args)[k] == v for k, v in reading.items())  # departs, so it is recorded
    assert _reading_folder("grid-noisy", {"top_level": "abstraction"}) == "grid-noisy-top-level-abstraction"


def test_grouping_and_gridsize_test_the_options_they_are_told_to():
    from factored_skills.experiments.grid import gridsize, grouping

    for module, args_type in ((grouping, grouping.GroupingArgs), (gridsize, gridsize.GridsizeArgs)):
        assert {s.test_options for s in module.settings(args_type()).values()} == {"transferred"}
        assert {s.test_options for s in module.settings(args_type(test_options="own")).values()} == {"own"}


def test_every_reading_runs_into_its_own_folder_and_report_table(tmp_path, monkeypatch):
    """The readings of grid noisy (test options own, the abstraction) run beside the chosen settings, each
    with its own settings, folder and table (the runs themselves stubbed: this checks the plan)."""
    from types import SimpleNamespace

    from factored_skills import reproduce

    ran = []

    def fake_run(spec, args, execution):
        ran.append(
            (args.out.rsplit("/", 1)[-1], args.test_options, args.top_level, args.min_impurity_decrease)
        )
        total = {"mean": 1.0, "ci95": [0.0, 2.0]}
        return SimpleNamespace(
            summary={"methods": {"factored": {"0": {"total_reward": total}}}, "findings": {}}
        )

    monkeypatch.setattr(reproduce, "run_parsed", fake_run)
    out = tmp_path / "out"
    argv = ["reproduce", "--preset", "quick", "--only", "grid-noisy", "--readme", str(tmp_path / "none.md")]
    assert main([*argv, "--out", str(out)]) == 0
    assert ran == [
        ("grid-noisy", "transferred", "full", 0.0),
        ("grid-noisy-test-options-own", "own", "full", 0.0),
        (
            "grid-noisy-top-level-abstraction-min-impurity-decrease-0.0003",
            "transferred",
            "abstraction",
            0.0003,
        ),
    ]
    report = (out / "REPORT.md").read_text()
    assert "**reading: test_options=own** (`grid-noisy-test-options-own`)" in report
    abstraction = "grid-noisy-top-level-abstraction-min-impurity-decrease-0.0003"
    assert f"**reading: top_level=abstraction, min_impurity_decrease=0.0003** (`{abstraction}`)" in report
    ran.clear()
    assert main([*argv, "--out", str(tmp_path / "only"), "--readings", "false"]) == 0
    assert [folder for folder, *_ in ran] == ["grid-noisy"]


def test_a_validation_choice_the_defaults_lack_runs_always_and_labels_the_default_run(tmp_path, monkeypatch):
    """Grid initial's spec says validation chose a setting; where the defaults do not carry it, reproduce
    runs it even with --readings false and labels the default run 'default, not the validation choice';
    where they do, one run labelled as the validation choice (read from the actual defaults)."""
    from types import SimpleNamespace

    from factored_skills import reproduce
    from factored_skills.cli import resolve_spec

    spec = resolve_spec("grid", "initial")
    assert spec.chosen, "grid initial names the settings chosen on validation"
    ran = []

    def fake_run(spec, args, execution):
        ran.append((args.out.rsplit("/", 1)[-1], {k: getattr(args, k) for k in spec.chosen}))
        total = {"mean": 1.0, "ci95": [0.0, 2.0]}
        return SimpleNamespace(
            summary={"methods": {"factored": {"0": {"total_reward": total}}}, "findings": {}}
        )

    monkeypatch.setattr(reproduce, "run_parsed", fake_run)
    argv = ["reproduce", "--preset", "quick", "--only", "grid-initial", "--readings", "false"]
    assert main([*argv, "--readme", str(tmp_path / "none.md"), "--out", str(tmp_path / "o")]) == 0
    report = (tmp_path / "o" / "REPORT.md").read_text()
    defaults = {k: getattr(spec.args(), k) for k in spec.chosen}
    if defaults == dict(spec.chosen):
        assert [settings for _, settings in ran] == [dict(spec.chosen)]
        assert "**chosen settings (validation)** (`grid-initial`)" in report
        assert "not the validation choice" not in report
    else:
        assert [settings for _, settings in ran] == [defaults, dict(spec.chosen)]
        assert "**default, not the validation choice (" in report
        assert "**chosen settings (validation): " in report and ran[1][0].startswith("grid-initial-")


def test_tuning_runs_each_documented_tune_command_into_its_block(tmp_path, monkeypatch):
    """`--tuning true --only grid-initial`: grid initial's tune commands run (stubbed: this checks the
    plan), each into its own folder and block; only those blocks are compared with the docs."""
    from factored_skills import tune
    from factored_skills.reproduce_tuning import TUNING

    _stub_runs(monkeypatch)
    tuned = []

    def fake_tune(argv):
        out = Path(argv[argv.index("--out") + 1])
        out.mkdir(parents=True)
        (out / "tuning.md").write_text("# Tuning\n\n| x | score |\n|---|---|\n| 1 | 2 |\n")
        tuned.append(out.name)
        return 0

    monkeypatch.setattr(tune, "main", fake_tune)
    docs = tmp_path / "page.md"
    docs.write_text(
        "<!-- reproduce:tune-grid-initial-phi-learner -->\n| old | 1 |\n<!-- /reproduce:tune-grid-initial-phi-learner -->\n"
        "<!-- reproduce:tune-kitchen-trees -->\n| kitchen | 1 |\n<!-- /reproduce:tune-kitchen-trees -->\n"
    )
    argv = ["reproduce", "--only", "grid-initial", "--tuning", "true", "--readme", str(docs)]
    assert main([*argv, "--out", str(tmp_path / "o")]) == 0
    expected = [f"tune-{n}" for n, a in TUNING.items() if a[:2] == ("grid", "initial")]
    assert tuned == expected and len(expected) == 2
    report = (tmp_path / "o" / "REPORT.md").read_text()
    assert "<!-- reproduce:tune-grid-initial-phi-learner -->\n| x | score |" in report
    record = json.loads((tmp_path / "o" / "reproduce.json").read_text())
    assert record["unreproduced"] == ["tune-grid-initial-phi-learner: | old | 1 |"]  # the kitchen's not run
