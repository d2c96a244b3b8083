"""`python -m factored_skills.experiments.grid.ablation_table LABEL=OUT ...`: the gap each reading closes.

An ablation of the local-view readings (§4.4; portable options among them) is a set of ``grid grouping``
runs that differ in one setting each. This table reads their ``curves.npz`` and gives, per run and
grouping threshold, the *gap closed* after ``n`` training tasks,

    (AUC of the factored options − AUC of no options) / (AUC of perfect options − AUC of no options),

with AUCs averaged over seeds (0 = no better than primitives, 1 = as good as the test domain's own optimal
options), the paired difference to no options after 1 task and the rise from 1 task to the last, each
with its 95 % t interval (:func:`factoring.statistics.paired_claim`, seeds paired). It runs nothing;
a missing or foreign file is one error line and exit status 2.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from factoring.statistics import paired_claim

__all__ = ["gap_closed", "gap_row", "main", "markdown"]

THRESHOLD_CURVES = {"t=1": "factored_t1", "t=50%": "factored_half"}
TASKS = (1, 3, 6)


def gap_closed(factored_auc: np.ndarray, none_auc: np.ndarray, perfect_auc: np.ndarray) -> float:
    """The share of the gap between no options and perfect options that the factored AUC closes."""
    gap = float(perfect_auc.mean() - none_auc.mean())
    if gap <= 0:
        raise ValueError("perfect options do not beat no options here: the gap is not defined")
    return float(factored_auc.mean() - none_auc.mean()) / gap


def gap_row(curves: Mapping[str, np.ndarray], key: str, tasks: Sequence[int] = TASKS) -> dict[str, object]:
    """Gap closed after each of ``tasks`` (those the run has), the paired difference to none after 1 task
    and the paired rise of the AUC from 1 task to the last."""
    auc = np.asarray(curves[key]).sum(axis=2)  # (seeds, tasks)
    none, perfect = np.asarray(curves["none"]).sum(axis=1), np.asarray(curves["perfect"]).sum(axis=1)
    shown = [n for n in tasks if n <= auc.shape[1]]
    return {
        "gap_closed": {n: gap_closed(auc[:, n - 1], none, perfect) for n in shown},
        "vs_none_after_1": paired_claim(auc[:, 0], none, "greater"),
        "rise_to_last": paired_claim(auc[:, -1], auc[:, 0], "greater"),
    }


def markdown(runs: Mapping[str, Mapping[str, np.ndarray]], tasks: Sequence[int] = TASKS) -> str:
    """One row per run and threshold: gap closed after ``tasks``, AUC − none after 1 task and AUC after the
    last task − after 1 [95 % CI]."""
    lines = [
        "| reading | threshold | gap closed after " + " / ".join(map(str, tasks)) + " tasks "
        "| AUC − none after 1 task [95 % CI] | AUC last − 1 task [95 % CI] | seeds |",
        "|---|---|---|---|---|---|",
    ]

    def with_ci(claim: Mapping[str, object]) -> str:
        low, high = claim["ci95"]  # type: ignore[misc]
        return f"{claim['difference']:+,.0f} [{low:+,.0f}, {high:+,.0f}]"

    for label, curves in runs.items():
        for threshold, key in THRESHOLD_CURVES.items():
            row = gap_row(curves, key, tasks)
            gaps = " / ".join(f"{g:.2f}" for g in row["gap_closed"].values())  # type: ignore[union-attr]
            first, rise = row["vs_none_after_1"], row["rise_to_last"]
            seeds = first["seeds"]  # type: ignore[index]
            cells = (label, threshold, gaps, with_ci(first), with_ci(rise), seeds)  # type: ignore[arg-type]
            lines.append("| " + " | ".join(map(str, cells)) + " |")
    return "\n".join(lines)


def load(spec: str) -> tuple[str, dict[str, np.ndarray]]:
    """``LABEL=OUT`` -> the label and the run's curves (ValueError naming what is wrong)."""
    label, sep, folder = spec.partition("=")
    if not sep or not label or not folder:
        raise ValueError(f"{spec!r}: give each run as LABEL=OUT (a grid grouping output folder)")
    path = Path(folder) / "curves.npz"
    if not path.is_file():
        raise ValueError(f"{path}: no such file (is {folder} a finished grid grouping run?)")
    with np.load(path) as data:
        curves = {name: data[name] for name in data.files}
    missing = [name for name in ("none", "perfect", *THRESHOLD_CURVES.values()) if name not in curves]
    if missing:
        raise ValueError(f"{path}: lacks {', '.join(missing)} (not a grid grouping run)")
    return label, curves


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__.strip().splitlines()[0])
        return 0 if argv else 2
    try:
        runs = dict(load(spec) for spec in argv)
        print(markdown(runs))
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
