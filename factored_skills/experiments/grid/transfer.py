"""One seed of a grid transfer experiment: sample domains, run the transfer loop and the baselines.

The three grid experiments (initial, grouping, gridsize) differ only in the observation (global state or
a ``k x k`` local view), how training domains are explored and which options are tested (see
:mod:`factoring.transfer`) and the grouping threshold. :func:`run_grid_transfer` does the common work for
one seed and returns plain arrays and dicts (cheap to send back from a worker process):

- the seed draws its training domains (without replacement) from the suite's 50 training layouts and its
  test domains from the 20 test layouts, with ``numpy.random.default_rng([suite_seed, seed])`` — the same
  domains for a seed in every experiment, so experiments are comparable seed by seed;
- after every training domain, the factored options' learning curves are averaged over the test domains
  (dissertation §4.3: "evaluate the learned factored state set on all five test domains and obtain an
  average"), as are the baselines' curves.

The experiments cut a seed into units of work (:mod:`factoring.sweep`): the transfer loop of each
setting is one unit, each baseline another (:func:`run_grid_baseline`). Every learning run in test domain
``j`` draws from ``rng_for(("test", j))`` whichever unit it is in, so cutting changes no number. An
experiment states its settings as a table of :class:`GridSetting` entries; :class:`GridUnits` turns the
table into the units, runs each one and gathers the runs for the report, and :func:`grid_experiment`
makes the :class:`~factored_skills.experiments.spec.Experiment` — so the three experiments differ only in
their settings, findings and figures.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import cache
from typing import Any

import numpy as np
from sklearn.tree import DecisionTreeClassifier

from factored_skills.experiments.grid.arguments import GRID_PRESETS
from factored_skills.experiments.grid.layouts import (
    LayoutId,
    check_domain_counts,
    layout_record,
    seed_domains,
)
from factored_skills.experiments.plumbing import phi_per_step, rng_factory
from factored_skills.experiments.spec import Experiment
from factoring import methods as registry
from factoring.agent_space import hand_frame_sets, portable_policy_sets
from factoring.controls import learned_effects
from factoring.diagnostics import merge_profiles
from factoring.evaluation import TestOptions, factored_test_options
from factoring.ground_truth import ground_truth
from factoring.grouping import GroupThreshold
from factoring.learning import Exploration
from factoring.methods import TestBed, compare, oracle_of
from factoring.portable import PortableSetting, carried, portable_options
from factoring.smdp import smdp_q_learning
from factoring.sweep import Unit
from factoring.transfer import TransferSetting, sequential_transfer
from minigrid_like.domain import GridDomain

__all__ = [
    "GRID_PRESETS",
    "method_names",
    "GridRun",
    "GridSetting",
    "GridUnits",
    "figure_variable",
    "grid_experiment",
    "run_grid_baseline",
    "run_grid_transfer",
    "stacked",
]


@dataclass
class GridRun:
    """What one seed of one setting produced (arrays averaged over the seed's test domains)."""

    seed: int
    factored: np.ndarray
    """``(training domains, episodes)``: factored options after 1, 2, ... training domains."""
    baselines: dict[str, np.ndarray]
    """Baseline name -> ``(episodes,)``."""
    factored_sets: list[dict[str, list[str]]]
    """φ per option after each training domain (after grouping)."""
    raw_factored_sets: list[dict[str, list[str]]]
    """Algorithm 1's φ per option after each training domain (before grouping)."""
    train_colours: list[tuple[str, str]]
    test_colours: list[tuple[str, str]]
    train_layouts: list[LayoutId]
    """Index in the suite's training layouts, or the file read (``--train-domains PATH``)."""
    test_layouts: list[LayoutId]
    train_log_sizes: list[int]
    skipped: list[dict[str, int]]
    """Per training-domain count: how often each reason left a test option out."""
    stuck: list[int]
    """Per training-domain count: option executions ended by a stuck rule, summed over test domains."""
    trees: dict[int, tuple[DecisionTreeClassifier, tuple[str, ...]]] = field(default_factory=dict)
    """Tree of :func:`figure_variable` after the given numbers of training domains (for pictures)."""
    phi_scores: list[dict[str, Any]] = field(default_factory=list)
    """Per training-domain count, per option: Algorithm 1's φ scored against the ground truth."""
    phi_scores_grouped: list[dict[str, Any]] = field(default_factory=list)
    """The same for φ after grouping (what the factored options use)."""
    diagnostics: list[dict[str, dict[str, float]]] = field(default_factory=list)
    """Per training-domain count, per test option: :func:`factoring.diagnostics.merge_profiles` over test domains."""
    history: dict[str, np.ndarray] = field(default_factory=dict)
    """Controls matched to the learned φ (:func:`factoring.methods.matched`): name ->
    ``(training domains, episodes)``; with portable options each φ is carried as the learned φ is."""


def figure_variable(train_colours: list[tuple[str, str]]) -> str:
    """The variable whose trees are drawn (Fig. 4.4 shows hasBlueKey): the first domain's key-B flag."""
    return f"has{train_colours[0][1].capitalize()}Key"


@dataclass(frozen=True)
class GridSetting:
    """How one grid experiment runs a setting: what distinguishes initial, grouping and gridsize.

    An experiment names its settings in a table of these (:class:`GridUnits`); every unit, transfer loop
    or baseline, runs from one, so the three experiments share one way of running a unit.
    """

    view_size: int | None
    """side of the egocentric view appended to the state, or None for the global state alone"""
    explore: Exploration
    """how training domains after the first are explored (:mod:`factoring.transfer`)"""
    test_options: TestOptions
    """which options are factored and tested in the test domains (also the φ ablations')"""
    threshold: GroupThreshold | None
    """Algorithm 2's grouping threshold, or None for Algorithm 1's φ as it is"""
    trees: bool = True
    """keep seed 0's trees of :func:`figure_variable` after the first and the last training domain"""
    door_initiation: str = "key_held"
    """when the domains' door options are initiable (:mod:`minigrid_like.options`)"""
    portable: PortableSetting | None = None
    """test portable options (:mod:`factoring.portable`) instead of ``test_options``, or None"""


def run_grid_transfer(args: Any, seed: int, setting: GridSetting, experiment_code: int) -> GridRun:
    """One seed's transfer loop (module docstring); its baselines are units of their own.

    ``args`` holds the :class:`~factored_skills.experiments.args.GridSuiteArgs`,
    :class:`~factored_skills.experiments.args.LearnerArgs` and
    :class:`~factored_skills.experiments.args.GridTreeArgs` blocks, as every grid experiment's do.
    """
    tree_after = (1, args.n_train) if seed == 0 and setting.trees else ()
    train_idx, test_idx, train, test = seed_domains(args, seed, setting.view_size, setting.door_initiation)
    rng_for = rng_factory(experiment_code, seed)
    transfer = TransferSetting(
        setting.explore,
        setting.test_options,
        args.config(),
        args.factorer(seed),
        setting.threshold,
        setting.portable,
    )
    steps = sequential_transfer(train, test, transfer, rng_for)
    variable = figure_variable([d.colours for d in train])
    trees = {}
    for n in tree_after:
        if 1 <= n <= len(steps) and variable in steps[n - 1].factorer.trees_:
            trees[n] = (steps[n - 1].factorer.trees_[variable], steps[n - 1].factorer.feature_names_)
    history: dict[str, list[np.ndarray]] = {m.name: [] for m in registry.matched()}
    for step in steps:  # portable options too: their beds carry every φ as the learned φ is carried
        bed = grid_bed(
            args,
            train,
            test,
            setting.test_options,
            rng_for,
            learned=step.factored_sets,
            portable=setting.portable,
        )
        bed.learned_effects = learned_effects(step.factorer)
        for name, per_domain in compare(bed, registry.matched()).items():
            history[name].append(per_domain.mean(axis=0))
    return GridRun(
        seed=seed,
        history={name: np.vstack(rows) for name, rows in history.items() if rows},
        factored=np.vstack([s.test_rewards.mean(axis=0) for s in steps]),
        baselines={},
        train_colours=[d.colours for d in train],
        test_colours=[d.colours for d in test],
        train_layouts=train_idx,
        test_layouts=test_idx,
        train_log_sizes=[s.train_log_size for s in steps],
        skipped=[
            dict(Counter(skip.reason.split(":")[0] for skips in s.test_skipped for skip in skips))
            for s in steps
        ],
        stuck=[int(sum(sum(d.values()) for d in s.test_stuck)) for s in steps],
        trees=trees,
        diagnostics=[merge_profiles(s.test_diagnostics) for s in steps],
        **phi_per_step(steps, first_truths(train)),
    )


def run_grid_baseline(
    args: Any,
    seed: int,
    method: str,
    view_size: int | None,
    experiment_code: int,
    test_options: TestOptions = "own",
    door_initiation: str = "key_held",
    portable: PortableSetting | None = None,
) -> np.ndarray:
    """One method's learning curve (:mod:`factoring.methods`) for one seed, averaged over its test domains.

    ``args`` holds the grid suite and learner blocks (:func:`run_grid_transfer`); φ controls are tested
    like the learned φ, with ``test_options`` (or as ``portable`` options).
    """
    _, _, train, test = seed_domains(args, seed, view_size, door_initiation)
    bed = grid_bed(args, train, test, test_options, rng_factory(experiment_code, seed), portable=portable)
    return compare(bed, [registry.method(method)])[method].mean(axis=0)


def grid_bed(
    args: Any,
    train: Sequence[GridDomain],
    test: Sequence[GridDomain],
    test_options: TestOptions,
    rng_for,
    learned: Mapping[str, frozenset[str]] | None = None,
    portable: PortableSetting | None = None,
) -> TestBed:
    """The grid's test domains as the methods see them: SMDP Q-learning in test domain ``j`` from
    ``rng_for(("test", j))``; φ applied to ``test_options``; the truth of transferred options is the first
    training domain's (one truth), of own options each test domain's; random φ drawn from the truth
    domain's variables with ``rng_for(("test", j, stream))``.

    With ``portable`` options every φ is carried as the learned φ is (:func:`factoring.portable.
    portable_options`, then :func:`~factoring.portable.carried` to test domain ``j``), the oracle is the
    policy truth over the portable inputs in the first training domain and every test domain together
    (:func:`factoring.agent_space.portable_policy_sets`), and the hand-frame control applies (φ = the
    frame's portable variables, :func:`factoring.agent_space.hand_frame_sets`)."""
    source = list(train[0].options())
    config = args.config()

    def learn(j: int, options, sets) -> np.ndarray:
        return smdp_q_learning(test[j], options, rng_for(("test", j)), config).episode_rewards

    def truth(j: int):
        return (train[0], source) if test_options == "transferred" else (test[j], test[j].optimal_options())

    bed = TestBed(
        test,
        source,
        learn,
        factor=lambda j, sets: factored_test_options(test_options, test[j], source, sets)[0],
        oracle=oracle_of(truth),
        pool=lambda j: truth(j)[0].variable_names,
        draw=lambda j, stream: rng_for(("test", j, stream)),
        learned=learned,
    )
    if portable is None:
        return bed
    frame, made = train[0].portable_frame(), {}
    oracle = cache(lambda: portable_policy_sets(train[0], source, test, portable.mapping == "role"))

    def factor(j: int, sets) -> list:
        key = frozenset((o, frozenset(v)) for o, v in sets.items())
        if key not in made:  # built once, carried to each test domain
            made[key] = portable_options(source, sets, train[0], portable, config.gamma)[0]
        return list(carried(made[key], frame, test[j].portable_frame(), portable))

    bed.factor, bed.oracle = factor, lambda j: oracle()
    bed.hand_frame = lambda j: hand_frame_sets(source, frame)
    return bed


def first_truths(train: Sequence[GridDomain]) -> dict[str, Any]:
    """Each option's ground truth (:mod:`factoring.ground_truth`) in the first training domain it is in:
    what φ is scored against."""
    truths: dict[str, Any] = {}
    for domain in train:
        for name, truth in ground_truth(domain).items():
            truths.setdefault(name, truth)
    return truths


def method_names(setting: GridSetting | None = None) -> list[str]:
    """The methods a grid experiment runs once per seed beside its settings' transfer loops
    (:func:`factoring.methods.once`; the controls matched to φ run inside the transfer loop's unit) that
    apply to ``setting``'s test bed: the hand-frame control where options are portable (None: no frame)."""
    fields = ("hand_frame",) if setting is not None and setting.portable is not None else ()
    return [m.name for m in registry.applicable(registry.once(), fields)]


@dataclass(frozen=True)
class GridUnits:
    """A grid experiment's units and how each one runs, from its table of settings.

    ``settings(args)`` maps each setting's name to its :class:`GridSetting`. Per seed there is one
    transfer unit per setting and one baseline unit per :func:`method_names` entry, learned in the first
    setting's view; with ``baselines_per_setting`` (the baselines see the view, and settings differ in
    it) one per method and setting instead, named ``<method>_<setting>``. An instance is the
    experiment's ``run_unit``; being a frozen dataclass of module-level functions, it pickles to workers.
    """

    experiment_code: int
    """the dissertation section, which keeps each experiment's random streams apart"""
    settings: Callable[[Any], Mapping[str, GridSetting]]
    baselines_per_setting: bool = False

    def baseline_names(self, args: Any) -> list[str]:
        """The ``method`` of every baseline unit of a seed."""
        settings = self.settings(args)
        if not self.baselines_per_setting:
            return method_names(next(iter(settings.values())))
        return [f"{method}_{name}" for name, s in settings.items() for method in method_names(s)]

    def units(self, args: Any) -> list[Unit]:
        """Each setting's transfer loop per seed, then each baseline per seed: transfer units come first,
        as they are the longest and the executors start units in list order."""
        seeds = range(args.seeds)
        return [Unit("transfer", seed, name) for seed in seeds for name in self.settings(args)] + [
            Unit("baseline", seed, method) for seed in seeds for method in self.baseline_names(args)
        ]

    def __call__(self, args: Any, unit: Unit) -> GridRun | np.ndarray:
        """One unit: a seed's transfer loop in its setting (a :class:`GridRun`), or one baseline's curve."""
        settings = self.settings(args)
        if unit.stage == "transfer":
            return run_grid_transfer(args, unit.seed, settings[unit.method], self.experiment_code)
        method, name = unit.method, next(iter(settings))
        if self.baselines_per_setting:
            method, name = unit.method.rsplit("_", 1)  # method names may hold "_", setting names do not
        setting = settings[name]
        return run_grid_baseline(
            args,
            unit.seed,
            method,
            setting.view_size,
            self.experiment_code,
            setting.test_options,
            setting.door_initiation,
            setting.portable,
        )

    def runs(self, args: Any, results: Mapping[Unit, object]) -> dict[str, list[GridRun]]:
        """Per setting, every seed's transfer run with the curves of its baseline units attached."""
        runs: dict[str, list[GridRun]] = {}
        settings = self.settings(args)
        first = next(iter(settings.values()))
        for name, setting in settings.items():
            suffix = f"_{name}" if self.baselines_per_setting else ""
            names = method_names(setting if self.baselines_per_setting else first)
            runs[name] = []
            for seed in range(args.seeds):
                run: GridRun = results[Unit("transfer", seed, name)]  # type: ignore[assignment]
                curves = {m: results[Unit("baseline", seed, m + suffix)] for m in names}
                runs[name].append(replace(run, baselines=curves))  # type: ignore[arg-type]
        return runs

    def check(self, args: Any) -> None:
        """Fail before any work if the domain counts do not fit the suite (in the first setting's view)."""
        check_domain_counts(args, next(iter(self.settings(args).values())).view_size)


def grid_experiment(
    name: str,
    args: type,
    units: GridUnits,
    report: Callable[..., Any],
    primary: Sequence[Any] = (),
    chosen: Mapping[str, Any] | None = None,
) -> Experiment:
    """A grid experiment of one stage: ``units``' transfer loops and baselines, :data:`GRID_PRESETS`,
    checked domain counts, the suite's split recorded in the manifest, its declared ``primary`` findings
    (:class:`~factored_skills.experiments.primary.Primary`) and the settings ``chosen`` on validation
    layouts that its defaults do not carry (:attr:`~factored_skills.experiments.spec.Experiment.chosen`)."""
    return Experiment.of_units(
        name, args, GRID_PRESETS, units.units, units, report, units.check, layout_record, primary, chosen
    )


def stacked(runs: Sequence[GridRun]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The factored curves ``(seeds, training tasks, episodes)`` and each compared method's: ``(seeds,
    episodes)`` for those evaluated once per seed, ``(seeds, training tasks, episodes)`` for the controls
    matched to the learned φ."""
    factored = np.stack([run.factored for run in runs])
    methods = {name: np.stack([run.baselines[name] for run in runs]) for name in runs[0].baselines}
    for name in runs[0].history:
        methods[name] = np.stack([run.history[name] for run in runs])
    return factored, methods
