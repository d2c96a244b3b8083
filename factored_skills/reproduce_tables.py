"""The tables of a `reproduce` report: each run's methods table and findings table.

Apart from :mod:`factored_skills.reproduce` so the report's other writers (the documented commands' blocks,
:mod:`factored_skills.reproduce_documented`) use them without importing the command itself.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from factored_skills.experiments.outputs import number, paired_differences
from factoring.statistics import verdict_of

__all__ = ["MAX_DETAILS", "findings_table", "methods_table", "seed_count", "table_columns"]


def _interval(entry: Mapping[str, Any]) -> str:
    low, high = entry.get("ci95", [None, None])
    text = f"{number(entry['mean'])} [{number(low)}, {number(high)}]"
    return f"{text} ({entry['note']})" if entry.get("note") else text  # e.g. a partly imputed curve


def table_columns(summary: Mapping[str, Any]) -> list[str]:
    """The table's columns: numbers of tasks, or of added variables, in increasing order."""
    return sorted(next(iter(summary["methods"].values())), key=int)


def seed_count(summary: Mapping[str, Any]) -> int | None:
    """How many seeds the run had (``seeds``: the seed numbers, or their count), None if it does not say."""
    seeds = summary.get("seeds")
    if isinstance(seeds, list):
        return len(seeds)
    return seeds if isinstance(seeds, int) and not isinstance(seeds, bool) else None


def methods_table(summary: Mapping[str, Any]) -> list[str]:
    """Total reward (mean [95 % CI] over seeds) per method and column (tasks, or N added variables)."""
    methods = summary["methods"]
    columns = table_columns(summary)
    head = "N" if "n_values" in summary else "n"
    lines = [
        "| method | " + " | ".join(f"{head} = {c}" for c in columns) + " |",
        "|---|" + "---|" * len(columns),
    ]
    for method, per_column in methods.items():
        lines.append(
            f"| {method} | " + " | ".join(_interval(per_column[c]["total_reward"]) for c in columns) + " |"
        )
    return lines


MAX_DETAILS = 6
"""Paired differences shown per finding in the report; the rest are counted and left to ``summary.json``."""


def _p_cell(entry: Mapping[str, Any]) -> str:
    """``p`` of a declared finding, raw and Holm-adjusted (``–`` for one that has none)."""
    if "p_holm" not in entry:
        return "–"
    return f"{entry['p_value']:.2g} / {entry['p_holm']:.2g}"


def findings_table(
    findings: Mapping[str, Any], columns: Sequence[str] = (), seeds: int | None = None
) -> list[str]:
    """Every finding with a verdict: its name, its role (primary: declared before the run and run at its
    primary reading; exploratory otherwise), reproduced? (yes / no / too few seeds, by
    :func:`factoring.statistics.verdict_of`, the declared findings' from their Holm-adjusted p; ``seeds``
    the run's seed count), the declared findings' raw and Holm-adjusted p, its paired differences [95 % CI].
    The primary findings come first."""
    lines = [
        "| finding | role | reproduced? | p / Holm p | paired difference [95 % CI] |",
        "|---|---|---|---|---|",
    ]
    entries = [(n, e) for n, e in findings.items() if isinstance(e, Mapping) and "reproduced" in e]
    entries.sort(key=lambda item: item[1].get("role") != "primary")  # stable: primaries first
    for name, entry in entries:
        details = paired_differences(entry, columns)
        shown = details[:MAX_DETAILS]
        if len(details) > MAX_DETAILS:
            shown.append(f"{len(details) - MAX_DETAILS} more in summary.json")
        role = entry.get("role", "exploratory")
        lines.append(
            f"| {name} | {role} | {verdict_of(entry, seeds)} | {_p_cell(entry)} | {'; '.join(shown) or '–'} |"
        )
    return lines
