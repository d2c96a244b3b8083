"""A claim with fewer seeds than the rule needs prints as "too few seeds", never as a negative finding."""

from __future__ import annotations

import numpy as np

from factored_skills.experiments.outputs import findings_lines
from factored_skills.reproduce import findings_table
from factoring.statistics import paired_claim

FEW = paired_claim(np.array([3.0, 5.0, 4.0]), np.zeros(3), "greater")
ENOUGH_BUT_NOISE = paired_claim(np.array([1.0, -1.0, 0.5, -0.5, 0.2, -0.2]), np.zeros(6), "greater")
FINDINGS = {
    "single": {**FEW, "factored_auc": 4.0},
    "nested": {"reproduced": False, "after_1_task": FEW, "after_2_tasks": FEW},
    "failed": {**ENOUGH_BUT_NOISE},
    "kitchen_style": {"reproduced": False, "auc_gain_over_none": [4.0], "auc_gain_ci95": [[1.5, 6.5]]},
    "rule": "a note",
}


def test_findings_lines_say_too_few_seeds_not_no():
    lines = findings_lines(FINDINGS)
    assert "  single: reproduced? too few seeds" in lines
    assert "  nested: reproduced? too few seeds" in lines
    assert "  failed: reproduced? no" in lines
    assert "  kitchen_style: reproduced? no" in lines  # keeps no seed count ...
    assert "  kitchen_style: reproduced? too few seeds" in findings_lines(FINDINGS, seeds=3)  # ... the run's
    assert not any("verdict =" in line for line in lines)  # the verdict is the heading, not repeated


def test_the_reproduce_table_says_too_few_seeds():
    rows = findings_table(FINDINGS, seeds=3)
    assert rows[2].startswith("| single | exploratory | too few seeds |")
    assert rows[3].startswith("| nested | exploratory | too few seeds |")
    assert rows[4].startswith("| failed | exploratory | no |")
    assert rows[5].startswith("| kitchen_style | exploratory | too few seeds |")
