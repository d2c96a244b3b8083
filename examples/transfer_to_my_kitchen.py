"""Transfer the factored options of a finished kitchen run to your own kitchen, and compare with no options.

A run (``factored-skills kitchen run --preset quick --out results/kitchen``) writes ``factored_sets.json``:
for every seed, the training kitchens it explored and φ — the variables each option depends on — after
each of them. This script takes one seed's φ, rebuilds that seed's options (``pickupPan`` and
``placePan``, shortest paths in its first training kitchen), factors them with φ and lets SMDP
Q-learning use them in a kitchen the run never saw — yours (``--layout FILE``) or, by default, a
freshly sampled one — against Q-learning with primitive actions only. Both learn from the same start
poses with the same random numbers, with the kitchen run's settings (γ, α, ε, episode cap:
``KitchenArgs().config()``).

The pieces are the library's own: ``KitchenDomain.from_layout`` tabulates a kitchen (PyBullet,
headless), ``factored_test_options("transferred", ...)`` factors the source options — initiation and
termination sets projected on φ, policies acting on the projected state — and ``smdp_q_learning`` learns.

    factored-skills kitchen run --preset quick --out results/kitchen
    python examples/transfer_to_my_kitchen.py --run results/kitchen                    # a sampled kitchen
    python examples/transfer_to_my_kitchen.py --run results/kitchen --layout my_kitchen.json --starts 10
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from factored_skills.experiments.kitchen.settings import KitchenArgs
from factoring.evaluation import factored_test_options
from factoring.metrics import total_reward
from factoring.smdp import smdp_q_learning
from kitchen_sim.domain import KitchenDomain
from kitchen_sim.planning import check_solvable
from scenes.kitchen_dataset import load_kitchen_layout
from scenes.kitchen_layout import KitchenLayout, load_layout_file
from scenes.kitchen_sampler import KitchenLayoutSampler


def run_phi(run: Path, seed: str, after: int | None) -> tuple[str, int, dict[str, frozenset[str]], dict]:
    """The run's source kitchen, number of training kitchens, φ per option, and its settings."""
    sets = json.loads((run / "factored_sets.json").read_text(encoding="utf-8"))
    settings = json.loads((run / "summary.json").read_text(encoding="utf-8"))["args"]
    if seed not in sets:
        raise SystemExit(
            f"error: {run}/factored_sets.json has no seed {seed} (seeds: {[k for k in sets if k.isdigit()]})"
        )
    entry = sets[seed]
    n = after or len(entry["after_layouts"])
    if str(n) not in entry["after_layouts"]:
        raise SystemExit(
            f"error: --after {n}: the run has 1..{len(entry['after_layouts'])} training kitchens"
        )
    phi = {option: frozenset(names) for option, names in entry["after_layouts"][str(n)].items()}
    return entry["train_layouts"][0], n, phi, settings


def my_kitchen(path: Path | None, seed: int) -> KitchenLayout:
    """Your layout file, or a kitchen sampled from ``seed`` (checked solvable by the simulator)."""
    if path is not None:
        layout = load_layout_file(path)
        check_solvable(layout)
        return layout
    sampler = KitchenLayoutSampler(validator=check_solvable)
    return sampler.sample(np.random.default_rng([2026, seed]), name=f"sampled-{seed}")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--run", type=Path, required=True, help="the --out folder of a finished kitchen run")
    parser.add_argument("--layout", type=Path, help="your kitchen layout file (default: a sampled kitchen)")
    parser.add_argument("--sample-seed", type=int, default=7, help="seed of the sampled kitchen")
    parser.add_argument("--seed", default="0", help="which seed of the run to take phi from")
    parser.add_argument("--after", type=int, help="phi after this many training kitchens (default: all)")
    parser.add_argument("--starts", type=int, default=5, help="random start poses (one learning run each)")
    parser.add_argument(
        "--episodes", type=int, help="episodes per learning run (default: the kitchen's 2000)"
    )
    parser.add_argument("--rng", type=int, default=0, help="seed of the start poses and the learners")
    args = parser.parse_args(argv)

    source_ref, n, phi, settings = run_phi(args.run, args.seed, args.after)
    kitchen = KitchenArgs()  # the kitchen's settings: gamma 0.9, alpha 0.1, epsilon 0.1, <= 500 steps
    config = kitchen.config(args.episodes)
    bearing = bool(settings.get("bearing", kitchen.bearing))  # phi names <Object>.bearing if the run had it
    source = KitchenDomain.from_layout(load_kitchen_layout(source_ref), name=source_ref, bearing=bearing)
    layout = my_kitchen(args.layout, args.sample_seed)
    mine = KitchenDomain.from_layout(layout, name=layout.name or "my kitchen", bearing=bearing)
    options, skipped = factored_test_options("transferred", mine, source.options(), phi)
    print(f"phi after {n} training kitchens of seed {args.seed} (options from {source_ref}):")
    for option in sorted(phi):
        print(f"  phi({option}) = {{{', '.join(sorted(phi[option]))}}}")
    for skip in skipped:
        print(f"  {skip.option} left out: {skip.reason}")
    print(f"target: {mine!r}")

    rng = np.random.default_rng(args.rng)
    starts = mine.random_starts(rng, args.starts)
    areas: dict[str, list[float]] = {"factored options": [], "no options": []}
    stuck: dict[str, int] = {}
    for k, start in enumerate(starts):
        for method, opts in (("factored options", options), ("no options", [])):
            result = smdp_q_learning(
                start, opts, np.random.default_rng([args.rng, k]), config
            )  # same numbers
            areas[method].append(total_reward(result.episode_rewards))
            if opts:
                for option, count in result.stuck_counts().items():
                    stuck[option] = stuck.get(option, 0) + count
    print(
        f"\ntotal reward (area under the curve) over {args.starts} starts, {config.n_episodes} episodes each:"
    )
    for method, values in areas.items():
        print(f"  {method:<18} {np.mean(values):>12,.0f} ± {np.std(values):,.0f}")
    gain = np.subtract(areas["factored options"], areas["no options"])
    print(f"  gain of factored over no options: {gain.mean():+,.0f} (paired over starts)")
    print(f"  executions of the factored options that got stuck: {stuck or 'none'}")
    print(f"settings: {dataclasses.asdict(config)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
