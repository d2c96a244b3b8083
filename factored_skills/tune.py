"""`factored-skills tune SUITE COMMAND --grid JSON [experiment options]`: choose settings on validation layouts.

Every combination of the grid's values runs the experiment with ``--split validation`` — its evaluation
layouts are the validation layouts held out of training, never the test layouts — each into its own
resumable sweep ``OUT/<setting>=<value>,...-<hash>`` (the hash of the exact values keeps every
combination's folder its own). The objective is the validation score of
:func:`seed_scores`: per seed, the total reward (area under the learning curve) of the factored options,
averaged over every factored curve the run writes (every factored method and number of training tasks).

The first combination of the grid is the *reference* — put the dissertation's setting first. Another
combination is chosen only if it beats the reference by the project's statistics rule (paired over seeds,
the 95 % t interval of the score difference above 0, :mod:`factoring.statistics`); among those, the one
with the highest mean score. So a setting departs from the dissertation only when validation layouts show
that it helps. ``OUT/tuning.json`` and ``OUT/tuning.md`` hold the table and the choice; the test layouts are
then evaluated once, with the chosen settings, by the experiment's own command.

``--grid`` is a JSON object mapping setting names to non-empty lists of values (every combination), or a
JSON list of objects, each one combination of settings (a setting one leaves out keeps its value: for
combinations that are not a product, e.g. ``--mapping`` only with portable options); at most
:data:`MAX_COMBINATIONS` combinations; each value is checked like a ``--config`` value.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from factored_skills.cli import resolve_spec
from factored_skills.experiments.args import NOT_CONFIG, config_of, shown
from factored_skills.experiments.command_line import parse_args
from factored_skills.experiments.plumbing import prepare_out_dir, write_json
from factored_skills.experiments.spec import Experiment, run_parsed
from factored_skills.parsing import UsageError
from factored_skills.safe_io import check_sub_folder, make_sub_folder
from factoring.statistics import RULE, mean_ci, paired_claim
from factoring.sweep.atomic import atomic_write
from scenes.json_input import JSONInputError
from scenes.json_input import parse as parse_json

__all__ = ["MAX_COMBINATIONS", "choose", "main", "parse_grid", "plan", "seed_scores"]

MAX_COMBINATIONS = 64
_FIXED = ("split", "out", "seeds")  # the split is what tuning sets; seeds and --out are not settings to tune


def parse_grid(text: str, experiment: Experiment) -> list[dict[str, Any]]:
    """The combinations of ``--grid`` (a JSON object of setting -> list of values), in grid order."""
    try:
        grid = parse_json(text)
    except (json.JSONDecodeError, JSONInputError) as exc:
        raise ValueError(f"--grid: not a valid JSON object ({exc})") from None
    listed = isinstance(grid, list) and bool(grid) and all(isinstance(c, dict) and c for c in grid)
    if not listed and (not isinstance(grid, dict) or not grid):
        raise ValueError(
            "--grid must be a non-empty JSON object of setting -> list of values, or a list of objects"
        )
    if listed and len(grid) > MAX_COMBINATIONS:
        raise ValueError(f"--grid has {len(grid)} combinations; at most {MAX_COMBINATIONS}")
    defaults = {
        f.name: f.default for f in dataclasses.fields(experiment.args)
    }  # settings, not class attributes
    names = []
    for key, values in grid.items() if not listed else ((k, [v]) for c in grid for k, v in c.items()):
        name = key.replace("-", "_")
        if name not in defaults or name in _FIXED or name in NOT_CONFIG:
            known = ", ".join(k for k in defaults if k not in _FIXED and k not in NOT_CONFIG)
            raise ValueError(f"--grid: {shown(key, quote=True)} is not a setting to tune (known: {known})")
        if listed:
            continue
        if not isinstance(values, list) or not values:
            raise ValueError(
                f"--grid: {shown(key, quote=True)} needs a non-empty list of values, got {shown(json.dumps(values))}"
            )
        names.append(name)
    if listed:
        combos = [{k.replace("-", "_"): v for k, v in combo.items()} for combo in grid]
        seen = [json.dumps(c, sort_keys=True) for c in combos]
        twice = next((c for c in seen if seen.count(c) > 1), None)
        if twice is not None:
            raise ValueError(f"--grid lists the combination {shown(twice)} twice")
        return combos
    combinations = 1
    for values in grid.values():
        combinations *= len(values)
    if combinations > MAX_COMBINATIONS:
        raise ValueError(f"--grid has {combinations} combinations; at most {MAX_COMBINATIONS}")
    return [dict(zip(names, combo)) for combo in itertools.product(*grid.values())]


def _checked(experiment: Experiment, base: Any, combo: Mapping[str, Any]) -> Any:
    """``base`` with ``combo`` applied and evaluated on validation layouts; values type-checked."""
    values = {}
    for name, value in combo.items():
        expected = type(getattr(base, name))
        if expected is float and isinstance(value, int) and not isinstance(value, bool):
            try:
                value = float(value)
            except OverflowError:
                raise ValueError(f"--grid: {name!r} value {shown(value)} is too large a number") from None
        if not isinstance(value, expected) or (isinstance(value, bool) and expected is not bool):
            raise ValueError(
                f"--grid: {name!r} values must be {expected.__name__}, got {shown(json.dumps(value))}"
            )
        values[name] = value
    return replace(base, **values, split="validation")


def _slug(combo: Mapping[str, Any]) -> str:
    """The combination's folder name: readable settings (``/`` and other unsafe characters as ``_``, cut
    at 80 characters) and a short hash of the exact values, so two combinations never share a folder."""
    readable = ",".join(f"{k}={json.dumps(v).strip(chr(34))}" for k, v in combo.items())
    readable = re.sub(r"[^A-Za-z0-9._=,+-]", "_", readable)[:80]
    exact = json.dumps([[k, v] for k, v in combo.items()], separators=(",", ":"))
    return f"{readable}-{hashlib.sha256(exact.encode()).hexdigest()[:8]}"


def seed_scores(curves: Mapping[str, np.ndarray]) -> np.ndarray:
    """Per seed: the mean total reward of every factored curve of a run's ``curves.npz`` arrays."""
    factored = [np.asarray(a, dtype=np.float64) for k, a in curves.items() if k.startswith("factored")]
    if not factored:
        raise ValueError("the run wrote no factored curves to score")
    per_curve = [a.sum(axis=-1).reshape(a.shape[0], -1).mean(axis=1) for a in factored]  # (seeds,) each
    return np.mean(per_curve, axis=0)


def choose(rows: Sequence[Mapping[str, Any]]) -> tuple[int, list[dict[str, Any]]]:
    """Index of the chosen row (module docstring) and each row's paired comparison with the reference."""
    reference = np.asarray(rows[0]["seed_scores"])
    claims = [paired_claim(np.asarray(row["seed_scores"]), reference, "greater") for row in rows]
    better = [i for i in range(1, len(rows)) if claims[i]["reproduced"]]
    chosen = max(better, key=lambda i: rows[i]["score"]) if better else 0
    return chosen, claims


def _markdown(experiment: str, rows: Sequence[Mapping[str, Any]], chosen: int) -> str:
    names = list(dict.fromkeys(n for row in rows for n in row["settings"]))  # every row's, in order
    lines = [
        f"# Tuning `{experiment}` on validation layouts",
        "",
        "| " + " | ".join(names) + " | validation score [95 % CI] | minus reference [95 % CI] | |",
        "|" + "---|" * (len(names) + 3),
    ]
    for i, row in enumerate(rows):
        low, high = row["score_ci95"]
        diff = row["versus_reference"]
        versus = (
            "reference"
            if i == 0
            else f"{diff['difference']:+,.0f} [{diff['ci95'][0]:+,.0f}, {diff['ci95'][1]:+,.0f}]"
        )
        cells = [json.dumps(row["settings"][n]) if n in row["settings"] else "(kept)" for n in names]
        mark = "**chosen**" if i == chosen else ""
        lines.append(
            "| "
            + " | ".join(cells)
            + f" | {row['score']:,.0f} [{low:,.0f}, {high:,.0f}] | {versus} | {mark} |"
        )
    lines += [
        "",
        "validation score: per seed, the mean total reward (AUC) of the factored options over every number of "
        "training tasks, on validation layouts only; the first row is the reference (the dissertation's "
        "setting), another row is chosen only if it beats it by the rule: " + RULE + ".",
    ]
    return "\n".join(lines) + "\n"


def plan(argv: Sequence[str]) -> tuple[Experiment, list[dict[str, Any]], list[Any], Any, Any]:
    """Everything `tune` checks before any work: the experiment, the grid's combinations, each one's
    arguments (on validation layouts, checked by the experiment), the base arguments and execution."""
    argv = list(argv)
    if len(argv) < 2 or argv[0].startswith("-"):
        raise UsageError(
            "usage: factored-skills tune SUITE COMMAND --grid JSON [experiment options] --out DIR"
        )
    suite, command, rest = argv[0], argv[1], argv[2:]
    experiment = resolve_spec(suite, command)
    if "--grid" not in rest or rest.index("--grid") == len(rest) - 1:
        raise UsageError("factored-skills tune: --grid JSON is required")
    at = rest.index("--grid")
    grid_text, rest = rest[at + 1], rest[:at] + rest[at + 2 :]
    combos = parse_grid(grid_text, experiment)
    base, execution = parse_args(
        experiment.args, rest, f"factored-skills tune {suite} {command}", experiment.presets
    )
    runs = [_checked(experiment, base, combo) for combo in combos]  # every value checked before any work
    for combo, args in zip(combos, runs):
        experiment.check(args)
        check_sub_folder(Path(base.out), _slug(combo))  # a planted link is refused before any run
    return experiment, combos, runs, base, execution


def main(argv: Sequence[str]) -> int:
    experiment, combos, runs, base, execution = plan(argv)
    root = prepare_out_dir(base.out)
    rows: list[dict[str, Any]] = []
    for combo, args in zip(combos, runs):
        out = make_sub_folder(root, _slug(combo))
        print(f"\ntune {experiment.name}: {_slug(combo)} on validation layouts -> {out}")
        outputs = run_parsed(experiment, replace(args, out=str(out)), execution)
        scores = seed_scores(outputs.curves)
        mean, low, high = mean_ci(scores)
        rows.append(
            {
                "settings": combo,
                "score": mean,
                "score_ci95": [low, high],
                "seed_scores": scores.tolist(),
                "out": out.name,
            }
        )
    chosen, claims = choose(rows)
    for row, claim in zip(rows, claims):
        row["versus_reference"] = claim
    document = {
        "experiment": experiment.name,
        "split": "validation",
        "objective": seed_scores.__doc__,
        "rule": "the first row is the reference; another is chosen only if it beats it: " + RULE,
        "base_config": {k: v for k, v in config_of(base).items() if k != "split"},
        "rows": rows,
        "chosen": rows[chosen]["settings"],
    }
    table = _markdown(experiment.name, rows, chosen)
    write_json(root / "tuning.json", document)
    atomic_write(root / "tuning.md", lambda tmp: Path(tmp).write_text(table, encoding="utf-8"), ".md")
    print("\n" + table)
    print(f"wrote {root / 'tuning.json'} and {root / 'tuning.md'}; chosen: {rows[chosen]['settings']}")
    return 0
