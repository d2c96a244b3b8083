"""`factored-skills tune`: every combination on validation layouts, the reference first, one choice."""

from __future__ import annotations

import json

import numpy as np
import pytest

from factored_skills.cli import main
from factored_skills.tune import choose

TINY = ["--seeds", "2", "--train-domains", "1", "--test-domains", "1", "--episodes", "8", "--workers", "1"]


def test_tune_runs_every_combination_on_validation_layouts(tmp_path, capsys):
    grid = json.dumps({"min_impurity_decrease": [0, 0.02], "branch": ["any"]})
    assert main(["tune", "grid", "initial", "--grid", grid, *TINY, "--out", str(tmp_path)]) == 0
    document = json.loads((tmp_path / "tuning.json").read_text())
    assert [row["settings"] for row in document["rows"]] == [
        {"min_impurity_decrease": 0, "branch": "any"},
        {"min_impurity_decrease": 0.02, "branch": "any"},
    ]
    assert document["chosen"] in [row["settings"] for row in document["rows"]]
    for row in document["rows"]:
        manifest = json.loads((tmp_path / row["out"] / "manifest.json").read_text())
        assert manifest["config"]["split"] == "validation"
        assert manifest["layouts"]["evaluated_on"] == "validation"
        assert len(row["seed_scores"]) == 2
    assert "validation score" in (tmp_path / "tuning.md").read_text()


def test_a_departure_is_chosen_only_when_it_beats_the_reference():
    rows = [
        {"settings": {"x": 0}, "score": 0.0, "seed_scores": [0.0, 1.0, 2.0, 3.0, 4.0]},
        {"settings": {"x": 1}, "score": 1.0, "seed_scores": [1.0, 2.0, 3.0, 4.0, 5.0]},  # +1 on every seed
        {"settings": {"x": 2}, "score": 9.0, "seed_scores": [30.0, -20.0, 10.0, 16.0, -1.0]},  # noisy
    ]
    chosen, claims = choose(rows)
    assert chosen == 1 and claims[1]["reproduced"] and not claims[2]["reproduced"]
    chosen, _ = choose([rows[0], {**rows[1], "seed_scores": list(np.array(rows[0]["seed_scores"]) - 1)}])
    assert chosen == 0


@pytest.mark.parametrize(
    "grid,message",
    [
        ("[1]", "--grid must be a non-empty JSON object"),
        ('{"split": ["test"]}', "'split' is not a setting to tune"),
        ('{"branch": []}', "'branch' needs a non-empty list"),
        ('{"branch": ["sideways"]}', "--branch must be one of"),
        ('{"episodes": ["many"]}', "'episodes' values must be int"),
        (
            '{"alpha": [0.1, 0.2, 0.3, 0.4], "gamma": [0.1, 0.2, 0.3, 0.4], "epsilon": [0.1, 0.2, 0.3, 0.4, 0.5]}',
            "at most 64",
        ),
        ('[{"branch": "max"}, {"branch": "max"}]', 'lists the combination {"branch": "max"} twice'),
    ],
)
def test_bad_grids_are_one_line_and_write_nothing(tmp_path, capsys, grid, message):
    out = tmp_path / "out"
    assert main(["tune", "grid", "initial", "--grid", grid, *TINY, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error:") and message in err and "\n" not in err
    assert not out.exists()


def _documented_tune_commands() -> list[list[str]]:
    """Every `factored-skills tune ...` command of the README and the docs pages (code blocks and inline
    spans, joined across line breaks), but the pages that show commands failing on purpose."""
    import re
    import shlex
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    pages = [root / "README.md", *sorted((root / "docs").rglob("*.md"))]
    found = []
    for page in pages:
        if page.name in ("cli.md", "bad-input.md"):
            continue
        text = page.read_text(encoding="utf-8")
        spans = re.findall(r"`(factored-skills tune [^`]*)`", text, re.S)
        spans += re.findall(r"^(factored-skills tune .*)$", text, re.M)
        for span in spans:
            words = shlex.split(" ".join(span.split("#")[0].split()))
            if words[2] in ("grid", "kitchen"):  # not the placeholder SUITE COMMAND of the prose
                found.append(words[1:])
    return found


def test_every_documented_tune_command_passes_its_checks(tmp_path):
    """A documented choice can be regenerated: its `tune` command parses and every combination passes the
    experiment's own checks (the grouping choice's portable-only `--mapping` once failed at once)."""
    from factored_skills.tune import plan

    commands = _documented_tune_commands()
    assert any("grouping" in c for c in commands) and len(commands) >= 5
    for words in commands:
        words = (
            [*words[: words.index("--out")], *words[words.index("--out") + 2 :]]
            if "--out" in words
            else words
        )
        experiment, combos, runs, _, _ = plan([*words[1:], "--out", str(tmp_path / "t")])
        assert len(runs) == len(combos) >= 2 and all(r.split == "validation" for r in runs), words


def _without_execution(words: list[str]) -> list[str]:
    """A tune command's arguments without --out and --workers (where and how fast, not what)."""
    kept, skip = [], False
    for word in words:
        if skip:
            skip = False
        elif word in ("--out", "--workers"):
            skip = True
        else:
            kept.append(word)
    return kept


def test_reproduce_runs_every_documented_tune_command():
    """Each documented choice's table is regenerated by `reproduce --tuning true`: the documented tune
    commands and reproduce's are the same commands (same grids, read as JSON, and flags)."""
    from factored_skills.reproduce_tuning import TUNING

    def key(words: list[str]) -> tuple:
        words = _without_execution(words)
        at = words.index("--grid")
        rest = words[:at] + words[at + 2 :]
        return (json.dumps(json.loads(words[at + 1]), sort_keys=True), tuple(sorted(rest)))

    documented = {key(words[1:]) for words in _documented_tune_commands()}
    ours = {key(list(argv)) for argv in TUNING.values()}
    assert documented == ours
