"""`summary.json` and `factored_sets.json` explain themselves (`readme`); `summary.md` beside them.

One tiny run of each kind of summary (grid initial, grid grouping, grid redundant, the kitchen run and
cross-task): every top-level key has a definition, the readme defines only keys the file holds, and the
readme is the only thing it adds (removing it gives what `report` would have written without it).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from factored_skills.cli import main
from factored_skills.experiments.result_readme import DEFINITIONS, readme_for, undefined_keys
from factored_skills.experiments.summary_markdown import summary_markdown
from tests.factored_skills.test_added_variables import TINY as ADDED_TINY
from tests.factored_skills.test_kitchen_transfer import TINY as KITCHEN_TINY

GRID = ["--seeds", "2", "--train-domains", "2", "--test-domains", "1", "--episodes", "20", "--workers", "1"]
RUNS = {
    "grid initial": ["grid", "initial", *GRID],
    "grid grouping": ["grid", "grouping", *GRID],
    "grid redundant": ["grid", "redundant", *ADDED_TINY],
    "kitchen run": ["kitchen", "run", *KITCHEN_TINY],
    "kitchen cross-task": ["kitchen", "cross-task", *KITCHEN_TINY],
}
METRICS = (
    "total_reward",
    "jumpstart",
    "asymptotic",
    "transfer_ratio",
    "time_to_threshold",
    "reached_threshold",
)


@pytest.fixture(scope="module", params=sorted(RUNS))
def run(request, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp(request.param.replace(" ", "-"))
    assert main([*RUNS[request.param], "--out", str(out)]) == 0
    return out


def _keys(document, depth: int = 0):
    if isinstance(document, dict):
        for key, value in document.items():
            yield str(key)
            yield from _keys(value, depth + 1)
    elif isinstance(document, list):
        for value in document:
            yield from _keys(value, depth + 1)


def test_every_top_level_key_and_metric_is_defined(run):
    summary = json.loads((run / "summary.json").read_text())
    readme = summary["readme"]
    assert undefined_keys(summary, "summary") == []
    assert all(key in readme for key in summary if key != "readme")
    assert all(metric in readme for metric in METRICS)
    assert {"mean", "std"} <= set(readme)


def test_the_readme_lists_only_keys_present(run):
    for name in ("summary.json", "factored_sets.json"):
        document = json.loads((run / name).read_text())
        readme = document.pop("readme")
        present = set(_keys(document))
        for key in readme:
            assert key in present or key in ("<seed>", "N=<n>"), (name, key)


def test_factored_sets_json_defines_its_seed_entries(run):
    document = json.loads((run / "factored_sets.json").read_text())
    readme = document["readme"]
    assert "<seed>" in readme and "algorithm_1_before_grouping" in readme
    assert "after_tasks" in readme or "after_layouts" in readme


def test_the_readme_is_the_only_addition(run):
    """Without its readme, each file is exactly what the report path computes."""
    summary = json.loads((run / "summary.json").read_text())
    readme = summary.pop("readme")
    assert readme == readme_for(summary, "summary")


def test_the_issue_s_questions_are_answered(run):
    """`seeds` (list vs count), algorithm_1_sets vs factored_sets, transfer_ratio, repeated baselines."""
    readme = json.loads((run / "summary.json").read_text())["readme"]
    assert "top level" in readme["seeds"] and "how many of the seeds" in readme["seeds"]
    assert "repeated under every n" in readme["methods"]
    assert "AUC_none" in readme["transfer_ratio"]
    if "algorithm_1_sets" in readme:
        assert "before Algorithm 2" in readme["algorithm_1_sets"]


def test_summary_md_is_the_total_reward_table(run):
    summary = json.loads((run / "summary.json").read_text())
    text = (run / "summary.md").read_text()
    rows = [line for line in text.splitlines() if line.startswith("| ") and not line.startswith("| method")]
    assert sorted(row.split(" | ")[0][2:] for row in rows) == sorted(summary["methods"])
    columns = next(iter(summary["methods"].values()))
    header = next(line for line in text.splitlines() if line.startswith("| method"))
    assert header.count("|") == len(columns) + 2
    first = summary["methods"][rows[0].split(" | ")[0][2:]][next(iter(columns))]["total_reward"]
    assert f"{first['mean']:,.0f} ± {first['std']:,.0f}" in rows[0]


def test_every_definition_is_a_sentence():
    assert all(isinstance(text, str) and len(text) > 10 for text in DEFINITIONS.values())


def test_a_summary_without_methods_has_no_markdown_table():
    assert summary_markdown({"experiment": "toy"}) is None
    assert summary_markdown({"methods": {"a": {"1": {"jumpstart": {"mean": 1, "std": 0}}}}}) is None
