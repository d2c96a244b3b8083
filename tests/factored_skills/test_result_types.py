"""Every experiment's results survive the result store: ``report`` rebuilds the run's exact summary.

The store's codec rebuilds only the dataclasses listed in :mod:`factored_skills.result_types`; a unit
result holding another one fails when saved. Running each grid experiment on a tiny budget, then
``report`` from its store alone, checks both that the list is complete and that decoding is exact
(``summary.json`` byte for byte). The kitchen run has the same check in ``test_sweeps.py``.
"""

from __future__ import annotations

import dataclasses

import pytest

from factored_skills.cli import main
from factored_skills.result_types import RESULT_CODEC, RESULT_TYPES
from factoring.sweep.codec import _allowed_class

TINY = ["--seeds", "1", "--train-domains", "2", "--test-domains", "1", "--episodes", "10", "--max-steps", "40"]  # fmt: skip


def test_every_listed_result_type_is_an_importable_dataclass():
    for name in RESULT_TYPES:
        assert dataclasses.is_dataclass(_allowed_class(name, RESULT_CODEC.types)), name


@pytest.mark.parametrize(
    "command",
    [["grid", "initial"], ["grid", "grouping"], ["grid", "gridsize"], ["grid", "redundant", "--n-values", "0,2"],
     ["grid", "noisy", "--n-values", "0,2"]],
    ids=lambda c: c[1],
)  # fmt: skip
def test_report_rebuilds_each_experiments_summary_byte_for_byte_from_the_store(tmp_path, command):
    assert main([*command, *TINY, "--workers", "1", "--out", str(tmp_path)]) == 0
    summary = (tmp_path / "summary.json").read_bytes()
    (tmp_path / "summary.json").unlink()
    assert main(["report", str(tmp_path)]) == 0
    assert (tmp_path / "summary.json").read_bytes() == summary
