"""The protocol shared by `grid redundant` and `grid noisy`: domains that fill with added variables (§4.5).

Per seed, and for every number ``N`` of added variables (``--n-values``):

1. **Domains.** The seed's training and test layouts are those of every grid experiment, observed with the
   local view plus ``N`` redundant or noisy variables (:mod:`factored_skills.experiments.grid.extra_variable_domains`).
   The episode cap is 1000 steps (§4.5: "so that the change in performance as additional variables are
   added can be clearly seen").
2. **Factored options** follow the grouping experiment (§4.4.1), the protocol §4.5 says it extends: the
   first training domain's optimal options are learned once and carried on; after each training domain
   the trees are refitted on all logs so far, Algorithm 1 gives φ, Algorithm 2 groups it and the factored
   options (policies acting on the projected state) explore the next training domain. The factored options
   after the last training domain — the point of Fig. 4.9 / 4.10 — learn in every test domain.
3. **Baselines** in the same test domains with the same random numbers: perfect, none and unfactored
   (:mod:`factoring.evaluation`).
   Two settings change what the factored options (and the φ ablations, tested like them) learn with:
   ``--test-options`` (``transferred``: the first training domain's options, as above; ``own``: φ applied
   to each test domain's own optimal options, §4.3's rule) and ``--top-level`` (``full``: the top-level
   Q-table keyed by the whole observation, noise included; ``abstraction``: keyed by the
   abstraction the factoring implies, the agent's variables and the union of φ, :mod:`factoring.
   abstraction`). The baselines always learn over the full observation.
4. **DOORMAX** learns every test domain from scratch through the grid OO-MDP, both without the added
   variables (``doormax``) and with them described (``doormax_added_in``)
   (:mod:`factored_skills.experiments.grid.doormax_runs`).

Two budgets exist because noise makes parts of the protocol expensive; the noisy preset trims both and
``summary.json``'s ``args`` records them. ``--doormax-noisy-steps`` caps the steps of ``doormax_added_in``
per noisy test domain (it never sees a state twice there, so it explores at random for whole episodes);
the tables mark the curves it filled.
``--train-episodes`` sets the exploration episodes per training domain apart from the test domains'
``--episodes``: with noise no observation repeats, random exploration logs an execution for nearly every
step, and refitting trees over continuous noise columns on such logs grows with their size. The README
gives the measured costs.

Outputs in ``--out``: see :mod:`factored_skills.experiments.grid.extra_variables_report`.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from factored_skills.experiments.grid.arguments import (
    AddedVariablesArgs,
    parse_n_values,
)
from factored_skills.experiments.grid.doormax_runs import (
    DoormaxCurve,
    doormax_unit,
    doormax_units,
    doormax_variants,
    unit_of,
)
from factored_skills.experiments.grid.extra_variable_domains import (
    EXPERIMENT_CODE,
    Kind,
    build_domain,
    redundant_seed,
    seed_layouts,
    smdp_learner,
)
from factored_skills.experiments.plumbing import rng_factory
from factoring import methods as registry
from factoring.abstraction import AbstractedDomain, implied_variables
from factoring.controls import learned_effects
from factoring.diagnostics import diagnose, merge_profiles
from factoring.evaluation import evaluate, factored_test_options
from factoring.ground_truth import ground_truth
from factoring.learning import LearnSetting, learn_factored_sets
from factoring.methods import TestBed, compare, oracle_of
from factoring.phi_scores import oracle_sets, phi_scores
from factoring.sweep import Unit

__all__ = ["AddedRun", "AddedVariablesArgs", "assemble", "parse_n_values", "run_unit", "units"]


@dataclass
class AddedRun:
    """What one seed produced, for every N (curves averaged over the seed's test domains)."""

    seed: int
    n_values: tuple[int, ...]
    factored: np.ndarray
    """``(N values, episodes)``: factored options after the last training task."""
    training: np.ndarray
    """``(N values, training tasks, training episodes)``: the learning curves in the training domains."""
    baselines: dict[str, np.ndarray]
    """Every registered method and each DOORMAX variant run -> ``(N values, episodes)``."""
    doormax_measured: dict[str, np.ndarray]
    """Per DOORMAX variant, ``(N values, test domains)``: episodes actually run (the rest is filled)."""
    doormax_steps: dict[str, np.ndarray]
    """Per DOORMAX variant, ``(N values, test domains)``: environment steps."""
    doormax_unlearnable: dict[str, list[dict[str, int]]]
    """Per DOORMAX variant, per N: unlearnable (action/class/attribute) -> in how many test domains."""
    factored_sets: list[list[dict[str, list[str]]]]
    """Per N, per task count: φ per option after grouping."""
    raw_factored_sets: list[list[dict[str, list[str]]]]
    """Per N, per task count: Algorithm 1's φ per option."""
    skipped: list[dict[str, int]]
    """Per N: why options got no factored version after the last task."""
    stuck: list[int]
    """Per N: option executions ended by a stuck rule after the last task, summed over test domains."""
    train_layouts: list[int | str]
    """Index in the suite's training layouts, or the file read (``--train-domains PATH``)."""
    test_layouts: list[int | str]
    train_colours: list[tuple[str, str]] = field(default_factory=list)
    diagnostics: list[dict[str, dict[str, float]]] = field(default_factory=list)
    """Per N: the factored options' diagnostics after the last task (:mod:`factoring.diagnostics`)."""
    phi_scores: list[list[dict]] = field(default_factory=list)
    """Per N, per task count: φ after grouping scored against the ground truth, per option."""


def units(kind: Kind, args: AddedVariablesArgs) -> list[Unit]:
    """Per seed: the SMDP methods at every N (``smdp``, method ``n<N>``), then DOORMAX's runs
    (:func:`~factored_skills.experiments.grid.doormax_runs.doormax_units`)."""
    smdp = [Unit("smdp", seed, f"n{n}") for seed in range(args.seeds) for n in args.ns]
    doormax = doormax_units(args.ns, doormax_variants(kind, args))
    return smdp + [Unit("doormax", seed, u) for seed in range(args.seeds) for u in doormax]


def run_unit(payload: tuple[Kind, AddedVariablesArgs], unit: Unit) -> dict | list[DoormaxCurve]:
    """One unit: the SMDP methods for one (seed, N), or DOORMAX in the seed's test domains at one N."""
    kind, args = payload
    if unit.stage == "doormax":
        return doormax_unit(kind, args, unit.seed, unit.method)
    return smdp_unit(kind, args, unit.seed, int(unit.method[1:]))


def _truth_domain(kind: Kind, args: AddedVariablesArgs, seed: int, domain, layout, split: str, index: int):
    """The domain whose rules give the ground truth: ``domain`` itself, or with noise the same layout
    without it (ground truth needs a deterministic observation; noise is never relevant)."""
    if kind == "redundant" or not getattr(domain, "noise_block", None):
        return domain
    return build_domain(
        kind, layout, 0, args.view_size, args.policy_scope, redundant_seed(seed, split, index)
    )


def tested_options(args: AddedVariablesArgs, test, source, sets_for) -> tuple[list[list], list]:
    """Per test domain, the factored options of ``--test-options`` with the φ ``sets_for(j)`` (the same
    options in every domain for transferred ones), and the first test domain's skipped options."""
    if args.test_options == "transferred":
        options, skips = factored_test_options("transferred", test[0], source, sets_for(0))
        return [options] * len(test), skips
    chosen = [factored_test_options("own", domain, source, sets_for(j)) for j, domain in enumerate(test)]
    return [options for options, _ in chosen], chosen[0][1]


def top_level_domains(args: AddedVariablesArgs, test, sets_for) -> list:
    """The test domains as the factored options' top-level learner sees them (``--top-level``)."""
    if args.top_level == "full":
        return list(test)
    return [
        AbstractedDomain(d, implied_variables(d.variable_names, d.variable_groups, sets_for(j)))
        for j, d in enumerate(test)
    ]


def evaluate_factored(args: AddedVariablesArgs, test, source, sets_for, rng_for):
    """The factored options of ``sets_for(j)`` learning in every test domain ``j`` (module docstring, 2):
    the evaluation, the options per test domain and the first test domain's skipped options."""
    options_for, skips = tested_options(args, test, source, sets_for)
    domains = top_level_domains(args, test, sets_for)
    return evaluate(domains, options_for, args.config(), rng_for, learner=smdp_learner), options_for, skips


def added_bed(
    kind: Kind, args: AddedVariablesArgs, seed: int, train, test, layouts, rng_for, first_truths
) -> TestBed:
    """The test domains as the methods see them. Options without φ learn in the full test domains; φ
    methods are tested like the learned φ (``--test-options``, ``--top-level``). The oracle is the ground
    truth of the rules of the domain the tested options come from (the first training domain for
    transferred options, each test domain for their own); with noise, of the same layout without it
    (noise is never relevant, and its observations are not a function of the state), while random sets
    draw from every variable of the noisy domain — one draw for every test domain with transferred
    options. ``layouts`` are the seed's training and test layouts; ``first_truths`` the ground truth of
    the first training domain's options (computed once per unit: φ is scored against it too)."""
    _, test_layouts = layouts
    source = list(train[0].options())
    config = args.config()
    transferred = args.test_options == "transferred"

    def learn(j: int, options, sets) -> np.ndarray:
        domain = test[j] if sets is None else top_level_domains(args, [test[j]], lambda _: sets)[0]
        return smdp_learner(domain, options, rng_for(("test", j)), config).episode_rewards

    def own_truth(j: int):
        truth_domain = _truth_domain(kind, args, seed, test[j], test_layouts[j], "test", j)
        return truth_domain, truth_domain.optimal_options()

    first = oracle_sets(first_truths)
    return TestBed(
        test,
        source,
        learn,
        factor=lambda j, sets: factored_test_options(
            args.test_options, test[0 if transferred else j], source, sets
        )[0],
        oracle=(lambda j: first) if transferred else oracle_of(own_truth),
        pool=lambda j: (train[0] if transferred else test[j]).variable_names,
        draw=lambda j, stream: rng_for(("test", 0 if transferred else j, stream)),
    )


def smdp_unit(kind: Kind, args: AddedVariablesArgs, seed: int, n: int) -> dict:
    """The training loop with N added variables, then factored and the baselines in the test domains."""
    _, _, train_layouts, test_layouts = seed_layouts(args, seed)
    rng_for = rng_factory(EXPERIMENT_CODE, seed)
    train = [
        build_domain(kind, layout, n, args.view_size, args.policy_scope, redundant_seed(seed, "train", i))
        for i, layout in enumerate(train_layouts)
    ]
    test = [
        build_domain(kind, layout, n, args.view_size, args.policy_scope, redundant_seed(seed, "test", j))
        for j, layout in enumerate(test_layouts)
    ]
    # The grouping experiment's training loop; the test domains are evaluated after the last task only
    # (the point of Fig. 4.9 / 4.10), with the keys ("test", j) every method uses.
    train_config = args.config(args.train_episodes or None)
    setting = LearnSetting("transferred", train_config, args.factorer(seed), args.group_threshold())
    loop = learn_factored_sets(train, setting, rng_for, learner=smdp_learner)
    source = list(train[0].options())
    truths = ground_truth(
        _truth_domain(kind, args, seed, train[0], train_layouts[0], "train", 0)
    )  # its options
    learned = loop[-1].factored_sets
    factored, options_for, skips = evaluate_factored(args, test, source, lambda j: learned, rng_for)
    bed = added_bed(kind, args, seed, train, test, (train_layouts, test_layouts), rng_for, truths)
    compared = compare(bed, registry.once())
    bed.learned = learned  # the controls matched to the φ learned after the last task
    bed.learned_effects = learned_effects(loop[-1].factorer)
    compared.update(compare(bed, registry.matched()))
    return {
        "factored": factored.rewards.mean(axis=0),
        "training": np.stack([step.train_rewards for step in loop]),
        **{name: curves.mean(axis=0) for name, curves in compared.items()},
        "phi_scores": [phi_scores(step.factored_sets, truths) for step in loop],
        "factored_sets": [{k: sorted(v) for k, v in step.factored_sets.items()} for step in loop],
        "raw_factored_sets": [{k: sorted(v) for k, v in step.raw_factored_sets.items()} for step in loop],
        "skipped": dict(Counter(skip.reason.split(":")[0] for skip in skips)),
        "stuck": int(sum(sum(counts.values()) for counts in factored.stuck)),
        "diagnostics": merge_profiles(
            diagnose(domain, options, counts, args.config().gamma)
            for domain, options, counts in zip(test, options_for, factored.stop_counts)
        ),
    }


def assemble(kind: Kind, args: AddedVariablesArgs, results: Mapping[Unit, object], seed: int) -> AddedRun:
    """One seed's :class:`AddedRun` from its units' results."""
    train_idx, test_idx, train_layouts, _ = seed_layouts(args, seed)
    parts = [results[Unit("smdp", seed, f"n{n}")] for n in args.ns]
    doormax = {
        variant: [results[Unit("doormax", seed, unit_of(variant, n))] for n in args.ns]
        for variant in doormax_variants(kind, args)
    }
    return AddedRun(
        seed=seed,
        n_values=args.ns,
        factored=np.stack([p["factored"] for p in parts]),
        training=np.stack([p["training"] for p in parts]),
        baselines={
            **{
                m.name: np.stack([p[m.name] for p in parts]) for m in registry.applicable(registry.compared())
            },
            **{
                variant: np.stack([np.mean([r.curve for r in runs], axis=0) for runs in per_n])
                for variant, per_n in doormax.items()
            },
        },
        doormax_measured={
            v: np.array([[r.measured for r in runs] for runs in per_n], dtype=np.int64)
            for v, per_n in doormax.items()
        },
        doormax_steps={
            v: np.array([[r.steps for r in runs] for runs in per_n], dtype=np.int64)
            for v, per_n in doormax.items()
        },
        doormax_unlearnable={
            v: [dict(Counter(name for r in runs for name in r.unlearnable)) for runs in per_n]
            for v, per_n in doormax.items()
        },
        factored_sets=[p["factored_sets"] for p in parts],
        raw_factored_sets=[p["raw_factored_sets"] for p in parts],
        skipped=[p["skipped"] for p in parts],
        stuck=[p["stuck"] for p in parts],
        diagnostics=[p["diagnostics"] for p in parts],
        phi_scores=[p["phi_scores"] for p in parts],
        train_layouts=train_idx,
        test_layouts=test_idx,
        train_colours=[layout.colours for layout in train_layouts],
    )
