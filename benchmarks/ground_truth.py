"""Ground truth of φ per option, and its cost as a ratio against tabulating the domain.

For the first grid training layouts of suite seed 0 (global state and a 5x5 view) and the first stored
training kitchens, prints every optimal option's effects, preconditions (with the intervention tier
that showed each: :mod:`factoring.ground_truth`) and incidental variables, and four timings per
domain: tabulating it (transition table and observation matrix), building its optimal options
(NetworkX shortest paths), and computing the ground truth (compiling the options onto the latent
states, the outcome kernel, the intervention search) — cold, and again with the options' compilation
and outcomes cached (``warm``: what an experiment pays after learning with those options). The ratio is
cold ground truth / tabulation. Each timing is the fastest of ``--repeats`` fresh builds; the numba
kernel is loaded before timing starts.

    python benchmarks/ground_truth.py [--grid 3] [--kitchens 3] [--repeats 3]

The last line is JSON: per domain ``{"suite", "domain", "states", "tabulate_s", "options_s",
"ground_truth_s", "warm_s", "ratio"}`` and the median ratio per suite.
"""

from __future__ import annotations

import json
import statistics
import time
from collections.abc import Callable
from functools import partial

from bench_options import parse_options

from factoring.ground_truth import GroundTruth, ground_truth
from kitchen_sim.domain import KitchenDomain
from minigrid_like.domain import GridDomain
from scenes.grid_sampler import sample_suite
from scenes.kitchen_dataset import load_kitchen_layout

OPTIONS = {
    "grid": (3, "grid training layouts of suite seed 0 (0 for none)"),
    "kitchens": (3, "stored training kitchens (0 for none)"),
    "repeats": (3, "fresh builds per grid domain; the best is kept"),
    "kitchen_repeats": (1, "fresh builds per kitchen"),
}
"""The command line: ``--name`` per entry, ``(default, help)`` (:mod:`bench_options`)."""

SHOWN = 8
"""Incidental variables listed per option before the rest are counted."""
TIMINGS = ("tabulate_s", "options_s", "ground_truth_s", "warm_s")


def timed(build: Callable[[], object], repeats: int) -> dict[str, object]:
    """Fastest of ``repeats`` fresh builds of a domain: tabulation, options, ground truth."""
    best = dict.fromkeys(TIMINGS, float("inf"))
    for _ in range(repeats):
        start = time.perf_counter()
        domain = build()
        tabulated = time.perf_counter()
        domain.optimal_options()
        optioned = time.perf_counter()
        truths = ground_truth(domain)
        done = time.perf_counter()
        ground_truth(domain)  # the options' compilation and outcomes are now cached, as after learning
        warm = time.perf_counter()
        seconds = (tabulated - start, optioned - tabulated, done - optioned, warm - done)
        for key, value in zip(TIMINGS, seconds, strict=True):
            best[key] = min(best[key], value)
    return {"domain": domain, "truths": truths, **best}


def kitchen(ref: str) -> KitchenDomain:
    """A stored kitchen, tabulated as the kitchen experiment tabulates it."""
    return KitchenDomain.from_layout(load_kitchen_layout(ref), name=ref)


def describe(truth: GroundTruth) -> list[str]:
    """Readable lines for one option's ground truth."""
    evidence = ", ".join(f"{name} ({tier})" for name, tier in sorted(truth.evidence.items()))
    incidental = sorted(truth.incidental)
    more = f" ... +{len(incidental) - SHOWN}" if len(incidental) > SHOWN else ""
    return [
        f"  {truth.option}: completes from {truth.completed} of {truth.initiable} initiation states",
        f"    effects       {', '.join(sorted(truth.effects)) or '-'}",
        f"    preconditions {evidence or '-'}",
        f"    incidental    {', '.join(incidental[:SHOWN]) or '-'}{more}",
    ]


def main() -> None:
    args = parse_options(__doc__, OPTIONS)

    layouts = sample_suite(0).train[: args.grid]
    if layouts:
        ground_truth(GridDomain(layouts[0]))  # load the compiled outcome kernel before timing
    cases: list[tuple[str, str, Callable[[], object], int]] = []
    for i, layout in enumerate(layouts):
        cases.append(("grid", f"grid train/{i}", partial(GridDomain, layout), args.repeats))
        cases.append(("grid", f"grid train/{i} 5x5", partial(GridDomain, layout, view_size=5), args.repeats))
    for i in range(args.kitchens):
        ref = f"train/{i}"
        cases.append(("kitchen", f"kitchen {ref}", partial(kitchen, ref), args.kitchen_repeats))

    rows = []
    for suite, name, build, repeats in cases:
        result = timed(build, repeats)
        domain = result["domain"]
        states = domain.transition_table().n_states
        ratio = result["ground_truth_s"] / result["tabulate_s"]
        print(
            f"{name}: {states} states, {len(domain.variable_names)} variables; tabulate "
            f"{result['tabulate_s']:.3f} s, options {result['options_s']:.3f} s, ground truth "
            f"{result['ground_truth_s']:.3f} s (ratio {ratio:.2f}); {result['warm_s']:.3f} s with the "
            "options already compiled"
        )
        for truth in result["truths"].values():
            print("\n".join(describe(truth)))
        rows.append(
            {
                "suite": suite,
                "domain": name,
                "states": states,
                **{k: round(result[k], 4) for k in TIMINGS},
                "ratio": round(ratio, 3),
            }
        )
    medians = {
        suite: round(statistics.median(r["ratio"] for r in rows if r["suite"] == suite), 3)
        for suite in sorted({r["suite"] for r in rows})
    }
    print(json.dumps({"domains": rows, "median_ratio": medians}))


if __name__ == "__main__":
    main()
