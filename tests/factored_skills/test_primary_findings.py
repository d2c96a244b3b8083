"""Declared primary findings: labelled primary only at their reading, Holm-corrected together, the rest
exploratory; every experiment's declarations name findings its report writes."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from factored_skills.cli import main, resolve_spec
from factored_skills.experiments.grid.initial import InitialArgs
from factored_skills.experiments.grid.transfer import GRID_PRESETS
from factored_skills.experiments.primary import Primary, declare, primary_args, primary_lines
from factored_skills.reproduce import EXPERIMENTS
from factoring.statistics import ONE_SIDED_LEVEL, TOO_FEW_SEEDS, equivalent, holm, paired_claim

RNG = np.random.default_rng(3)
BASE = RNG.normal(0.0, 1.0, 20)


def _findings() -> dict:
    clear = paired_claim(BASE + 3.0, BASE, "greater")
    # p = 0.015: reproduced on its own interval, not once Holm multiplies it by the family's size
    marginal = paired_claim(BASE + 0.3266 + np.linspace(-1.0, 1.0, 20), BASE, "greater")
    return {
        "clear": clear,
        "marginal": marginal,
        "two_parts": {"reproduced": True, "after_1": clear, "after_6": marginal},
        "undeclared": clear,
        "rule": "the rule",
    }


PRIMARY = (
    Primary("clear", "a clear gain", "paired t"),
    Primary("marginal", "a marginal gain", "paired t"),
    Primary("two_parts", "both", "paired t, each", parts=("after_1", "after_6")),
    Primary("not_run", "a control that did not run", "paired t"),
)


def test_declared_findings_are_primary_at_their_reading_and_holm_corrected():
    found = _findings()
    assert ONE_SIDED_LEVEL / 3 < found["marginal"]["p_value"] <= ONE_SIDED_LEVEL  # the case the test needs
    labelled = declare(PRIMARY, InitialArgs(), GRID_PRESETS, found)
    family = [found["clear"]["p_value"], found["marginal"]["p_value"], found["marginal"]["p_value"]]
    expected = holm(family)
    for name, p_holm in zip(("clear", "marginal", "two_parts"), expected):
        entry = labelled[name]
        assert entry["role"] == "primary" and entry["family"] == 3
        assert entry["p_holm"] == pytest.approx(p_holm)
        assert entry["declared"]["preset"] == "paper" and entry["declared"]["seeds"] == InitialArgs().seeds
    assert labelled["two_parts"]["p_value"] == found["marginal"]["p_value"]  # the weaker of its two parts
    assert labelled["clear"]["verdict"] == "yes"
    assert labelled["marginal"]["verdict_unadjusted"] == "yes" and labelled["marginal"]["verdict"] == "no"
    assert labelled["marginal"]["reproduced"] is False and labelled["marginal"]["reproduced_unadjusted"]
    assert (
        labelled["undeclared"]["role"] == "exploratory"
        and "not declared" in labelled["undeclared"]["why_exploratory"]
    )
    assert "not_run" not in labelled and labelled["rule"] == "the rule"
    assert found["clear"].get("role") is None  # the findings are copied, not changed
    printed = "\n".join(primary_lines(labelled))
    assert "Holm over 3" in printed and "marginal [primary]: reproduced? no" in printed


def test_a_run_at_another_reading_is_exploratory_and_says_where_it_departs():
    args = dataclasses.replace(InitialArgs(), **GRID_PRESETS["quick"])
    labelled = declare(PRIMARY, args, GRID_PRESETS, _findings())
    assert all(labelled[name]["role"] == "exploratory" for name in ("clear", "marginal", "two_parts"))
    assert "seeds=2" in labelled["clear"]["why_exploratory"]
    assert "p_holm" in labelled["clear"]  # still corrected: the family is the declared one


def test_too_few_seeds_stays_too_few_seeds_after_the_correction():
    few = paired_claim(BASE[:3] + 5.0, BASE[:3], "greater")
    labelled = declare(PRIMARY[:1], InitialArgs(), GRID_PRESETS, {"clear": few})
    assert labelled["clear"]["verdict"] == TOO_FEW_SEEDS


def test_an_equivalence_has_the_p_value_of_its_two_one_sided_tests():
    a = BASE + RNG.normal(0.0, 0.05, 20)
    tight, loose = equivalent(a, BASE, 0.5), equivalent(a, BASE, 0.01)
    assert tight["reproduced"] and tight["p_value"] <= ONE_SIDED_LEVEL
    assert not loose["reproduced"] and loose["p_value"] > ONE_SIDED_LEVEL


@pytest.mark.parametrize("suite,command", EXPERIMENTS)
def test_every_experiment_declares_primary_findings_at_a_valid_reading(suite, command):
    spec = resolve_spec(suite, command)
    assert spec.primary, f"{suite} {command} declares no primary finding"
    for primary in spec.primary:
        args = primary_args(spec.args, spec.presets, primary)
        spec.check(args)
        assert primary.claim and primary.test
        assert (primary.margin is not None) == ("equivalence" in primary.test)


def test_grid_initial_writes_every_declared_finding_with_its_label(tmp_path):
    tiny = ["--seeds", "5", "--train-domains", "2", "--test-domains", "1", "--episodes", "20"]
    assert main(["grid", "initial", *tiny, "--workers", "1", "--quiet", "--out", str(tmp_path)]) == 0
    findings = json.loads((tmp_path / "summary.json").read_text())["findings"]
    spec = resolve_spec("grid", "initial")
    for primary in spec.primary:
        entry = findings[primary.name.format(n=2)]
        assert entry["family"] == len(spec.primary) and "p_holm" in entry
        assert entry["role"] == "exploratory" and "seeds=5" in entry["why_exploratory"]
    assert not [
        name for name, entry in findings.items() if isinstance(entry, dict) and "missing_parts" in entry
    ]
    approach = findings["factored_approaches_perfect_by_2_tasks"]
    assert approach["threshold"] == 0.9 and set(approach) >= {"to_perfect", "to_oracle"}
    assert findings["factored_rises_by_2_tasks"]["role"] == "exploratory"


def test_a_declared_part_the_report_lacks_is_named_not_read_as_no():
    declared = [Primary("both", "claim", "one-sided paired t", parts=("a/falls", "b/falls"))]
    findings = {"both": {"a": {"falls": {"reproduced": True, "p_value": 0.001, "ci95": [1.0, 2.0]}}}}
    entry = declare(declared, InitialArgs(), GRID_PRESETS, findings)["both"]
    assert entry["missing_parts"] == ["b/falls"] and entry["verdict"] == "no"
    assert "parts missing: b/falls" in primary_lines({"both": entry})[-1]
