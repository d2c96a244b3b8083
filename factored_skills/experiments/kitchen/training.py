"""The training stage of the kitchen experiments: one seed's training kitchens explored one after another, φ learned
after each (:func:`factoring.learning.learn_factored_sets`; the protocol is in
:mod:`factored_skills.experiments.kitchen.settings`).
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from factored_skills.experiments.kitchen.layouts import seed_design
from factored_skills.experiments.kitchen.settings import (
    EXPERIMENT_CODE,
    STOP_NAMES,
    KitchenSettings,
    KitchenTraining,
    kitchen_domain,
    tree_variables,
)
from factored_skills.experiments.plumbing import phi_per_step, rng_factory
from factoring.controls import learned_effects
from factoring.ground_truth import ground_truth
from factoring.learning import LearnSetting, learn_factored_sets
from factoring.multistart import MultiStartLearner
from factoring.policy_truth import with_policy
from factoring.target_view import target_groups


def stop_counts(counts: np.ndarray, names: Sequence[str]) -> dict[str, dict[str, int]]:
    """Per option name, how its executions ended (``counts[option, stop reason]``), by :data:`STOP_NAMES`."""
    return {name: dict(zip(STOP_NAMES, map(int, row))) for name, row in zip(names, counts)}


def train_seed(args: KitchenSettings, seed: int) -> KitchenTraining:
    """The training loop of one seed (module docstring), via :func:`factoring.learning.learn_factored_sets`."""
    started = time.perf_counter()
    design = seed_design(args, seed)
    domains = [kitchen_domain(ref, args, args.train_task) for ref in design.train_refs]
    drawn = tree_variables(args.train_task, domains[0].variable_names)
    explorer = MultiStartLearner(args.train_starts)
    setting = LearnSetting(
        "own" if args.explore == "own" else "transferred",
        args.config(args.train_episodes),
        args.factorer(seed),
        args.group_threshold(),
    )
    steps = learn_factored_sets(domains, setting, rng_factory(EXPERIMENT_CODE, seed), explorer)
    truths = ground_truth(domains[0], domains[0].options())  # the options' own kitchen's rules
    if (
        args.train_task == args.test_task
    ):  # the policy truth: the source kitchen's and the seed's test kitchens'
        tests = [kitchen_domain(ref, args) for ref in design.test_refs]
        truths = with_policy(
            truths, [(domains[0], domains[0].options())] + [(t, t.optimal_options()) for t in tests]
        )
    targets = []
    if args.policy_inputs == "portable":
        logs = [(s.trajectories, d.value_referents()) for s, d in zip(steps, domains)]
        # lifted: the receptacle class an option's end state names is read from its relations (on(Mug, Sink))
        # whether or not phi holds them; instance variables: from phi's parentReceptacle, as before
        relations = {v for d in domains if d.lifted for v in d.value_referents()}
        targets = [
            {
                name: list(target_groups(logs[:n], name, set(phi) | relations))
                for name, phi in steps[n - 1].factored_sets.items()
            }
            for n in range(1, len(steps) + 1)
        ]
    draw = (1, len(steps)) if seed == 0 else ()
    trees = {
        n: {
            v: (steps[n - 1].factorer.trees_[v], steps[n - 1].factorer.feature_names_)
            for v in drawn
            if v in steps[n - 1].factorer.trees_
        }
        for n in draw
    }
    return KitchenTraining(
        design=design,
        **phi_per_step(steps, truths),
        train_rewards=np.vstack([s.train_rewards for s in steps]),
        train_log_sizes=[s.train_log_size for s in steps],
        train_stops=[stop_counts(counts, names) for names, counts in explorer.stop_counts],
        tree_sizes=[
            {v: int(s.factorer.trees_[v].tree_.node_count) for v in drawn if v in s.factorer.trees_}
            for s in steps
        ],
        tables={
            d.name: {"states": d.transition_table().n_states, "seconds": round(d.tables.seconds, 3)}
            for d in domains
        },
        trees=trees,
        seconds=time.perf_counter() - started,
        policy_targets=targets,
        learned_effects=[{k: sorted(v) for k, v in learned_effects(s.factorer).items()} for s in steps],
        policy_truth={name: sorted(t.policy) for name, t in truths.items() if t.policy is not None},
    )
