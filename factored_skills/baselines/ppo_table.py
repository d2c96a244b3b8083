"""`factored-skills kitchen ppo` and `factored-skills grid ppo`: PPO beside the factored options at equal steps.

Per seed, the factored experiment's own run is redone (:mod:`factored_skills.baselines.tabular`: the
seed's training layouts, its φ, its held-out layout and start) and, in the same layouts, PPO
(:mod:`factored_skills.baselines.ppo`) learns from scratch, is pretrained on the training layouts and
tried zero-shot, and is fine-tuned. Every learning run in the held-out layout is scored with the same
step budget ``--steps`` (:mod:`factored_skills.baselines.metrics`).

Outputs in ``--out``: ``ppo.json`` (settings, the command, every run's episodes and scores per seed, the
summary per method) and ``ppo.md`` (the table, also printed). Torch, Stable-Baselines3 and the suites are
imported only when a command runs, so ``--help`` is immediate; without the ``[deep]`` extra the command
says how to install it (one line, exit 2) before touching ``--out``.
"""

from __future__ import annotations

import json
import os
import shlex
import sys
import tempfile
from argparse import ArgumentDefaultsHelpFormatter, ArgumentTypeError
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from factored_skills.experiments.choices import KITCHEN_TASKS
from factored_skills.parsing import Parser
from factored_skills.safe_io import check_out_folder, finite_json, make_out_folder

__all__ = ["METHODS", "grid_main", "kitchen_main", "ppo_parser", "table_markdown"]

#: Row order of the table, with each method's description.
METHODS = {
    "factored": "factored options (SMDP Q-learning, φ learned on the training layouts)",
    "none": "primitives only (tabular Q-learning)",
    "ppo-scratch": "PPO from scratch in the held-out layout",
    "ppo-finetuned": "PPO pretrained on the training layouts, fine-tuned in the held-out layout",
    "ppo-pretrained": "PPO pretrained on the training layouts, zero-shot (one greedy episode)",
}
TABULAR = ("factored", "none")
"""The tabular learners, also scored over their whole run (``--episodes`` episodes, past the budget)."""
UNBOUNDED = 10**12
"""The budget of a whole run: more steps than any run takes."""
DEFAULTS = {
    "kitchen": {"train_layouts": 4, "episodes": 1000, "out": "results/ppo-kitchen"},
    "grid": {"train_layouts": 6, "episodes": 500, "out": "results/ppo-grid"},
}


def _bounded(low: int, high: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if not low <= value <= high:
            raise ArgumentTypeError(f"must be in {low}..{high}, got {value}")
        return value

    return parse


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not -1e6 <= value <= 1e6:
        raise ArgumentTypeError(f"must be within ±1e6, got {text}")
    return value


def ppo_parser(suite: str) -> Parser:
    """The options of ``factored-skills SUITE ppo`` (standard library only: ``--help`` imports nothing)."""
    defaults = DEFAULTS[suite]
    layouts = "kitchens" if suite == "kitchen" else "domains"
    parser = Parser(
        prog=f"factored-skills {suite} ppo",
        description=f"PPO (Stable-Baselines3, the [deep] extra) beside the factored options in held-out {layouts}, "
        "at equal environment steps: from scratch, pretrained (zero-shot) and fine-tuned",
        formatter_class=ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("--seeds", type=_bounded(1, 50), default=5, help="seeds (one held-out layout each)")
    parser.add_argument(
        "--steps", type=_bounded(100, 10_000_000), default=25_000, help="step budget in the held-out layout"
    )
    parser.add_argument(
        "--pretrain-steps",
        type=_bounded(100, 10_000_000),
        default=50_000,
        help="PPO steps in the training layouts",
    )
    parser.add_argument(
        "--train-layouts",
        type=_bounded(1, 16),
        default=defaults["train_layouts"],
        help=f"training {layouts} per seed",
    )
    parser.add_argument(
        "--episodes",
        type=_bounded(10, 5000),
        default=defaults["episodes"],
        help="episodes of the tabular learners (factored, none) in the held-out layout, cut at --steps",
    )
    parser.add_argument(
        "--threshold", type=_number, default=0.0, help="the return 'steps to threshold' waits for"
    )
    parser.add_argument(
        "--window", type=_bounded(1, 100), default=10, help="episodes averaged for both scores"
    )
    parser.add_argument(
        "--n-envs", type=_bounded(1, 64), default=16, help="environment copies PPO steps together"
    )
    if suite == "kitchen":
        parser.add_argument(
            "--task",
            choices=list(KITCHEN_TASKS),
            default="PanToStove",
            help="the kitchen task",
        )
    parser.add_argument("--out", default=defaults["out"], help="output folder (ppo.json, ppo.md)")
    parser.add_argument("--quiet", action="store_true", help="no progress lines and no printed table")
    return parser


def _cases(suite: str, options: Any, seed: int) -> list:
    from factored_skills.baselines.tabular import grid_case, kitchen_case

    if suite == "kitchen":
        from factored_skills.experiments.kitchen.settings import KitchenArgs

        args = KitchenArgs(
            seeds=options.seeds,
            train_layouts=options.train_layouts,
            test_layouts=1,
            test_starts=1,
            train_starts=5,
            train_episodes=150,
            episodes=options.episodes,
            task=options.task,
        )
        return kitchen_case(args, seed)
    from factored_skills.experiments.grid.initial import InitialArgs

    args = InitialArgs(
        seeds=options.seeds, train_domains=options.train_layouts, test_domains=1, episodes=options.episodes
    )
    return grid_case(args, seed)


def _check(suite: str, options: Any) -> None:
    """Settings the parser cannot see: the kitchen task's training pool."""
    if suite == "kitchen":
        from factored_skills.experiments.kitchen.layouts import kitchen_pools

        pool = kitchen_pools("test", options.task)[0]
        if options.train_layouts > len(pool):
            raise ValueError(
                f"--train-layouts must be in 1..{len(pool)} (training kitchens hosting {options.task}), "
                f"got {options.train_layouts}"
            )


def _fmt(value: float | None, digits: int = 1) -> str:
    return "–" if value is None or value != value else f"{value:,.{digits}f}"


def table_markdown(summary: dict[str, Any], budget: int, threshold: float, window: int) -> str:
    """The table of ``ppo.json``'s summary: one row per method of :data:`METHODS`."""
    lines = [
        f"| method | steps to return ≥ {threshold:g} (mean [95 % CI]) | reached | "
        f"final return (mean [95 % CI]) |",
        "|---|---|---|---|",
    ]
    for name, text in METHODS.items():
        entry = summary[name]
        final = entry["final_return"]
        final_text = f"{_fmt(final['mean'])} [{_fmt(final['ci95'][0])}, {_fmt(final['ci95'][1])}]"
        if name == "ppo-pretrained":
            lines.append(f"| {text} | – | – | {final_text} |")
            continue
        steps = entry["steps_to_threshold"]
        bound = "≥ " if steps["censored_at_budget"] else ""
        steps_text = (
            f"{bound}{_fmt(steps['mean'], 0)} [{_fmt(steps['ci95'][0], 0)}, {_fmt(steps['ci95'][1], 0)}]"
        )
        lines.append(f"| {text} | {steps_text} | {entry['reached']}/{entry['seeds']} | {final_text} |")
    for name in TABULAR:
        entry = summary.get(f"{name}-whole-run")
        if entry is None:
            continue
        steps, final = entry["steps_to_threshold"], entry["final_return"]
        steps_text = (
            f"{_fmt(steps['mean'], 0)} [{_fmt(steps['ci95'][0], 0)}, {_fmt(steps['ci95'][1], 0)}]"
            if not steps["censored_at_budget"]
            else f"not reached by {steps['censored_at_budget']} seed(s)"
        )
        final_text = f"{_fmt(final['mean'])} [{_fmt(final['ci95'][0])}, {_fmt(final['ci95'][1])}]"
        lines.append(
            f"| {name}, whole run ({entry['steps_used']:,} steps on average) | {steps_text} | "
            f"{entry['reached']}/{entry['seeds']} | {final_text} |"
        )
    lines.append("")
    lines.append(
        f"Budget {budget:,} environment steps in the held-out layout per learning run; scores over the last "
        f"{window} episodes finished within it; a run that never reached the return counts as the budget "
        "(≥: a lower bound). Zero-shot: the greedy return of one episode, before any step in the layout. "
        "The whole-run rows score the tabular learners' every episode, past the budget."
    )
    return "\n".join(lines)


def _write(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a fresh file renamed over it: a link planted there is replaced,
    never followed."""
    handle, scratch = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}-")
    with os.fdopen(handle, "w", encoding="utf-8") as file:
        file.write(text)
    os.replace(scratch, path)


def _run(suite: str, argv: Sequence[str]) -> int:
    options = ppo_parser(suite).parse_args(list(argv))
    out = check_out_folder(options.out)
    _check(suite, options)
    from factored_skills.baselines.ppo import require_deep

    require_deep()
    from factored_skills.baselines.metrics import run_metrics, summarise
    from factored_skills.baselines.ppo import PPOSettings, ppo_runs

    folder = make_out_folder(out)  # before the runs: an unwritable folder fails now, not after them
    settings = PPOSettings(pretrain_steps=options.pretrain_steps, steps=options.steps, n_envs=options.n_envs)
    per_seed: list[dict[str, Any]] = []
    scores: dict[str, dict[int, list]] = {
        name: {} for name in [*METHODS, *(f"{t}-whole-run" for t in TABULAR)]
    }
    for seed in range(options.seeds):
        entries = []
        for case in _cases(suite, options, seed):
            ppo = ppo_runs(case.make_train, case.make_test, seed, settings, max_steps=case.max_steps)
            runs = {**case.runs, "ppo-scratch": ppo["ppo-scratch"], "ppo-finetuned": ppo["ppo-finetuned"]}
            metrics = {
                name: run_metrics(
                    run.end_steps(), run.returns, options.steps, options.threshold, options.window
                )
                for name, run in runs.items()
            }
            metrics["ppo-pretrained"] = {"steps_to_threshold": None, "final_return": ppo["ppo-pretrained"]}
            for name, value in metrics.items():
                scores[name].setdefault(seed, []).append(value)
            for name in TABULAR:  # the whole run, past the budget: how many steps the tabular learners needed
                run = case.runs[name]
                whole = run_metrics(
                    run.end_steps(), run.returns, UNBOUNDED, options.threshold, options.window
                )
                metrics[f"{name}-whole-run"] = whole
                scores[f"{name}-whole-run"].setdefault(seed, []).append(whole)
            entries.append(
                {
                    "train_layouts": case.train_layouts,
                    "test_layout": case.test_layout,
                    "start": case.start,
                    "matches_experiment": case.matches_experiment,
                    "metrics": metrics,
                    "episodes": {
                        name: {
                            "returns": run.returns,
                            "lengths": run.lengths,
                            "ends": run.end_steps().tolist(),
                        }
                        for name, run in runs.items()
                    },
                }
            )
        per_seed.append({"seed": seed, "cases": entries})
        if not options.quiet:
            print(f"{suite} ppo: seed {seed + 1}/{options.seeds} done", file=sys.stderr, flush=True)
    summary = {
        name: summarise(by_seed, UNBOUNDED if name.endswith("-whole-run") else options.steps)
        for name, by_seed in scores.items()
    }
    table = table_markdown(summary, options.steps, options.threshold, options.window)
    command = shlex.join(["factored-skills", suite, "ppo", *argv])
    document = {
        "command": command,
        "suite": suite,
        "settings": {k: v for k, v in vars(options).items() if k not in ("out", "quiet")},
        "ppo": {**settings.kwargs(), "n_envs": settings.n_envs, "policy": "MlpPolicy"},
        "methods": METHODS,
        "interval": "mean over seeds and its 95 % Student t interval (factoring.statistics.mean_ci)",
        "summary": summary,
        "seeds": per_seed,
    }
    _write(folder / "ppo.json", json.dumps(finite_json(document), indent=1, ensure_ascii=False) + "\n")
    _write(folder / "ppo.md", f"`{command}`\n\n{table}\n")
    if not options.quiet:
        print(table)
    print(f"wrote {folder / 'ppo.json'} and {folder / 'ppo.md'}", file=sys.stderr)
    return 0


def kitchen_main(argv: Sequence[str]) -> int:
    return _run("kitchen", argv)


def grid_main(argv: Sequence[str]) -> int:
    return _run("grid", argv)
