"""The files and the printed summary of an experiment, gathered first and then written in one place.

An experiment's ``report`` returns :class:`Outputs`; :func:`write_outputs` writes them into ``--out`` —
``curves.npz`` (with its ``curves_readme`` entry), ``summary.json`` and ``factored_sets.json`` (each with
a ``readme`` entry defining its keys, from :mod:`.definitions`), ``summary.md`` (the total-reward table
in Markdown), the stored files (the kitchen's filmed frames), then every figure — each file atomically,
and prints the summary lines and the list of every file written. Two writers of one path are a
programming error (the second would silently replace the first's file): :func:`write_outputs` raises
:class:`DuplicateOutput` naming the path. The line builders here (:func:`table_lines`, :func:`phi_lines`, :func:`findings_lines`)
are shared by every experiment so their tables read alike.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath
from typing import Any

import numpy as np

from factored_skills.experiments.plumbing import format_phi, write_json, write_npz
from factored_skills.experiments.result_readme import readme_for
from factored_skills.experiments.summary_markdown import summary_markdown
from factoring.statistics import verdict_of
from factoring.sweep.atomic import write_bytes

__all__ = [
    "DuplicateOutput",
    "Outputs",
    "consensus_lines",
    "findings_lines",
    "number",
    "paired_differences",
    "phi_lines",
    "table_lines",
    "write_outputs",
]

Figure = Callable[[], "Path | Sequence[Path]"]


@dataclass
class Outputs:
    """What one experiment writes: documents, arrays, files, figures (drawn when written) and printed lines."""

    summary: dict[str, Any]
    factored_sets: dict[str, Any]
    curves: dict[str, np.ndarray]
    curves_readme: str
    figures: list[Figure] = field(default_factory=list)
    lines: list[str] = field(default_factory=list)
    files: dict[str, bytes] = field(default_factory=dict)
    """Files written as they are, by path relative to ``--out`` (``frames/agent_000.png``: the kitchen's
    filmed frames, made by a unit of the run and kept in its result store)."""


class DuplicateOutput(RuntimeError):
    """Two writers of one output path: the second would replace the first's file (a programming error)."""


def _relative_file(name: str) -> PurePosixPath:
    """A stored file's path relative to ``--out``: plain names below it, never absolute or climbing out."""
    path = PurePosixPath(name)
    if not name or path.is_absolute() or any(part in ("", ".", "..") for part in name.split("/")):
        raise ValueError(f"an output file must be a plain path inside --out, got {name!r}")
    return path


class _Written:
    """The paths written so far, in order; a second writer of one of them is refused."""

    def __init__(self) -> None:
        self.paths: list[Path] = []
        self._writers: dict[Path, str] = {}

    def add(self, path: Path, writer: str) -> None:
        key = Path(os.path.abspath(path))
        if key in self._writers:
            raise DuplicateOutput(f"{path} is written twice: by {self._writers[key]} and by {writer}")
        self._writers[key] = writer
        self.paths.append(path)


def write_outputs(outputs: Outputs, out: Path, quiet: bool = False) -> list[Path]:
    """Write ``outputs`` into ``out`` and print the summary; return the paths written.

    ``summary.json`` and ``factored_sets.json`` get a ``readme`` entry defining the keys they hold; with
    ``quiet`` only the list of files is printed (no status line, no summary). A path that two writers
    produce (two figures, a figure and a document) raises :class:`DuplicateOutput`; the stored files'
    paths are checked before anything is written.
    """
    written = _Written()
    files = {out / _relative_file(name): data for name, data in outputs.files.items()}
    for name in ("curves.npz", "summary.json", "factored_sets.json", "summary.md"):
        if out / name in files:
            raise DuplicateOutput(f"{out / name} is written twice: by write_outputs and as a stored file")
    written.add(
        write_npz(out / "curves.npz", {**outputs.curves, "curves_readme": np.array(outputs.curves_readme)}),
        "write_outputs",
    )
    written.add(
        write_json(
            out / "summary.json", {**outputs.summary, "readme": readme_for(outputs.summary, "summary")}
        ),
        "write_outputs",
    )
    written.add(
        write_json(
            out / "factored_sets.json",
            {**outputs.factored_sets, "readme": readme_for(outputs.factored_sets, "factored_sets")},
        ),
        "write_outputs",
    )
    markdown = summary_markdown(outputs.summary)
    if markdown is not None:
        written.add(write_bytes(out / "summary.md", markdown.encode("utf-8")), "write_outputs")
    for path, data in files.items():
        written.add(write_bytes(path, bytes(data)), "the stored files")
    if outputs.figures and not quiet:
        print(f"writing figures ({len(outputs.figures)} drawings) ...", file=sys.stderr, flush=True)
    for number, figure in enumerate(outputs.figures):
        drawn = figure()
        for path in [drawn] if isinstance(drawn, Path) else drawn:
            written.add(path, f"figure {number} ({getattr(figure, '__qualname__', figure)})")
    paths = written.paths
    if not quiet:
        print("\n".join(outputs.lines))
        print()
    print("wrote:")
    for path in paths:
        print(f"  {path}")
    return paths


def table_lines(
    table: Mapping[str, Mapping[str, Mapping[str, Mapping[str, float]]]],
    columns: Sequence[int],
    column: str = "n",
    metric: str = "total_reward",
    methods: Iterable[str] | None = None,
) -> list[str]:
    """``metric`` (mean ± std) per method and column (number of tasks, or N added variables); a cell whose
    entry carries a ``note`` (a partly filled curve) is marked ``*`` and its note printed below the table."""
    lines = [f"{'method':<24}" + "".join(f"{column + '=' + str(c):>22}" for c in columns)]
    notes: list[str] = []
    for method in methods if methods is not None else table:
        cells = []
        for c in columns:
            value = table[method][str(c)][metric]
            mark = "*" if value.get("note") else " "
            cells.append(f"{value['mean']:>12.0f}{mark}±{value['std']:<8.0f}")
            if value.get("note"):
                notes.append(f"  * {method}, {column}={c}: {value['note']}")
        lines.append(f"{method:<24}" + "".join(cells))
    return lines + notes


def phi_lines(
    title: str,
    sets: Mapping[str, Sequence[str]],
    before: Mapping[str, Sequence[str]] | None = None,
    compact: Sequence[str] = ("v",),
) -> list[str]:
    """φ of every option, one per line (``before -> after`` grouping when ``before`` is given)."""
    lines = [title]
    for option in sorted(sets):
        phi = format_phi(sets[option], compact)
        if before is not None:
            phi = f"{format_phi(before[option], compact)} -> {phi}"
        lines.append(f"  phi({option}) = {phi}")
    return lines


def consensus_lines(
    title: str, consensus: Mapping[str, Mapping[str, Any]], compact: Sequence[str] = ("v",)
) -> list[str]:
    """The most common φ per option over seeds, with how many seeds agree."""
    lines = [title]
    for option, entry in consensus.items():
        phi = format_phi(entry["most_common"], compact)
        lines.append(f"  phi({option}) = {phi}  [{entry['seeds']}/{entry['of']} seeds]")
    return lines


def _rounded(value: Any) -> Any:
    if isinstance(value, float):
        return float(f"{value:.4g}")
    if isinstance(value, Mapping):
        return {k: _rounded(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_rounded(v) for v in value]
    return value


def number(value: Any) -> str:
    """A table cell: yes/no, thousands separated above 100, 2 decimals below, – for none or non-finite."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            return "–"
        return f"{value:,.0f}" if abs(value) >= 100 else f"{value:.2f}"
    return "–" if value is None else str(value)


def paired_differences(entry: Mapping[str, Any], columns: Sequence[str] = (), path: str = "") -> list[str]:
    """Every paired difference [95 % CI] inside one finding, labelled by where it sits.

    Two shapes occur: a claim ``{"difference", "ci95", ...}`` (the grid experiments, nested per method, N or
    comparison), and a pair of keys ``K_ci95`` / ``K...`` holding one value per number of tasks or a single
    value (the kitchen: ``auc_gain_ci95`` beside ``auc_gain_over_none``).
    """
    if "difference" in entry and "ci95" in entry:
        low, high = entry["ci95"]
        return [f"{path or 'a - b'}: {number(entry['difference'])} [{number(low)}, {number(high)}]"]
    details: list[str] = []
    for key, value in entry.items():
        if isinstance(value, Mapping):
            details += paired_differences(value, columns, f"{path}/{key}" if path else key)
        elif key.endswith("_ci95"):
            stem = key[: -len("_ci95")]
            partner = next(
                (k for k in entry if k.startswith(stem) and k != key and not k.endswith("_ci95")), None
            )
            if partner is None:
                continue
            means, intervals = entry[partner], value
            if not isinstance(means, list):
                means, intervals, labels = [means], [intervals], [partner]
            elif len(columns) == len(means):
                labels = [f"{partner} n = {c}" for c in columns]
            else:
                labels = [f"{partner} [{i}]" for i in range(len(means))]
            for label, mean, (low, high) in zip(labels, means, intervals):
                details.append(f"{label}: {number(mean)} [{number(low)}, {number(high)}]")
    return details


def findings_lines(
    findings: Mapping[str, Any], skip: Sequence[str] = (), seeds: int | None = None
) -> list[str]:
    """Each finding: ``name: reproduced? yes/no/too few seeds``, then one line per paired difference [95 % CI].

    The verdict is :func:`factoring.statistics.verdict_of`: a finding not reproduced because it had fewer
    seeds than the rule needs reads "too few seeds", never "no" (``seeds``: the run's seed count, for
    findings that keep none). Findings without a verdict (counts, notes) are one line of their numbers,
    rounded to 4 digits.
    """
    lines = ["", "findings:"]
    for name, value in findings.items():
        if name in skip:
            continue
        if isinstance(value, Mapping) and "reproduced" in value:
            lines.append(f"  {name}: reproduced? {verdict_of(value, seeds)}")
            lines += [f"    {detail}" for detail in paired_differences(value)]
            facts = {
                k: v
                for k, v in value.items()
                if k not in ("reproduced", "verdict") and not isinstance(v, Mapping | list)
            }
            if facts:
                lines.append("    " + ", ".join(f"{k} = {_rounded(v)}" for k, v in facts.items()))
        else:
            lines.append(f"  {name}: {_rounded(value)}")
    return lines
