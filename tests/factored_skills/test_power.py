"""`factored-skills power DIR` on a tiny finished run: its numbers against a direct computation."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from scipy import stats

from factored_skills.cli import main
from factored_skills.power import power, seeds_needed
from factoring.statistics import MIN_SEEDS, ONE_SIDED_LEVEL

TINY = ["grid", "initial", "--seeds", "3", "--train-domains", "2", "--test-domains", "1", "--episodes", "20"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("tiny")
    assert main([*TINY, "--workers", "1", "--quiet", "--out", str(out)]) == 0
    return out


def brute_force_seeds(effect: float, target: float = 0.8) -> int:
    """The fewest n >= MIN_SEEDS with power >= target, n by n, straight from scipy.stats.nct."""
    n = MIN_SEEDS
    while stats.nct.sf(stats.t.ppf(1 - ONE_SIDED_LEVEL, n - 1), n - 1, effect * np.sqrt(n)) < target:
        n += 1
    return n


def block(printed: str, finding: str) -> str:
    """The lines printed for one finding."""
    found = re.search(rf"^{re.escape(finding)}: .*?(?=^\S|\Z)", printed, re.S | re.M)
    assert found, f"{finding} not in:\n{printed}"
    return found.group(0)


def test_power_prints_the_sd_and_seeds_needed_of_each_recovered_claim(run, capsys):
    assert main(["power", str(run), "--effect", "1.0"]) == 0
    printed = capsys.readouterr().out
    curves = np.load(run / "curves.npz")
    summary = json.loads((run / "summary.json").read_text())
    d = curves["factored"][:, 0].sum(axis=-1) - curves["none"].sum(axis=-1)  # factored after 1 task vs none
    assert d.mean() == pytest.approx(summary["findings"]["factored_beats_none_after_1_task"]["difference"])
    sd = d.std(ddof=1)
    effect = d.mean() / sd
    text = block(printed, "factored_beats_none_after_1_task")
    assert "a = factored[:, 0], b = none" in text
    assert f"sd = {sd:.4g}," in text and f"observed effect = {effect:.4g} sd" in text
    observed = f"at the observed effect {brute_force_seeds(effect)};" if effect > 0 else "never"
    assert observed in text
    assert f"at effect 1 sd {brute_force_seeds(1.0)}" in text
    # the rise from 1 to 2 tasks: two columns of the same array
    rise = curves["factored"][:, 1].sum(axis=-1) - curves["factored"][:, 0].sum(axis=-1)
    assert f"sd = {rise.std(ddof=1):.4g}," in block(printed, "factored_rises_by_2_tasks")
    assert "recovered from curves.npz: " in printed and "not recovered: " in printed


def test_the_power_search_is_the_exact_noncentral_t():
    for effect in (0.3, 0.8, 1.5):
        assert seeds_needed(effect) == brute_force_seeds(effect)
    assert seeds_needed(5.0) == MIN_SEEDS  # no claim is made below the minimum, however large the effect
    assert seeds_needed(0.0) is None and seeds_needed(-1.0) is None
    assert power(0.5, 34) >= 0.8 > power(0.5, 33)


def test_a_folder_that_is_not_a_run_is_one_line(tmp_path, capsys):
    assert main(["power", str(tmp_path)]) == 2
    assert "summary.json does not exist" in capsys.readouterr().err


def test_a_gap_claim_is_read_back_from_three_totals(run, capsys):
    """The gap-closed claim, d = (factored - none) - 0.9 (reference - none), is recovered as such."""
    assert main(["power", str(run)]) == 0
    printed = capsys.readouterr().out
    curves = np.load(run / "curves.npz")
    f, none, perfect = (curves[k].sum(axis=-1) for k in ("factored", "none", "perfect"))
    d = (f[:, -1] - none) - 0.9 * (perfect - none)
    text = block(printed, "factored_approaches_perfect_by_2_tasks/to_perfect")
    assert "a = factored[:, 1], b = none | perfect" in text and f"sd = {d.std(ddof=1):.4g}," in text


def test_the_declared_findings_are_planned_at_the_holm_level(run, capsys):
    from factored_skills.power import primary_plan, recover

    summary = json.loads((run / "summary.json").read_text())
    curves = dict(np.load(run / "curves.npz"))
    matched, _ = recover(summary["findings"], curves)
    plan = {row["finding"]: row for row in primary_plan(summary["findings"], matched, 0.5)}
    assert set(plan) == {k for k, v in summary["findings"].items() if isinstance(v, dict) and "p_holm" in v}
    row = plan["learned_phi_beats_random_phi"]
    assert row["family"] == 3 and row["level"] == pytest.approx(ONE_SIDED_LEVEL / 3)
    assert row["seeds_at_effect"] == seeds_needed(0.5, 0.8, ONE_SIDED_LEVEL / 3) > seeds_needed(0.5)
    claims = [m for m in matched if m.path.startswith("learned_phi_beats_random_phi/")]
    assert row["claims"] == len(claims) == 2
    assert row["observed_effect"] == pytest.approx(min(m.effect for m in claims))
    main(["power", str(run)])
    assert "declared findings (each claim at 2.5% / family" in capsys.readouterr().out


def test_the_kitchens_listed_claims_are_read_as_claims():
    from factored_skills.power import claims

    finding = {"f": {"auc_gain_over_none": [1.0, 2.0], "auc_gain_ci95": [[0, 2], [1, 3]], "none_auc": 4.0}}
    found = dict(claims(finding, seeds=5))
    assert found["f/auc_gain_over_none[1]"] == {
        "difference": 2.0,
        "ci95": [1, 3],
        "seeds": 5,
        "claim": "auc_gain_over_none > 0",
    }
    assert list(claims(finding)) == []  # without the run's seed count, only full claims
