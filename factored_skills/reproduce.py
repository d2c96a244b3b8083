"""`factored-skills reproduce --preset quick|paper --out DIR`: every experiment, one Markdown report.

Every experiment of the README runs through the sweep machinery (resumable with ``--resume``, in parallel
with ``--workers``, on a cluster with ``--ray``) into ``DIR/<suite>-<command>/`` with the chosen preset —
the settings chosen on validation layouts — and, where that preset departs from the dissertation, once more
with the dissertation's own settings into ``DIR/<suite>-<command>-dissertation/``, and under every other
reading of :data:`READINGS` (e.g. which options are tested) into ``DIR/<suite>-<command>-<setting>-<value>/``.
``DIR/REPORT.md`` then
holds, per experiment, the table of total reward per method and number of tasks (mean and 95 % CI over
seeds), every finding with its verdict by the stated rule, and the figures.

Each experiment's part of the report is a block between ``<!-- reproduce:NAME -->`` and
``<!-- /reproduce:NAME -->``; the README's results carry the same blocks from a paper run. The report ends
with every line of the README's blocks that this run does not reproduce (with ``--preset paper`` that list
should be empty; with ``quick`` it lists everything, as the budgets differ).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from factored_skills.cli import resolve_spec
from factored_skills.experiments.command_line import parse_args
from factored_skills.experiments.common import prepare_out_dir, write_json
from factored_skills.experiments.spec import run_parsed
from factored_skills.parsing import Parser
from factoring.statistics import RULE
from factoring.sweep.atomic import atomic_write

__all__ = ["DISSERTATION", "EXPERIMENTS", "READINGS", "block", "main", "unreproduced"]

EXPERIMENTS: tuple[tuple[str, str], ...] = (
    ("kitchen", "run"),
    ("grid", "initial"),
    ("grid", "grouping"),
    ("grid", "gridsize"),
    ("grid", "redundant"),
    ("grid", "noisy"),
)

#: The dissertation's own reading of every setting a preset may depart from (per experiment).
DISSERTATION: dict[tuple[str, str], dict[str, Any]] = {
    ("kitchen", "run"): {"max_depth": 0, "single_leaf": "none", "branch": "any", "explore": "transferred", "bearing": False},
    ("grid", "initial"): {"min_impurity_decrease": 0.0},
    ("grid", "grouping"): {"min_impurity_decrease": 0.0},
    ("grid", "gridsize"): {"min_impurity_decrease": 0.0},
    ("grid", "redundant"): {"min_impurity_decrease": 0.0},
    ("grid", "noisy"): {"min_impurity_decrease": 0.0},
}


#: Readings beside the chosen settings that the README reports too: per experiment, settings that change
#: what is measured (not budgets), each run on its own with the preset's other settings.
READINGS: dict[tuple[str, str], tuple[dict[str, Any], ...]] = {
    ("grid", "grouping"): ({"test_options": "own"},),
    ("grid", "gridsize"): ({"test_options": "own"},),
    ("grid", "redundant"): ({"test_options": "own"},),
    ("grid", "noisy"): ({"test_options": "own"}, {"top_level": "abstraction"}),
}


def _reading_folder(name: str, reading: Mapping[str, Any]) -> str:
    """``grid-noisy-top-level-abstraction`` for the reading ``{"top_level": "abstraction"}``."""
    return "-".join([name, *(f"{k.replace('_', '-')}-{v}" for k, v in reading.items())])


def _name(suite: str, command: str) -> str:
    return f"{suite}-{command}"


def _number(value: Any) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            return "–"
        return f"{value:,.0f}" if abs(value) >= 100 else f"{value:.2f}"
    return "–" if value is None else str(value)


def _interval(entry: Mapping[str, Any]) -> str:
    low, high = entry.get("ci95", [None, None])
    return f"{_number(entry['mean'])} [{_number(low)}, {_number(high)}]"


def methods_table(summary: Mapping[str, Any]) -> list[str]:
    """Total reward (mean [95 % CI] over seeds) per method and column (tasks, or N added variables)."""
    methods = summary["methods"]
    columns = sorted(next(iter(methods.values())), key=int)
    head = "N" if "n_values" in summary else "n"
    lines = [
        "| method | " + " | ".join(f"{head} = {c}" for c in columns) + " |",
        "|---|" + "---|" * len(columns),
    ]
    for method, per_column in methods.items():
        lines.append(f"| {method} | " + " | ".join(_interval(per_column[c]["total_reward"]) for c in columns) + " |")
    return lines


def findings_table(findings: Mapping[str, Any]) -> list[str]:
    """Every finding with a verdict: its name, reproduced?, and the paired difference [95 % CI] if any."""
    lines = ["| finding | reproduced? | paired difference [95 % CI] |", "|---|---|---|"]
    for name, entry in findings.items():
        if not isinstance(entry, Mapping) or "reproduced" not in entry:
            continue
        if "difference" in entry:
            low, high = entry["ci95"]
            detail = f"{_number(entry['difference'])} [{_number(low)}, {_number(high)}]"
        else:
            detail = "see summary.json"
        lines.append(f"| {name} | {_number(entry['reproduced'])} | {detail} |")
    return lines


def block(name: str, preset: str, runs: Mapping[str, Mapping[str, Any]], figures: Sequence[str]) -> list[str]:
    """The report's block for one experiment: tables of every run (chosen settings, dissertation's)."""
    lines = [f"<!-- reproduce:{name} -->", f"*{name}, preset `{preset}`*", ""]
    for label, summary in runs.items():
        lines += [f"**{label}** (`{summary['_out']}`)", "", *methods_table(summary), "", *findings_table(summary["findings"]), ""]
    lines += [f"![{Path(f).stem}]({f})" for f in figures]
    lines.append(f"<!-- /reproduce:{name} -->")
    return lines


def _blocks(text: str) -> dict[str, list[str]]:
    found: dict[str, list[str]] = {}
    current: str | None = None
    for line in text.splitlines():
        if line.startswith("<!-- reproduce:") and line.endswith("-->"):
            current = line[len("<!-- reproduce:") : -len("-->")].strip()
            found[current] = []
        elif current is not None and line.startswith(f"<!-- /reproduce:{current}"):
            current = None
        elif current is not None:
            found[current].append(line)
    return found


def unreproduced(readme: str, report: str) -> list[str]:
    """Lines of the README's reproduce blocks that the report's blocks do not contain."""
    ours = _blocks(report)
    missing = []
    for name, lines in _blocks(readme).items():
        have = set(ours.get(name, []))
        missing += [f"{name}: {line}" for line in lines if line.strip() and not line.startswith("*") and line not in have]
    return missing


def main(argv: Sequence[str]) -> int:
    parser = Parser(prog="factored-skills reproduce", description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--preset", choices=["quick", "paper"], default="quick")
    parser.add_argument("--out", default="results/reproduce", help="output folder (one subfolder per run)")
    parser.add_argument("--only", default="", help="comma-separated experiments to run, e.g. 'grid-initial,kitchen-run'")
    parser.add_argument("--dissertation", choices=["true", "false"], default="true", help="also run the dissertation's settings")
    parser.add_argument("--readings", choices=["true", "false"], default="true", help="also run every other reading (READINGS)")
    parser.add_argument("--readme", default=str(Path(__file__).resolve().parents[1] / "README.md"), help="README to compare with")
    parser.add_argument("--workers", default=None, help="local worker processes (default: one per core)")
    parser.add_argument("--ray", default=None, metavar="ADDRESS")
    parser.add_argument("--resume", action="store_true")
    options = parser.parse_args(list(argv))
    chosen = [(s, c) for s, c in EXPERIMENTS if not options.only or _name(s, c) in options.only.split(",")]
    unknown = set(filter(None, options.only.split(","))) - {_name(s, c) for s, c in EXPERIMENTS}
    if unknown:
        raise ValueError(f"--only: unknown experiments {sorted(unknown)} (known: {', '.join(_name(*e) for e in EXPERIMENTS)})")
    execution_flags = ["--workers", options.workers] if options.workers else []
    execution_flags += ["--ray", options.ray] if options.ray else []
    execution_flags += ["--resume"] if options.resume else []
    plans = []  # every run is parsed and checked before anything is written
    for suite, command in chosen:
        spec = resolve_spec(suite, command)
        args, execution = parse_args(spec.args, ["--preset", options.preset, *execution_flags], f"reproduce {suite} {command}", spec.presets)
        name = _name(suite, command)
        runs = [("chosen settings (validation)", name, args)]
        departs = {k: v for k, v in DISSERTATION[(suite, command)].items() if getattr(args, k) != v}
        if options.dissertation == "true" and departs:
            label = "dissertation's settings: " + ", ".join(f"{k}={v}" for k, v in departs.items())
            runs.append((label, f"{name}-dissertation", replace(args, **departs)))
        for reading in READINGS.get((suite, command), ()) if options.readings == "true" else ():
            label = "reading: " + ", ".join(f"{k}={v}" for k, v in reading.items())
            runs.append((label, _reading_folder(name, reading), replace(args, **reading)))
        for _, _, run_args in runs:
            spec.check(run_args)
        plans.append((suite, command, spec, execution, runs))
    root = prepare_out_dir(options.out)
    lines = [f"# factored-skills reproduce --preset {options.preset}", "", f"Statistics rule: {RULE}.", ""]
    for suite, command, spec, execution, runs in plans:
        name = _name(suite, command)
        summaries: dict[str, dict[str, Any]] = {}
        figures: list[str] = []
        for i, (label, folder, run_args) in enumerate(runs):
            print(f"\nreproduce: {name} ({label}) -> {root / folder}", flush=True)
            outputs = run_parsed(spec, replace(run_args, out=str(root / folder)), execution)
            summaries[label] = {**outputs.summary, "_out": folder}
            if i == 0:
                figures = sorted(os.path.relpath(p, root) for p in (root / folder).glob("*.png"))[:4]
        lines += [f"## {name}", "", *block(name, options.preset, summaries, figures), ""]
    report = "\n".join(lines)
    readme = Path(options.readme)
    missing = unreproduced(readme.read_text(encoding="utf-8"), report) if readme.is_file() else []
    lines += ["## README numbers this run does not reproduce", ""]
    lines += [f"- {m}" for m in missing] or ["(none)"]
    text = "\n".join(lines) + "\n"
    atomic_write(root / "REPORT.md", lambda tmp: Path(tmp).write_text(text, encoding="utf-8"), ".md")
    write_json(root / "reproduce.json", {"preset": options.preset, "unreproduced": missing})
    print(f"\nwrote {root / 'REPORT.md'}: {len(missing)} README line(s) not reproduced by this run")
    return 0
