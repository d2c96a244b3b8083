"""`factored-skills reproduce --preset quick|paper --out DIR`: every experiment, one Markdown report.

Every documented experiment runs through the sweep machinery (resumable with ``--resume``, in parallel
with ``--workers``, on a cluster with ``--ray``) into ``DIR/<suite>-<command>/`` with the chosen preset —
the settings chosen on validation layouts — and, where that preset departs from the dissertation, once more
with the dissertation's own settings into ``DIR/<suite>-<command>-dissertation/``, and under every other
reading of :data:`READINGS` (e.g. which options are tested) into ``DIR/<suite>-<command>-<setting>-<value>/``.
``DIR/REPORT.md`` then
holds, per experiment, the table of total reward per method and number of tasks (mean and 95 % CI over
seeds), every finding with its verdict by the stated rule, and the figures.

Each experiment's part of the report is a block between ``<!-- reproduce:NAME -->`` and
``<!-- /reproduce:NAME -->``; the documentation's results pages (every ``*.md`` under ``docs/`` that holds
such blocks) carry the same blocks from a paper run. The report ends with every line of those blocks that
this run does not reproduce (with ``--preset paper`` that list should be empty; with ``quick`` it lists
everything, as the budgets differ). ``--readme PATH`` compares with another Markdown file or folder, and
``--paste-into PATH [PATH ...]`` (files, or folders of ``*.md`` pages) writes the report's blocks into them.
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from factored_skills.cli import resolve_spec
from factored_skills.experiments.command_line import parse_args
from factored_skills.experiments.plumbing import prepare_out_dir, write_json
from factored_skills.experiments.spec import run_parsed
from factored_skills.reproduce_blocks import (
    markdown_pages,
    paste_blocks,
    paste_targets,
    unreproduced,
    write_pasted,
)
from factored_skills.reproduce_documented import (
    DOCUMENTED,
    documented_blocks,
    documented_plans,
    groups_ran,
    run_documented,
)
from factored_skills.reproduce_tables import (
    findings_table,
    methods_table,
    seed_count,
    table_columns,
)
from factored_skills.reproduce_tuning import tuning_block, tuning_plans
from factored_skills.safe_io import check_sub_folder, make_sub_folder
from factored_skills.tool_parsers import DOCS, DOCS_DEFAULT, reproduce_parser
from factoring.statistics import RULE
from factoring.sweep.atomic import atomic_write

__all__ = [
    "DISSERTATION",
    "DOCS",
    "EXPERIMENTS",
    "READINGS",
    "block",
    "main",
    "markdown_pages",
    "paste_blocks",
    "paste_targets",
    "unreproduced",
]

"""The documentation folder whose pages hold the reproduce blocks: ``--readme``'s default."""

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
    ("kitchen", "run"): {
        "max_depth": 0,
        "single_leaf": "none",
        "branch": "any",
        "explore": "transferred",
        "bearing": False,
        "policy_inputs": "phi",
        "variables": "instance",
    },
    ("grid", "initial"): {"min_impurity_decrease": 0.0},
    ("grid", "grouping"): {"min_impurity_decrease": 0.0},
    ("grid", "gridsize"): {"min_impurity_decrease": 0.0},
    ("grid", "redundant"): {"min_impurity_decrease": 0.0},
    ("grid", "noisy"): {"min_impurity_decrease": 0.0},
}


#: Readings beside the chosen settings that the documentation reports too: per experiment, settings that change
#: what is measured (not budgets), each run on its own with the preset's other settings. The settings an
#: experiment's spec says were chosen on validation (``Experiment.chosen``) run as well, always, where the
#: defaults do not carry them.
READINGS: dict[tuple[str, str], tuple[dict[str, Any], ...]] = {
    # objects named per instance (Mug_2), the chosen settings otherwise: what the class-level names add
    # and policies over phi as well (the oracle as an upper bound, under the earlier defaults)
    ("kitchen", "run"): ({"variables": "instance"}, {"variables": "instance", "policy_inputs": "phi"}),
    # door options initiable from the key stage on (p. 20's "(0, 0)"): the grid initial page's door table;
    # the dissertation's trees (the default is the per-option G-test learner, chosen on validation layouts)
    ("grid", "initial"): ({"door_initiation": "key_stage"}, {"phi_learner": "cart"}),
    ("grid", "grouping"): ({"test_options": "own"},),
    # the portable reading chosen for grouping, on every view size: the view size page's portable table
    ("grid", "gridsize"): (
        {"test_options": "own"},
        {"options": "portable", "mapping": "role", "explore": "own"},
    ),
    ("grid", "redundant"): ({"test_options": "own"},),
    # The abstraction's trees prune splits that explain less than 0.0003 of the impurity: chosen on the
    # validation layouts under the abstraction (docs, redundant and noisy variables); fully grown trees
    # let a rare repeated noise value put a noisy variable into some φ.
    ("grid", "noisy"): (
        {"test_options": "own"},
        {"top_level": "abstraction", "min_impurity_decrease": 0.0003},
    ),
}


CHOSEN_LABEL = "chosen settings (validation)"
"""The label of the run with the settings chosen on validation layouts."""


def _reading_folder(name: str, reading: Mapping[str, Any]) -> str:
    """``grid-noisy-top-level-abstraction`` for the reading ``{"top_level": "abstraction"}``."""
    return "-".join([name, *(f"{k.replace('_', '-')}-{v}" for k, v in reading.items())])


def _name(suite: str, command: str) -> str:
    return f"{suite}-{command}"


def block(name: str, preset: str, runs: Mapping[str, Mapping[str, Any]], figures: Sequence[str]) -> list[str]:
    """The report's block for one experiment: tables of every run (chosen settings, dissertation's)."""
    lines = [f"<!-- reproduce:{name} -->", f"*{name}, preset `{preset}`*", ""]
    for label, summary in runs.items():
        lines += [
            f"**{label}** (`{summary['_out']}`)",
            "",
            *methods_table(summary),
            "",
            *findings_table(summary["findings"], table_columns(summary), seed_count(summary)),
            "",
        ]
    lines += [f"![{Path(f).stem}]({f})" for f in figures]
    lines.append(f"<!-- /reproduce:{name} -->")
    return lines


def experiment_plans(
    options: Any, chosen: Sequence[tuple[str, str]], execution_flags: Sequence[str], out: Path
) -> list[tuple[str, str, Any, Any, list[tuple[str, str, Any]]]]:
    """Every run of every chosen experiment, parsed and checked before anything is written: per experiment
    its suite, command, spec, execution flags and runs (label, folder under ``out``, arguments) — the
    settings chosen on validation, the dissertation's (``options.dissertation``), every reading of
    :data:`READINGS` (``options.readings``), and the primary reading of every declared finding that none
    of those is."""
    plans = []
    for suite, command in chosen:
        spec = resolve_spec(suite, command)
        args, execution = parse_args(
            spec.args,
            ["--preset", options.preset, *execution_flags],
            f"reproduce {suite} {command}",
            spec.presets,
        )
        name = _name(suite, command)
        choice = {k: v for k, v in spec.chosen.items() if getattr(args, k) != v}
        shown = ", ".join(f"{k}={v}" for k, v in choice.items())
        default_label = f"default, not the validation choice ({shown}: below)" if choice else CHOSEN_LABEL
        runs = [(default_label, name, args)]
        departs = {k: v for k, v in DISSERTATION[(suite, command)].items() if getattr(args, k) != v}
        if options.dissertation == "true" and departs:
            label = "dissertation's settings: " + ", ".join(f"{k}={v}" for k, v in departs.items())
            runs.append((label, f"{name}-dissertation", replace(args, **departs)))
        if choice:  # the validation choice runs whatever --readings says: it is the result
            runs.append((f"{CHOSEN_LABEL}: {shown}", _reading_folder(name, choice), replace(args, **choice)))
        for reading in READINGS.get((suite, command), ()) if options.readings == "true" else ():
            label = "reading: " + ", ".join(f"{k}={v}" for k, v in reading.items())
            runs.append((label, _reading_folder(name, reading), replace(args, **reading)))
        for primary in spec.primary:  # a declared finding's own reading runs whatever --readings says
            wanted = replace(args, **{**spec.chosen, **primary.reading})
            if primary.preset == options.preset and all(wanted != a for _, _, a in runs):
                label = f"primary reading of {primary.name}: " + ", ".join(
                    f"{k}={v}" for k, v in primary.reading.items()
                )
                runs.append((label, _reading_folder(name, primary.reading), wanted))
        for _, _, run_args in runs:
            spec.check(run_args)
        for _, folder, _ in runs:
            check_sub_folder(out, folder)  # a planted link is refused before any run
        plans.append((suite, command, spec, execution, runs))
    return plans


def main(argv: Sequence[str]) -> int:
    parser = reproduce_parser()
    options = parser.parse_args(list(argv))
    paste = paste_targets(options.paste_into) if options.paste_into is not None else None
    readme = DOCS if options.readme == DOCS_DEFAULT else Path(options.readme)
    documented = paste_targets([readme], "--readme") if readme.exists() else []
    chosen = [(s, c) for s, c in EXPERIMENTS if not options.only or _name(s, c) in options.only.split(",")]
    known = [_name(*e) for e in EXPERIMENTS]
    known += sorted(
        {_name(*a[2:4] if a[0] == "--layouts-seed" else a[:2]) for a in DOCUMENTED.values()} - set(known)
    )
    unknown = set(filter(None, options.only.split(","))) - set(known)
    if unknown:
        raise ValueError(f"--only: unknown experiments {sorted(unknown)} (known: {', '.join(known)})")
    execution_flags = ["--workers", options.workers] if options.workers else []
    execution_flags += ["--ray", options.ray] if options.ray else []
    execution_flags += ["--resume"] if options.resume else []
    execution_flags += ["--quiet"] if options.quiet else []
    plans = experiment_plans(options, chosen, execution_flags, Path(options.out))
    tunings = []
    if options.tuning == "true":  # every documented tune command, checked before anything is written
        from factored_skills import tune

        for block_name, tune_argv in tuning_plans(Path(options.out), execution_flags):
            if not options.only or _name(*tune_argv[:2]) in options.only.split(","):
                tune.plan(tune_argv)
                tunings.append((block_name, tune_argv))
    only = [name for name in options.only.split(",") if name]
    doc_plans = (
        documented_plans(Path(options.out), execution_flags, only) if options.documented == "true" else []
    )
    root = prepare_out_dir(options.out)
    seconds: dict[str, float] = {}  # wall time per run, figures and report included
    lines = [f"# factored-skills reproduce --preset {options.preset}", "", f"Statistics rule: {RULE}.", ""]
    for suite, command, spec, execution, runs in plans:
        name = _name(suite, command)
        summaries: dict[str, dict[str, Any]] = {}
        figures: list[str] = []
        for i, (label, folder, run_args) in enumerate(runs):
            if not options.quiet:
                print(f"\nreproduce: {name} ({label}) -> {root / folder}", flush=True)
            started = time.perf_counter()
            outputs = run_parsed(spec, replace(run_args, out=str(make_sub_folder(root, folder))), execution)
            seconds[folder] = round(time.perf_counter() - started, 1)
            summaries[label] = {**outputs.summary, "_out": folder}
            if i == 0:
                figures = sorted(os.path.relpath(p, root) for p in (root / folder).glob("*.png"))[:4]
        lines += [f"## {name}", "", *block(name, options.preset, summaries, figures), ""]
    if tunings:
        from factored_skills import tune

        lines += ["## Settings chosen on validation layouts", ""]
    for block_name, tune_argv in tunings:
        started = time.perf_counter()
        tune.main(tune_argv)
        seconds[block_name] = round(time.perf_counter() - started, 1)
        lines += [f"`factored-skills tune {' '.join(tune_argv[:2])}` ({block_name})", ""]
        lines += [*tuning_block(block_name, Path(tune_argv[-1])), ""]
    doc_summaries: dict[str, Any] = {}
    for plan in doc_plans:
        if not options.quiet:
            print(f"\nreproduce: documented command {plan.name} -> {plan.out}", flush=True)
        started = time.perf_counter()
        doc_summaries[plan.name] = run_documented(plan, root)
        seconds[plan.out.name] = round(time.perf_counter() - started, 1)
    if doc_plans:
        lines += ["## Documented commands", "", *documented_blocks(doc_plans, doc_summaries)]
    report = "\n".join(lines)
    ran = [_name(suite, command) for suite, command, *_ in plans] + [name for name, _ in tunings]
    ran += [f"doc-{name}" for name in doc_summaries] + groups_ran(list(doc_summaries))
    missing = [line for _, page_text in documented for line in unreproduced(page_text, report, ran)]
    lines += ["## Wall time", "", "| run | seconds |", "|---|---|"]
    lines += [f"| {folder} | {s:,.0f} |" for folder, s in seconds.items()] + [
        f"| all | {sum(seconds.values()):,.0f} |",
        "",
    ]
    lines += ["## Documented numbers this run does not reproduce", ""]
    lines += [f"- {m}" for m in missing] or ["(none)"]
    text = "\n".join(lines) + "\n"
    atomic_write(root / "REPORT.md", lambda tmp: Path(tmp).write_text(text, encoding="utf-8"), ".md")
    write_json(
        root / "reproduce.json", {"preset": options.preset, "seconds": seconds, "unreproduced": missing}
    )
    print(f"\nwrote {root / 'REPORT.md'}: {len(missing)} documented line(s) not reproduced by this run")
    for target, old_text in paste or ():
        new_text, pasted = paste_blocks(report, old_text)
        wrote = write_pasted(target, old_text, new_text)
        print(
            f"pasted {len(pasted)} block(s) into {target}: {', '.join(pasted) or '(none)'}{'' if wrote else ' (unchanged)'}"
        )
    return 0
