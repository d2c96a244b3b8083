"""``summary.md``: the total-reward table of a ``summary.json`` in Markdown, to paste or read on a forge.

One row per method, one column per number of training tasks (training kitchens in the kitchen run; the
number N of added variables in grid redundant / noisy), each cell the total reward (area under the
learning curve) as mean ± std over seeds. It is built from ``summary.json``'s ``methods`` alone, so any
experiment that follows that convention gets one.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

__all__ = ["summary_markdown"]


def _column(summary: Mapping[str, Any], key: str) -> str:
    if "n_values" in summary:
        return f"N = {key}"
    unit = "kitchen" if str(summary.get("experiment", "")).startswith("kitchen") else "task"
    return f"{key} {unit}{'s' * (key != '1')}"


def _cell(value: Any) -> str:
    try:
        text = f"{value['mean']:,.0f} ± {value['std']:,.0f}"
    except (KeyError, TypeError, ValueError):
        return "n/a"  # a null (non-finite) mean or std
    return f"{text} ({value['note']})" if value.get("note") else text  # e.g. a partly imputed curve


def summary_markdown(summary: Mapping[str, Any], metric: str = "total_reward") -> str | None:
    """The table as Markdown text, or ``None`` when the summary has no ``methods[method][n][metric]``."""
    methods = summary.get("methods")
    if not isinstance(methods, Mapping) or not methods:
        return None
    first = next(iter(methods.values()))
    if not isinstance(first, Mapping) or not first:
        return None
    columns = list(first)
    if not all(isinstance(first[c], Mapping) and metric in first[c] for c in columns):
        return None
    seeds = summary.get("seeds")
    over = f"{len(seeds)} seeds" if isinstance(seeds, list) else "seeds"
    if "n_values" in summary:
        across = "number N of added variables (after every training task)"
    else:
        kitchen = str(summary.get("experiment", "")).startswith("kitchen")
        across = (
            f"number of training {'kitchens' if kitchen else 'tasks'} (the baselines do not depend on it)"
        )
    lines = [
        f"# {summary.get('experiment', 'experiment')}: total reward",
        "",
        (
            f"Total reward (area under the learning curve), mean ± std over {over}, per method and {across}. "
            "Every key of `summary.json` is defined in its `readme` entry."
        ),
        "",
        "| method | " + " | ".join(_column(summary, c) for c in columns) + " |",
        "|---|" + "---|" * len(columns),
    ]
    for method, per_column in methods.items():
        cells = [_cell(per_column.get(c, {}).get(metric)) for c in columns]
        lines.append(f"| {method} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
