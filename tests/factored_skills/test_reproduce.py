"""`factored-skills reproduce`: a tiny variant end to end, and the README comparison."""

from __future__ import annotations

import json

from factored_skills.cli import main
from factored_skills.reproduce import unreproduced


def test_reproduce_one_experiment_with_the_dissertation_beside(tmp_path, monkeypatch):
    from factored_skills.experiments import initial

    tiny = {"seeds": 2, "train_domains": 1, "test_domains": 1, "episodes": 8, "min_impurity_decrease": 0.02}
    monkeypatch.setitem(initial.EXPERIMENT.presets, "quick", tiny)
    readme = tmp_path / "README.md"
    readme.write_text("<!-- reproduce:grid-initial -->\n| factored | 1 |\n<!-- /reproduce:grid-initial -->\n")
    out = tmp_path / "out"
    argv = ["reproduce", "--preset", "quick", "--only", "grid-initial", "--workers", "1", "--readme", str(readme)]
    assert main([*argv, "--out", str(out)]) == 0
    report = (out / "REPORT.md").read_text()
    assert "<!-- reproduce:grid-initial -->" in report and "dissertation's settings: min_impurity_decrease=0.0" in report
    assert (out / "grid-initial" / "summary.json").exists() and (out / "grid-initial-dissertation" / "summary.json").exists()
    assert json.loads((out / "reproduce.json").read_text())["unreproduced"] == ["grid-initial: | factored | 1 |"]


def test_a_line_present_in_both_is_reproduced():
    block = "<!-- reproduce:x -->\n*x, preset `paper`*\n| a | 1 |\n<!-- /reproduce:x -->\n"
    assert unreproduced(block, block) == []
    assert unreproduced(block, block.replace("| a | 1 |", "| a | 2 |")) == ["x: | a | 1 |"]


def test_unknown_experiments_are_one_line(tmp_path, capsys):
    assert main(["reproduce", "--only", "grid-everything", "--out", str(tmp_path / "o")]) == 2
    assert "unknown experiments ['grid-everything']" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_quiet_reaches_every_experiment(tmp_path, monkeypatch, capsys):
    from factored_skills import reproduce
    from factored_skills.experiments import initial

    tiny = {"seeds": 1, "train_domains": 1, "test_domains": 1, "episodes": 8}
    monkeypatch.setitem(initial.EXPERIMENT.presets, "quick", tiny)
    seen = []
    real = reproduce.run_parsed

    def recording(spec, args, execution):
        seen.append(execution.quiet)
        return real(spec, args, execution)

    monkeypatch.setattr(reproduce, "run_parsed", recording)
    argv = ["reproduce", "--only", "grid-initial", "--dissertation", "false", "--workers", "1", "--readme", "none"]
    assert main([*argv, "--out", str(tmp_path / "loud")]) == 0
    loud = capsys.readouterr().out
    assert main([*argv, "--quiet", "--out", str(tmp_path / "quiet")]) == 0
    quiet = capsys.readouterr()
    assert seen == [False, True]
    assert "reproduce: grid-initial" in loud and "reproduce: grid-initial" not in quiet.out
    assert "grid initial: 1 seeds" in loud and "grid initial: 1 seeds" not in quiet.out
    assert quiet.err == "" and "REPORT.md" in quiet.out
