"""Where the time of `factored-skills kitchen run` goes, how big the kitchens are, and what bearing buys.

What is measured (one process, no worker pool, so cProfile sees everything):

* ``tabulation``: latent states and seconds of :func:`kitchen_sim.tabulation.tabulate_kitchen` per stored
  layout with the experiment's rule (``put_pan_on="burner"``), and for ``--any-layout`` with the pan
  allowed back onto counters (``"any"``), with the fraction of states that have an observation of their
  own (the rest share it with another state: aliasing).
* ``profile``: cProfile of one seed of the chosen preset (``--preset quick`` by default): its training
  kitchens (:func:`train_seed`) and every test kitchen (:func:`evaluate_unit`). Cumulative seconds of
  the parts that matter: PyBullet tabulation, option construction (NetworkX), SMDP learning split into
  ``compile_options`` (evaluating options on every state, plain Python), the random numbers drawn up
  front, the numba kernels, and the tree fits (scikit-learn). Also the 12 most expensive functions.
* ``bearing``: the reason for ``<Name>.bearing``. With φ = the Pan's variables, the first training
  kitchen's options are projected and transferred to the seed's test kitchens, with and without bearing
  in the state: area under the curve against no options and the share of stuck option executions.

Run: ``python benchmarks/kitchen_run_profile.py [--preset quick|paper] [--seed 0] [--all-layouts]``.
The last line is JSON.
"""

from __future__ import annotations

import cProfile
import io
import json
import pstats
import time
from dataclasses import replace

import numpy as np
from bench_options import parse_options

from factored_skills.experiments.kitchen.evaluation import evaluate_unit
from factored_skills.experiments.kitchen.layouts import seed_design
from factored_skills.experiments.kitchen.settings import EXPERIMENT_CODE, PRESETS, EvalUnit, KitchenArgs
from factored_skills.experiments.kitchen.training import train_seed
from factored_skills.experiments.plumbing import rng_factory
from factoring.options import apply_factoring
from factoring.smdp import SMDPConfig, smdp_q_learning
from factoring.sweep import Unit
from kitchen_sim.domain import KitchenDomain
from kitchen_sim.tabulation import tabulate_kitchen
from scenes.kitchen_dataset import SPLITS, load_kitchen_layout

OPTIONS = {
    "preset": (tuple(PRESETS), "the experiment preset profiled"),
    "seed": (0, "the seed profiled"),
    "all_layouts": (False, "tabulate all 30 stored layouts"),
    "any_layout": ("train/1", "layout tabulated with put_pan_on='any'"),
    "ablation_episodes": (500, "episodes per ablation run"),
    "ablation_starts": (5, "start poses per ablation"),
}
"""The command line: ``--name`` per entry, ``(default, help)`` (:mod:`bench_options`)."""

PARTS = {
    "tabulate_kitchen": "tabulation (PyBullet queries)",
    "task_options": "pickupPan/placePan (NetworkX shortest paths)",
    "smdp_q_learning": "SMDP Q-learning, all of it",
    "compile_options": "  compile_options (options on every state, Python)",
    "draw_uniforms": "  random numbers drawn up front",
    "run_episodes": "  the numba episode loop",
    "option_outcomes": "  option outcomes (numba)",
    "fit": "tree fits (OptionFactorer.fit)",
    "join_trajectories": "joining logs",
    "film_rollout": "frames and MP4",
}


def tabulation(refs: list[str], any_ref: str) -> dict[str, object]:
    rows = {}
    for ref in refs:
        tables = tabulate_kitchen(load_kitchen_layout(ref), name=ref)
        rows[ref] = {"states": tables.table.n_states, "seconds": round(tables.seconds, 3)}
        unique = np.unique(tables.observations, axis=0).shape[0]
        rows[ref]["own_observation"] = round(unique / tables.table.n_states, 4)
    tables = tabulate_kitchen(load_kitchen_layout(any_ref), name=any_ref, put_pan_on="any")
    unique = np.unique(tables.observations, axis=0).shape[0]
    states = [r["states"] for r in rows.values()]
    seconds = [r["seconds"] for r in rows.values()]
    return {
        "burner": rows,
        "burner_states_min_max": [min(states), max(states)],
        "burner_seconds_mean": round(float(np.mean(seconds)), 3),
        "any": {
            "layout": any_ref,
            "states": tables.table.n_states,
            "seconds": round(tables.seconds, 2),
            "own_observation": round(unique / tables.table.n_states, 4),
        },
    }


def profile_one_seed(args: KitchenArgs, seed: int) -> dict[str, object]:
    profiler = cProfile.Profile()
    started = time.perf_counter()
    profiler.enable()
    training = train_seed(args, seed)
    trained = time.perf_counter()
    units = {
        Unit("eval", seed, part=j): EvalUnit(seed, j, ref, training.design.test_starts[j],
                                             training.design.train_refs[0], training.factored_sets, keep_q=False)
        for j, ref in enumerate(training.design.test_refs)
    }  # fmt: skip
    for key in units:
        evaluate_unit((args, units), key)
    profiler.disable()
    finished = time.perf_counter()
    stats = pstats.Stats(profiler)
    cumulative: dict[str, float] = {}
    for (filename, _, name), (_, _, _, cum, _) in stats.stats.items():
        if name in PARTS and (name != "fit" or filename.endswith("factorer.py")):
            cumulative[name] = cumulative.get(name, 0.0) + cum
    text = io.StringIO()
    pstats.Stats(profiler, stream=text).sort_stats("cumulative").print_stats(12)
    return {
        "seconds_training": round(trained - started, 2),
        "seconds_test_kitchens": round(finished - trained, 2),
        "seconds_total": round(finished - started, 2),
        "parts": {PARTS[k]: round(v, 2) for k, v in cumulative.items()},
        "top": text.getvalue(),
    }


def bearing_ablation(args: KitchenArgs, seed: int, episodes: int, starts: int) -> dict[str, object]:
    design = seed_design(args, seed)
    config = SMDPConfig(args.gamma, args.alpha, args.epsilon, episodes, args.max_steps)
    rng_for = rng_factory(EXPERIMENT_CODE, seed)
    found = {}
    for bearing in (True, False):
        source = KitchenDomain.from_layout(load_kitchen_layout(design.train_refs[0]), bearing=bearing)
        pan = [v for v in source.variable_names if v.startswith("Pan.")]
        options, _ = apply_factoring(source.options(), {"pickupPan": pan, "placePan": pan}, "projected")
        curves = {"factored": [], "none": []}
        stuck = executions = 0
        j = 0
        for ref, chosen in zip(design.test_refs, design.test_starts):
            test = KitchenDomain.from_layout(load_kitchen_layout(ref), name=ref, bearing=bearing)
            for k in chosen[:starts]:
                view = test.with_start(int(test.tables.start_indices[k]))
                result = smdp_q_learning(view, options, rng_for(("test", j)), config)
                curves["factored"].append(result.episode_rewards)
                curves["none"].append(smdp_q_learning(view, [], rng_for(("test", j)), config).episode_rewards)
                stuck += int(result.stop_counts[:, 3:].sum())
                executions += int(result.stop_counts.sum())
                j += 1
        found["with_bearing" if bearing else "without_bearing"] = {
            "phi": pan,
            "auc_factored": round(float(np.mean(curves["factored"], axis=0).sum()), 1),
            "auc_none": round(float(np.mean(curves["none"], axis=0).sum()), 1),
            "stuck_rate": round(stuck / executions, 4) if executions else None,
            "runs": j,
        }
    return found


def main() -> None:
    options = parse_options(__doc__, OPTIONS)
    args = replace(KitchenArgs(), **PRESETS[options.preset])
    refs = (
        [f"{split}/{i}" for split, n in SPLITS.items() for i in range(n)]
        if options.all_layouts
        else ["train/0", "train/1", "test/0"]
    )
    report: dict[str, object] = {"preset": options.preset, "seed": options.seed}
    report["tabulation"] = tabulation(refs, options.any_layout)
    print("tabulation:", json.dumps(report["tabulation"], indent=1))
    profile = profile_one_seed(args, options.seed)
    print(profile.pop("top"))
    report["profile"] = profile
    print("profile:", json.dumps(profile, indent=1))
    report["bearing"] = bearing_ablation(
        args, options.seed, options.ablation_episodes, options.ablation_starts
    )
    print("bearing:", json.dumps(report["bearing"], indent=1))
    print(json.dumps(report))


if __name__ == "__main__":
    main()
