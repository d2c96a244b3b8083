"""`factored-skills tune SUITE COMMAND --grid JSON [experiment options]`: choose settings on validation layouts.

Every combination of the grid's values runs the experiment with ``--split validation`` — its evaluation
layouts are the validation layouts held out of training, never the test layouts — each into its own
resumable sweep ``OUT/<setting>=<value>,...``. The objective is the validation score of
:func:`validation_score`: the total reward (area under the learning curve) of the factored options,
averaged over every factored method and number of training tasks the summary reports. ``OUT/tuning.json``
and ``OUT/tuning.md`` hold the table and the chosen (highest-scoring) setting; the test layouts are then
evaluated once, with the chosen settings, by the experiment's own command.

``--grid`` is a JSON object mapping setting names to non-empty lists of values, at most
:data:`MAX_COMBINATIONS` combinations; each value is checked like a ``--config`` value.
"""

from __future__ import annotations

import itertools
import json
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from factored_skills.cli import COMMANDS, resolve_spec
from factored_skills.experiments.args import NOT_CONFIG, config_of, parse_args
from factored_skills.experiments.common import prepare_out_dir, write_json
from factored_skills.experiments.spec import Experiment, run_parsed
from factored_skills.parsing import UsageError
from factoring.sweep.atomic import atomic_write
from scenes.json_input import JSONInputError
from scenes.json_input import parse as parse_json

__all__ = ["MAX_COMBINATIONS", "main", "parse_grid", "validation_score"]

MAX_COMBINATIONS = 64
_FIXED = ("split", "out", "seeds")  # the split is what tuning sets; seeds and --out are not settings to tune


def parse_grid(text: str, experiment: Experiment) -> list[dict[str, Any]]:
    """The combinations of ``--grid`` (a JSON object of setting -> list of values), in grid order."""
    try:
        grid = parse_json(text)
    except (json.JSONDecodeError, JSONInputError) as exc:
        raise ValueError(f"--grid: not a valid JSON object ({exc})") from None
    if not isinstance(grid, dict) or not grid:
        raise ValueError("--grid must be a non-empty JSON object of setting -> list of values")
    defaults = {f: getattr(experiment.args(), f) for f in experiment.args.__dataclass_fields__}
    names = []
    for key, values in grid.items():
        name = key.replace("-", "_")
        if name not in defaults or name in _FIXED or name in NOT_CONFIG:
            known = ", ".join(k for k in defaults if k not in _FIXED)
            raise ValueError(f"--grid: {key!r} is not a setting to tune (known: {known})")
        if not isinstance(values, list) or not values:
            raise ValueError(f"--grid: {key!r} needs a non-empty list of values, got {json.dumps(values)}")
        names.append(name)
    combinations = 1
    for values in grid.values():
        combinations *= len(values)
    if combinations > MAX_COMBINATIONS:
        raise ValueError(f"--grid has {combinations} combinations; at most {MAX_COMBINATIONS}")
    return [dict(zip(names, combo)) for combo in itertools.product(*grid.values())]


def _checked(experiment: Experiment, base: Any, combo: Mapping[str, Any]) -> Any:
    """``base`` with ``combo`` applied and evaluated on validation layouts; values type-checked."""
    for name, value in combo.items():
        expected = type(getattr(base, name))
        if expected is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, expected) or (isinstance(value, bool) and expected is not bool):
            raise ValueError(f"--grid: {name!r} values must be {expected.__name__}, got {json.dumps(value)}")
    values = {k: (float(v) if isinstance(getattr(base, k), float) else v) for k, v in combo.items()}
    return replace(base, **values, split="validation")


def _slug(combo: Mapping[str, Any]) -> str:
    return ",".join(f"{k}={json.dumps(v).strip(chr(34))}" for k, v in combo.items()).replace("/", "_")


def validation_score(summary: Mapping[str, Any]) -> float:
    """Mean total reward of every factored method over every number of training tasks in ``summary``."""
    values = [
        metrics["total_reward"]["mean"]
        for method, per_n in summary["methods"].items()
        if method.startswith("factored")
        for metrics in per_n.values()
    ]
    return float(np.mean(values)) if values else float("nan")


def _markdown(experiment: str, rows: Sequence[Mapping[str, Any]], chosen: Mapping[str, Any]) -> str:
    names = list(rows[0]["settings"])
    lines = [
        f"# Tuning `{experiment}` on validation layouts",
        "",
        "| " + " | ".join(names) + " | validation score | |",
        "|" + "---|" * (len(names) + 2),
    ]
    for row in rows:
        mark = "chosen" if row["settings"] == chosen else ""
        cells = [json.dumps(row["settings"][n]) for n in names]
        lines.append("| " + " | ".join(cells) + f" | {row['score']:,.0f} | {mark} |")
    lines += ["", "validation score: mean total reward (AUC) of the factored options over every number of "
              "training tasks, on validation layouts only."]
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str]) -> int:
    argv = list(argv)
    if len(argv) < 2 or argv[0].startswith("-"):
        raise UsageError("usage: factored-skills tune SUITE COMMAND --grid JSON [experiment options] --out DIR")
    suite, command, rest = argv[0], argv[1], argv[2:]
    experiment = resolve_spec(suite, command)
    if "--grid" not in rest or rest.index("--grid") == len(rest) - 1:
        raise UsageError("factored-skills tune: --grid JSON is required")
    at = rest.index("--grid")
    grid_text, rest = rest[at + 1], rest[:at] + rest[at + 2 :]
    combos = parse_grid(grid_text, experiment)
    base, execution = parse_args(experiment.args, rest, f"factored-skills tune {suite} {command}", experiment.presets)
    runs = [_checked(experiment, base, combo) for combo in combos]  # every value checked before any work
    for args in runs:
        experiment.check(args)
    root = prepare_out_dir(base.out)
    rows = []
    for combo, args in zip(combos, runs):
        out = root / _slug(combo)
        print(f"\ntune {experiment.name}: {_slug(combo)} on validation layouts -> {out}")
        outputs = run_parsed(experiment, replace(args, out=str(out)), execution)
        rows.append({"settings": combo, "score": validation_score(outputs.summary), "out": out.name})
    best = max(rows, key=lambda row: row["score"])
    document = {
        "experiment": experiment.name,
        "split": "validation",
        "objective": validation_score.__doc__,
        "base_config": {k: v for k, v in config_of(base).items() if k != "split"},
        "rows": rows,
        "chosen": best["settings"],
    }
    write_json(root / "tuning.json", document)
    atomic_write(root / "tuning.md", lambda tmp: Path(tmp).write_text(_markdown(experiment.name, rows, best["settings"])), ".md")
    print("\n" + _markdown(experiment.name, rows, best["settings"]))
    print(f"wrote {root / 'tuning.json'} and {root / 'tuning.md'}; chosen: {best['settings']}")
    return 0
