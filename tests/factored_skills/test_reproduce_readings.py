"""`reproduce` runs every declared reading, and a minimum-seed verdict reads "too few seeds" everywhere.

Every primary finding an experiment declares (its preset, the settings chosen on validation, its own
settings) is one of the runs ``reproduce`` makes at that preset, with or without ``--readings``; every
reading the README's results table names is one of the runs with ``--readings true``. A run with fewer
seeds than the rule needs prints "too few seeds", never "no": in the terminal's declared-findings lines,
in ``summary.json``'s verdict and in ``REPORT.md``'s findings table.
"""

from __future__ import annotations

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from factored_skills.cli import resolve_spec
from factored_skills.experiments.grid.arguments import GRID_PRESETS, InitialArgs
from factored_skills.experiments.grid.initial import PRIMARY
from factored_skills.experiments.primary import declare, primary_args, primary_lines
from factored_skills.reproduce import DISSERTATION, EXPERIMENTS, experiment_plans, findings_table
from factoring.statistics import TOO_FEW_SEEDS, paired_claim


def _runs(preset: str, readings: str) -> dict[tuple[str, str], list]:
    options = SimpleNamespace(preset=preset, dissertation="true", readings=readings)
    plans = experiment_plans(options, EXPERIMENTS, [], __import__("pathlib").Path("unused"))
    return {(s, c): [replace(args, out="x") for _, _, args in runs] for s, c, _, _, runs in plans}


@pytest.mark.parametrize("readings", ["true", "false"])
def test_every_declared_primary_reading_is_a_run_of_reproduce(readings):
    runs = {preset: _runs(preset, readings) for preset in ("paper",)}
    for suite, command in EXPERIMENTS:
        spec = resolve_spec(suite, command)
        for primary in spec.primary:
            wanted = replace(primary_args(spec.args, spec.presets, primary, spec.chosen), out="x")
            assert wanted in runs[primary.preset][(suite, command)], (
                f"{suite} {command}: the primary reading of {primary.name} is not run by reproduce "
                f"--preset {primary.preset} --readings {readings}"
            )


#: The readings the README's results table names, as settings beside the paper preset.
README_READINGS = {
    ("kitchen", "run"): [
        {},
        {"variables": "instance", "policy_inputs": "phi"},
        {"variables": "instance"},
        DISSERTATION[("kitchen", "run")],
    ],
    ("grid", "initial"): [{}, {"phi_learner": "cart"}, {"door_initiation": "key_stage"}],
    ("grid", "grouping"): [
        {},
        {"test_options": "own"},
        {"options": "portable", "mapping": "role", "explore": "own"},
    ],
    ("grid", "gridsize"): [{}, {"test_options": "own"}],
    ("grid", "redundant"): [{}, {"test_options": "own"}],
    ("grid", "noisy"): [{}, {"top_level": "abstraction", "min_impurity_decrease": 0.0003}],
}


def test_every_reading_the_readme_names_is_run_with_readings():
    runs = _runs("paper", "true")
    for (suite, command), readings in README_READINGS.items():
        spec = resolve_spec(suite, command)
        base = replace(spec.args(**{k: v for k, v in spec.presets["paper"].items()}), out="x")
        for reading in readings:
            assert replace(base, **reading) in runs[(suite, command)], f"{suite} {command}: {reading}"


def test_a_minimum_seed_verdict_reads_too_few_seeds_in_the_terminal_summary_and_report():
    rng = np.random.default_rng(3)
    base = rng.normal(0.0, 1.0, 3)
    few = {p.key(InitialArgs()): paired_claim(base + 9.0, base, "greater") for p in PRIMARY[:1]}
    args = replace(InitialArgs(), seeds=3)
    labelled = declare(PRIMARY[:1], args, GRID_PRESETS, few)
    (entry,) = labelled.values()
    assert entry["verdict"] == TOO_FEW_SEEDS and entry["reproduced"] is False
    assert entry["verdict_unadjusted"] == TOO_FEW_SEEDS
    assert any(f"reproduced? {TOO_FEW_SEEDS}" in line for line in primary_lines(labelled))
    assert not any("reproduced? no" in line for line in primary_lines(labelled))
    rows = findings_table(labelled, seeds=3)
    assert f"| {TOO_FEW_SEEDS} |" in rows[2] and "| no |" not in rows[2]
