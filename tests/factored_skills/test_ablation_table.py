"""The ablation table: gap closed and the paired difference to no options, from a run's curves."""

from __future__ import annotations

import numpy as np
import pytest

from factored_skills.experiments.grid.ablation_table import gap_closed, gap_row, main


def curves(shift: float) -> dict[str, np.ndarray]:
    """6 seeds, 3 tasks, 4 episodes: none at 0, perfect at 10 per episode, factored at ``shift`` per task."""
    seeds = np.arange(6, dtype=float)[:, None]
    factored = np.stack([np.full((6, 4), shift * n) + seeds[:, :1] * 0.01 for n in (1, 2, 3)], axis=1)
    return {
        "none": np.zeros((6, 4)) + seeds * 0.001,
        "perfect": np.full((6, 4), 10.0),
        "factored_t1": factored,
        "factored_half": factored * 0.5,
    }


def test_gap_closed_is_the_share_of_the_gap():
    assert gap_closed(np.array([5.0]), np.array([0.0]), np.array([10.0])) == pytest.approx(0.5)
    with pytest.raises(ValueError, match="gap"):
        gap_closed(np.array([5.0]), np.array([1.0]), np.array([1.0]))


def test_gap_row_rises_with_tasks_and_compares_with_none():
    row = gap_row(curves(2.0), "factored_t1", tasks=(1, 3, 6))
    assert list(row["gap_closed"]) == [1, 3]  # a run of 3 tasks has no 6
    assert row["gap_closed"][1] == pytest.approx(0.2, abs=0.01)
    assert row["gap_closed"][3] == pytest.approx(0.6, abs=0.01)
    assert row["vs_none_after_1"]["reproduced"] and row["vs_none_after_1"]["difference"] > 0
    assert row["rise_to_last"]["reproduced"] and row["rise_to_last"]["difference"] == pytest.approx(16.0)
    assert not gap_row(curves(-1.0), "factored_t1")["vs_none_after_1"]["reproduced"]


def test_main_prints_a_row_per_threshold_and_refuses_bad_input(tmp_path, capsys):
    np.savez(tmp_path / "curves.npz", **curves(2.0))
    assert main([f"portable={tmp_path}"]) == 0
    table = capsys.readouterr().out
    assert "| portable | t=1 | 0.20 / 0.60 |" in table and "| portable | t=50% |" in table
    assert main([f"missing={tmp_path / 'nothing'}"]) == 2
    assert main(["no-label"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(line.startswith("error: ") for line in err)
