"""The test stage of the kitchen experiments: every method in one held-out kitchen, after each number of training
kitchens (the protocol is in :mod:`factored_skills.experiments.kitchen.settings`).

The factored options are the source kitchen's options with φ applied (``--policy-inputs phi``) or with a target view
(``portable``), carried across tasks by the binding learned from both tasks' option executions
(:mod:`factoring.binding`, lifted variables) or by the hand-written role table (:mod:`kitchen_sim.tasks.roles`,
``--variables instance``); the baselines (perfect, none, unfactored) and the φ controls (oracle, random, all
variables, effects only) run from the same starts with the same random numbers, and every φ control through the
learned φ's own machinery (:func:`kitchen_bed`).
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from factored_skills.experiments.kitchen.settings import (
    EXPERIMENT_CODE,
    EvalResult,
    EvalUnit,
    KitchenSettings,
    content_key,
    kitchen_domain,
)
from factored_skills.experiments.kitchen.training import stop_counts
from factored_skills.experiments.plumbing import rng_factory
from factoring import methods as registry
from factoring.agent_space import class_frame_sets
from factoring.binding import ClassBinding, bind_options, carry_bound
from factoring.diagnostics import initiation_precision
from factoring.evaluation import evaluate, factored_test_options
from factoring.methods import TestBed, compare, oracle_of
from factoring.options import ExecutableOption, FactoredOption, missing_variables
from factoring.smdp import smdp_q_learning
from factoring.sweep import Unit
from factoring.target_view import apply_portable, with_target_view
from kitchen_sim.domain import KitchenDomain
from kitchen_sim.tasks.roles import role_map

_BINDINGS: dict[tuple[str, ...], ClassBinding] = {}


def learned_binding(args: KitchenSettings, source: KitchenDomain, test: KitchenDomain) -> ClassBinding:
    """The binding of the source kitchen's skills to the test kitchen's (:func:`factoring.binding.bind_options`),
    computed once per pair of kitchens and tasks (a layout file's content is part of the key)."""
    key = (source.name, content_key(source.name), source.task, test.name, content_key(test.name), test.task)
    if key not in _BINDINGS:
        gamma = args.config().gamma
        _BINDINGS[key] = bind_options(source, source.options(), test, test.options(), gamma)
    return _BINDINGS[key]


def carry_across(
    args: KitchenSettings, options: list, source: KitchenDomain, test: KitchenDomain
) -> tuple[list, dict[str, str]]:
    """Options of the training task as the test task gets them: unchanged within one task; across tasks by
    the learned binding (lifted variables) or the hand-written role table (instance variables)."""
    if args.train_task == args.test_task:
        return options, {}
    if test.lifted:
        return carry_bound(options, learned_binding(args, source, test))
    return role_map(args.train_task, args.test_task).carry(options, test.variable_names)


def view_targets(
    args: KitchenSettings, targets: Mapping[str, Sequence[str]], source: KitchenDomain, test: KitchenDomain
) -> dict[str, list[str]]:
    """An option's target classes (``placePan``: StoveBurner) named as the test task's (``placeMug``: Sink)."""
    if args.train_task == args.test_task:
        return {o: list(g) for o, g in targets.items()}
    binding = learned_binding(args, source, test)
    return {
        binding.options[o]: [binding.classes.get(g, g) for g in groups]
        for o, groups in targets.items()
        if o in binding.options
    }


def transferred_options(
    args: KitchenSettings,
    test: KitchenDomain,
    source: KitchenDomain,
    sets: Mapping[str, Iterable[str]],
    n: int,
    unit: EvalUnit,
) -> tuple[list[ExecutableOption], dict[str, str]]:
    """The factored options tested after ``n + 1`` training kitchens, by ``--policy-inputs``, and those left
    out (why).

    ``phi``: :func:`factored_options`. ``portable``: their policies also read the nearest target's egocentric
    view, voted over the training kitchens so far (:func:`factoring.target_view.apply_portable`); the test
    kitchens are then seen through :func:`evaluated_views`.
    """
    if args.policy_inputs == "phi":
        return factored_options(args, test, source, sets)
    peers = [kitchen_domain(ref, args, args.train_task).options() for ref in unit.train_refs[: n + 1]]
    targets, attributes = unit.policy_targets[n], source.egocentric_attributes
    options, skips = apply_portable(source.options(), sets, targets, attributes, peers)
    reasons = {skip.option: skip.reason for skip in skips}
    options, dropped = carry_across(args, options, source, test)
    return options, {**reasons, **dropped}  # type: ignore[return-value]


def evaluated_views(
    args: KitchenSettings,
    views: list[KitchenDomain],
    unit: EvalUnit,
    n: int,
    source: KitchenDomain | None = None,
) -> list:
    """The test kitchens as the options tested after ``n + 1`` training kitchens see them.

    ``portable``: with the target view of :func:`factoring.target_view.with_target_view` appended (the
    targets named as the test task's across tasks).
    """
    if args.policy_inputs == "phi":
        return views
    if source is None and args.train_task != args.test_task:
        raise ValueError("across tasks the target view needs the source kitchen (to bind its targets)")
    targets = view_targets(args, unit.policy_targets[n], source, views[0])  # type: ignore[arg-type]
    return [with_target_view(v, targets, v.egocentric_attributes) for v in views]


def factored_options(
    args: KitchenSettings, test: KitchenDomain, source: KitchenDomain, sets: Mapping[str, Iterable[str]]
) -> tuple[list[FactoredOption], dict[str, str]]:
    """The source kitchen's options factored with ``sets``, for ``test``, and those left out (why).

    Across tasks (training task ≠ test task) they are then carried to the test task (:func:`carry_across`:
    ``pickupPan`` → ``pickupMug``, ``Pan.*`` → ``Mug.*``).
    """
    options, skips = factored_test_options("transferred", test, source.options(), sets)
    reasons = {skip.option: skip.reason for skip in skips}
    options, dropped = carry_across(args, options, source, test)
    reasons.update(dropped)
    return options, reasons


def kitchen_bed(
    args: KitchenSettings,
    unit: EvalUnit,
    test: KitchenDomain,
    source_domain: KitchenDomain,
    views,
    config,
    rng_for,
    learned=None,
    n: int | None = None,
    seen: list | None = None,
) -> TestBed:
    """The test kitchen's starts as the methods see them, after ``n + 1`` training kitchens (``None``: all).

    Every φ method goes through the learned φ's own machinery: its options are
    :func:`transferred_options` of its φ (projected policies under ``--policy-inputs phi``; with the target
    view voted over the same training kitchens under ``portable``), carried across tasks the same way, and
    learn in the views those options read (:func:`evaluated_views`); so a φ method given the learned φ
    learns exactly the factored curve. The baselines (no φ) learn in the plain test kitchen. The source
    kitchen is the pool of random φ (drawn once per test kitchen, ``("test", slot, stream)``); the oracle's
    φ is the policy truth of the unit (:attr:`EvalUnit.oracle_sets`), or the source kitchen's I/β truth
    where none was computed (across tasks). Under the portable reading with class-level variables the
    hand-frame control applies: φ = every class-level variable (:func:`factoring.agent_space.
    class_frame_sets`), through the same machinery."""
    n = len(unit.factored_sets) - 1 if n is None else n
    source = source_domain.options()
    seed_rng = rng_factory(EXPERIMENT_CODE, unit.seed)
    if seen is None:  # the views the options of n + 1 training kitchens read (evaluate_unit passes its own)
        seen = evaluated_views(args, list(views), unit, n, source_domain)
    made: dict[frozenset, list] = {}

    def factor(j: int, sets) -> list:
        key = frozenset((option, frozenset(names)) for option, names in sets.items())  # by content
        if key not in made:  # the same options at every start
            made[key] = transferred_options(args, test, source_domain, sets, n, unit)[0]
        return made[key]

    def learn(j: int, options, sets) -> np.ndarray:
        domain = views[j] if sets is None else seen[j]
        return smdp_q_learning(domain, options, rng_for(("test", j)), config).episode_rewards

    def carry(options: list) -> list:
        return carry_across(args, options, source_domain, test)[0]

    hand = None
    if args.policy_inputs == "portable" and source_domain.lifted:  # the class-level frame, hand-given
        hand = class_frame_sets(source_domain.variable_names, source_domain.object_classes.values(), source)
    return TestBed(
        views,
        source,
        learn,
        factor=factor,
        oracle=(
            (lambda j: {name: frozenset(phi) for name, phi in unit.oracle_sets.items()})
            if unit.oracle_sets
            else oracle_of(lambda j: (source_domain, source))
        ),
        pool=lambda j: source_domain.variable_names,
        draw=lambda j, stream: seed_rng(("test", unit.slot, stream)),
        carry=carry,
        learned=learned,
        hand_frame=None if hand is None else (lambda j: hand),
    )


def evaluate_unit(payload: tuple[KitchenSettings, dict[Unit, EvalUnit]], key: Unit) -> EvalResult:
    """Run every method in one test kitchen (module docstring); ``key`` picks the kitchen."""
    args, units = payload
    unit = units[key]
    started = time.perf_counter()
    config = args.config()
    test = kitchen_domain(unit.test_ref, args)
    source_domain = kitchen_domain(unit.source_ref, args, args.train_task)
    views = [test.with_start(int(test.tables.start_indices[k])) for k in unit.starts]
    seed_rng = rng_factory(EXPERIMENT_CODE, unit.seed)
    offset = unit.slot * len(views)

    def rng_for(key: tuple) -> np.random.Generator:  # common random numbers across methods
        return seed_rng(("test", offset + int(key[1])))

    curves, stops, skipped, q_values, initiation = [], [], [], [], []
    # the views the options of each number of training kitchens read: built once, for every method
    seen_after = [
        evaluated_views(args, views, unit, n, source_domain) for n in range(len(unit.factored_sets))
    ]
    for n, sets in enumerate(unit.factored_sets):
        options, reasons = transferred_options(args, test, source_domain, sets, n, unit)
        keep_q = unit.keep_q and n == len(unit.factored_sets) - 1
        seen = seen_after[n]
        result = evaluate(seen, [options] * len(views), config, rng_for, keep_q=keep_q)
        curves.append(result.rewards.mean(axis=0))
        names = [o.name for o in options]
        stops.append(stop_counts(np.sum(result.stop_counts, axis=0), names) if names else {})
        seen_test = evaluated_views(args, [test], unit, n, source_domain)[0]
        for option in options:  # φ is checked against the source kitchen; the test kitchen may lack some
            absent = missing_variables(option, seen_test.variable_names)
            if absent:
                reasons[option.name] = f"test kitchen lacks variables of phi: {list(absent)}"
        skipped.append(reasons)
        initiation.append(initiation_precision(seen_test, options, config.gamma))
        if keep_q:
            q_values = result.q_values
    baselines = {
        name: curves.mean(axis=0)
        for name, curves in compare(
            kitchen_bed(args, unit, test, source_domain, views, config, rng_for, seen=seen_after[-1]),
            registry.once(),
        ).items()
    }
    matched: dict[str, list[np.ndarray]] = {m.name: [] for m in registry.matched()}
    for n, sets in enumerate(unit.factored_sets):  # the controls matched to the φ learned by then
        bed = kitchen_bed(
            args, unit, test, source_domain, views, config, rng_for, learned=sets, n=n, seen=seen_after[n]
        )
        bed.learned_effects = {name: frozenset(v) for name, v in unit.learned_effects[n].items()}
        for name, per_start in compare(bed, registry.matched()).items():
            matched[name].append(per_start.mean(axis=0))
    baselines.update({name: np.vstack(rows) for name, rows in matched.items()})
    return EvalResult(
        factored=np.vstack(curves),
        baselines=baselines,
        stops=stops,
        skipped=skipped,
        q_values=q_values,
        states=test.transition_table().n_states,
        seconds=time.perf_counter() - started,
        initiation=initiation,
        binding=(
            learned_binding(args, source_domain, test).record()
            if test.lifted and args.train_task != args.test_task
            else {}
        ),
    )
