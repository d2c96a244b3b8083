"""The units of `factored-skills kitchen run`: a task's skills learned in training kitchens, tested on held-out ones.

The kitchen experiment of dissertation §4.6 (Fig. 4.12), on the PyBullet kitchen (:mod:`kitchen_sim`),
for any kitchen task (``--task``, :mod:`kitchen_sim.tasks`; the dissertation's is ``PanToStove``).

Layouts per task (:func:`kitchen_pools`)
    Only stored layouts that host the task are drawn (``scenes/data/kitchen/v1/tasks.json``, read by
    :func:`scenes.kitchen_dataset.kitchen_task_split`; the layouts it excludes, and why, are recorded in
    the manifest). Of the task's hosting *training* layouts, the last ``max(1, round(n / 5))`` (about
    20 %) are validation kitchens, never trained on; the rest are the training pool. For ``PanToStove``
    (all 20 host it) that is train/16..19, as before; ``MugToSink`` keeps train/15, ``BreadToToaster``
    train/18, ``AppleInFridge`` train/17 and train/18. A task needs at least two hosting training layouts.

Protocol (per seed)
    The seed draws ``train_layouts`` training kitchens from the task's training pool and ``test_layouts``
    test kitchens from its hosting test layouts, and ``test_starts`` random start poses in each test
    kitchen. The agent starts with the task's skills (``pickupPan`` and ``placePan`` for ``PanToStove``)
    of the first training kitchen (NetworkX shortest paths, :mod:`kitchen_sim.options`). Training
    kitchens are explored one after another (SMDP Q-learning from ``train_starts`` random starts each,
    ``train_episodes`` episodes per start); every option execution ``(s, o, s')`` is logged, the
    per-variable trees are refitted on all logs so far, Algorithm 1 gives φ and Algorithm 2 groups it
    by object (:func:`factoring.learning.learn_factored_sets`). After each
    training kitchen the *first* kitchen's options are factored with φ — initiation and termination sets
    projected onto φ, policies acting on the projected state — and SMDP Q-learning (γ = 0.9, α = 0.1,
    ε = 0.1, ``episodes`` episodes of at most 500 steps) runs from every test start with them. Baselines
    from the same starts, with the same random numbers: the test kitchen's own shortest-path options
    (``perfect``), no options (``none``) and the first kitchen's options unfactored (``unfactored``).
    Curves are averaged over the test kitchens and starts of a seed; metrics are mean and std over seeds.

Stuck options
    A transferred option acts on its projected state in a kitchen it was not learned in. It stops early
    (:mod:`factoring.execution`) when its projected state is one its policy never saw (``unknown_state``)
    or when it revisits a state (``loop``: no progress, typically walking into a counter or turning on
    the spot). ``summary.json`` counts every option execution in the test kitchens by how it ended.

Choices this experiment makes, all flags
    The dissertation leaves each of these open or does not say; the README gives what each measured.

    - ``--bearing true``: the kitchen state has ``<Name>.bearing``, each object's location seen from the
      agent (:mod:`kitchen_sim.domain`); without it a projected policy cannot tell which way to turn.
    - ``--max-depth 1``, ``--single-leaf all``, ``--branch executed``: the trees. Every object's
      ``distance``, ``visible`` and ``bearing`` changes whenever the agent walks, so fully grown trees
      credit the options with such incidental variables, of objects most kitchens lack; the factored
      options then cannot run in the test kitchens. Both options change the pan's ``isPickedUp``,
      ``parentReceptacle`` and ``distance``, so those trees are single "changed" leaves, which
      ``single_leaf="none"`` (the dissertation's reading) drops. With two complementary option columns,
      ``branch="any"`` credits the option that was *not* executed.
    - ``--grouping half`` (Algorithm 2, t = 50 % of an object's variables): the pan's variables that the
      trees find bring in the rest of its group (``visible``, ``bearing``), which the projected policy
      steers by.
    - ``--explore own``: training kitchens after the first are explored with their own options;
      ``transferred`` explores them with the factored options instead (as §4.4 does in the grid), whose
      stuck executions then teach the trees that the options change nothing.
    - ``--policy-inputs phi`` (default): a transferred option's policy reads φ, built from the first
      kitchen's option. ``portable`` (:mod:`factoring.target_view`, issue 13): it also reads the egocentric
      variables (``visible``, ``distance``, ``bearing``) of the objects its effects name — found from the
      logged executions: ``placePan`` ends with ``Pan.parentReceptacle`` = the StoveBurner code, which
      names both burners — and is fitted by majority vote over that option in every training kitchen so
      far. ``I*`` and ``β*`` stay over φ. With ``explore=own`` the agent has those options while it
      explores the training kitchens, so no test kitchen is read.

Outputs in ``--out`` (default ``results/kitchen``)
    ``summary.json`` (metrics per method and number of training kitchens, φ, stuck counts, findings),
    ``curves.npz``, ``factored_sets.json`` (φ per seed and number of kitchens),
    ``learning_curves.png`` (Fig. 4.12), ``learning_curves_all.png``, ``tree_<variable>_after_<n>.png``
    (seed 0) and ``frames/``: ``agent_NNN.png``, ``topdown_NNN.png`` and ``rollout.mp4`` of the learned
    agent (greedy policy after learning, factored options after the last training kitchen) in seed 0's
    first test kitchen. ``manifest.json``, ``units/`` and ``run_info.json`` (timings) are the result store
    (:mod:`factored_skills.experiments.sweep`): ``--resume`` continues an interrupted run from them.
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import ClassVar

import numpy as np
from sklearn.tree import DecisionTreeClassifier

from factored_skills.experiments.args import GroupArgs, KitchenTreeArgs, LearnerArgs, RunArgs, SplitArgs
from factored_skills.experiments.common import phi_per_step, rng_factory
from factored_skills.experiments.layout_files import layout_paths
from factoring.diagnostics import initiation_precision
from factoring.evaluation import BASELINES, PHI_ABLATIONS, ablation_sets, baseline_curves, evaluate, factored_test_options
from factoring.ground_truth import ground_truth
from factoring.execution import StopReason
from factoring.learning import LearnSetting, learn_factored_sets
from factoring.multistart import MultiStartLearner
from factoring.options import ExecutableOption, FactoredOption, FactoringSkip, Option, missing_variables, unfactored
from factoring.target_view import apply_portable, target_groups, with_target_view
from factoring.sweep import Unit
from kitchen_sim.domain import KitchenDomain
from kitchen_sim.tasks import TASKS, get_task
from kitchen_sim.tasks.roles import role_map
from scenes.errors import InvalidLayoutError
from scenes.kitchen_dataset import kitchen_task_splits, load_kitchen_layout

EXPERIMENT_CODE = 46  # dissertation section 4.6: keeps this experiment's random streams apart
DEFAULT_TASK = "PanToStove"
"""The dissertation's task; its ``summary.json`` does not name it, so it stays as it was before ``--task``."""


def tree_variables(task: str, variable_names: Sequence[str]) -> tuple[str, ...]:
    """Variables whose trees are drawn (seed 0, after the first and the last training kitchen).

    The first stage's object — ``isPickedUp``, ``visible``, ``bearing`` — and its target's ``visible``,
    each of the first instance of its type in the kitchen (``Pan``, ``Mug_1``, ``StoveBurner_1``, ``Sink``);
    for ``PanToStove`` ``("Pan.isPickedUp", "Pan.visible", "Pan.bearing", "StoveBurner_1.visible")``.
    """
    stage = get_task(task).stages[0]

    def first(kind: str, attribute: str) -> list[str]:
        found = [v for v in variable_names if v.split(".")[0].split("_")[0] == kind and v.endswith("." + attribute)]
        return found[:1]

    return tuple(
        first(stage.obj, "isPickedUp") + first(stage.obj, "visible") + first(stage.obj, "bearing")
        + first(stage.target, "visible")
    )


STOP_NAMES = tuple(reason.name.lower() for reason in StopReason)
"""Stop reasons as they appear in ``summary.json``."""


@dataclass(frozen=True)
class KitchenSettings(SplitArgs, GroupArgs, KitchenTreeArgs, LearnerArgs, RunArgs):
    """What every kitchen transfer experiment sets: kitchens, starts, learning, trees, grouping, frames.

    :class:`KitchenArgs` adds the task; the cross-task experiment a source and a target task. Each
    subclass names ``train_task`` (whose skills are factored), ``test_task`` (of the test or validation
    kitchens) and ``task_label`` (for titles). The layout counts are bounded here by the stored split;
    :func:`seed_design` checks them against the tasks' pools.
    """

    BOUNDS: ClassVar = {
        "train_layouts": (1, 16),
        "test_layouts": (1, 10),
        "test_starts": (1, 100),
        "train_starts": (1, 100),
        "train_episodes": (1, 100_000),
        "frame_size": (16, 2048),
    }
    CHOICES: ClassVar = {"explore": ("own", "transferred"), "policy_inputs": ("phi", "portable")}
    COUNTS: ClassVar = ("train_layouts", "test_layouts")
    RECORDED_WHEN_SET: ClassVar = ("policy_inputs",)

    seeds: int = 20
    """number of seeds (runs); seed i draws its own training and test kitchens and start poses"""
    train_layouts: int | str = 6
    """training kitchens explored one after another: a count drawn per seed from the task's hosting training
    kitchens not kept for validation, or a kitchen layout JSON file or folder of them (all, in file-name order)"""
    test_layouts: int | str = 3
    """held-out test kitchens evaluated after each training kitchen: a count drawn per seed from the task's
    hosting test kitchens, or a kitchen layout file or folder"""
    test_starts: int = 10
    """random start poses per test kitchen (one learning run each)"""
    train_starts: int = 10
    """random start poses per training kitchen (one exploration run each)"""
    episodes: int = 2000
    """SMDP Q-learning episodes per test run"""
    train_episodes: int = 200
    """SMDP Q-learning episodes per exploration run in a training kitchen"""
    alpha: float = 0.1
    epsilon: float = 0.1
    grouping: str = "half"
    """Algorithm 2 threshold: 'half' (t = 50 % of an object's variables), 'one' (t = 1) or 'none'"""
    explore: str = "own"
    """training kitchens after the first are explored with their 'own' options or the 'transferred' ones"""
    bearing: bool = True
    """give the kitchen state each object's bearing from the agent (<Name>.bearing)"""
    policy_inputs: str = "phi"
    """what a transferred option's policy reads: 'phi' (the projected state, fitted in the first kitchen) or
    'portable' (also the egocentric variables of the objects its effects name, fitted in every training
    kitchen so far)"""
    frame_size: int = 256
    """pixels (square) of the agent-view and top-down frames of the learned agent"""
    out: str = "results/kitchen"

    def check(self) -> None:
        self.config(self.train_episodes)
        if self.policy_inputs == "portable" and self.train_task != self.test_task:  # type: ignore[attr-defined]
            raise ValueError(
                "--policy-inputs portable works within one task: its target view names the training task's "
                "receptacles, which role mapping does not carry"
            )


@dataclass(frozen=True)
class KitchenArgs(KitchenSettings):
    """Kitchen transfer (§4.6, Fig. 4.12): a task's options of one kitchen, factored, on held-out kitchens."""

    CHOICES: ClassVar = {"task": tuple(TASKS)}

    task: str = DEFAULT_TASK
    """the kitchen task: PanToStove, MugToSink, BreadToToaster or AppleInFridge (kitchen_sim.tasks); training,
    validation and test kitchens are drawn from the layouts hosting it (scenes/data/kitchen/v1/tasks.json)"""

    @property
    def train_task(self) -> str:
        return self.task

    @property
    def test_task(self) -> str:
        return self.task

    @property
    def task_label(self) -> str:
        return self.task


PRESETS: dict[str, dict[str, object]] = {
    "quick": {
        "seeds": 10,
        "train_layouts": 4,
        "test_layouts": 2,
        "test_starts": 5,
        "train_starts": 5,
        "episodes": 1000,
        "train_episodes": 150,
    },
    "tasks": {
        "seeds": 6,
        "train_layouts": 2,
        "test_layouts": 1,
        "test_starts": 3,
        "train_starts": 3,
        "episodes": 500,
        "train_episodes": 100,
    },
    "paper": {},
}
"""``tasks`` is small enough to run every task (AppleInFridge has one hosting test layout) and the cross-task
transfer in minutes: the README's tasks table."""


# -- the design of one seed ------------------------------------------------------------------------------


@dataclass(frozen=True)
class SeedDesign:
    """Which kitchens and start poses a seed uses (a function of the seed alone)."""

    seed: int
    train_refs: list[str]
    test_refs: list[str]
    test_starts: list[list[int]]
    """Per test kitchen: positions in its list of start states (:attr:`KitchenTables.start_indices`)."""


def validation_count(hosting: int) -> int:
    """How many of a task's ``hosting`` training layouts are validation kitchens: about 20 %, at least 1."""
    return max(1, round(hosting / 5))


def task_pools(task: str) -> dict[str, list[str]]:
    """The task's ``training``, ``validation`` and ``test`` kitchens (module docstring), as layout refs."""
    split = kitchen_task_splits()[task]
    hosting = [f"train/{i}" for i in split["train"]]
    held = validation_count(len(hosting))
    if len(hosting) <= held:
        raise ValueError(f"kitchen task {task!r} is hosted by {len(hosting)} training layouts; it needs at least 2")
    return {"training": hosting[:-held], "validation": hosting[-held:], "test": [f"test/{i}" for i in split["test"]]}


def kitchen_pools(split: str, task: str = DEFAULT_TASK) -> tuple[list[str], list[str]]:
    """The training kitchens a seed may draw for ``task``, and the kitchens it is evaluated on for ``split``."""
    pools = task_pools(task)
    return pools["training"], pools["validation" if split == "validation" else "test"]


def layout_record(args: KitchenSettings) -> dict[str, object]:
    """The manifest's record of the kitchen split: per task, its pools and the stored layouts it excludes."""
    tasks = dict.fromkeys((args.train_task, args.test_task))
    splits = kitchen_task_splits()
    record: dict[str, object] = {
        "tasks": {
            task: {**task_pools(task), "excluded": splits[task]["excluded"]} for task in tasks
        },
        "training_task": args.train_task,
        "evaluated_task": args.test_task,
        "training": task_pools(args.train_task)["training"],
        "validation": task_pools(args.test_task)["validation"],
        "test": task_pools(args.test_task)["test"],
        "evaluated_on": args.split,
    }
    roles = {"train_layouts": "training", "test_layouts": "test", "validation_layouts": "validation"}
    for name, files in args.layout_files().items():
        record[roles[name]] = files
    return record


def check_kitchen_files(args: KitchenSettings) -> None:
    """Read every kitchen layout file the arguments name (:func:`scenes.kitchen_dataset.load_kitchen_layout`)
    and check by planning (:func:`kitchen_sim.tasks.hosting.hosting_problem`) that it hosts its role's task
    (training files the training task, test and validation files the evaluated task); one ``ValueError``
    line naming the flag and the file otherwise."""
    from kitchen_sim.tasks.hosting import hosting_problem  # PyBullet: only when there are files to check

    for name in args.layout_files():
        flag = "--" + name.replace("_", "-")
        task = args.train_task if name == "train_layouts" else args.test_task
        for path in layout_paths(getattr(args, name), flag):
            try:
                layout = load_kitchen_layout(str(path))
            except InvalidLayoutError as exc:
                raise ValueError(f"{flag} {exc}") from None
            problem = hosting_problem(task, layout)
            if problem is not None:
                raise ValueError(f"{flag} {path}: cannot host the kitchen task {task} ({problem})")


def _refs(args: KitchenSettings, name: str, pool: list[str], rng: np.random.Generator) -> list[str]:
    """A role's kitchens: every file of a path (in file-name order), or a count drawn from ``pool``."""
    value = getattr(args, name)
    if isinstance(value, str):
        return [str(path) for path in layout_paths(value, "--" + name.replace("_", "-"))]
    return [pool[int(i)] for i in rng.choice(len(pool), value, replace=False)]


def seed_design(args: KitchenSettings, seed: int) -> SeedDesign:
    """Draw the seed's kitchens and start poses from ``default_rng([46, seed])``, without PyBullet.

    Training kitchens come from the training task's pool, test kitchens from the test task's hosting
    test (or validation) layouts; too many of either is one ``ValueError`` naming what the task holds.
    A role given a path uses its files as they are and draws nothing (the start poses are still drawn).
    """
    fit = kitchen_pools(args.split, args.train_task)[0]
    held_out = kitchen_pools(args.split, args.test_task)[1]
    evaluated = args.evaluated_field()
    counts = {"train_layouts": len(fit), evaluated: len(held_out)}
    if any(not isinstance(getattr(args, name), str) and getattr(args, name) > most for name, most in counts.items()):
        raise ValueError(
            f"--train-layouts must be in 1..{len(fit)} (training kitchens hosting {args.train_task}) and "
            f"--test-layouts in 1..{len(held_out)} ({args.split} kitchens hosting {args.test_task}) for the "
            f"{args.split} split, got {args.train_layouts} and {args.test_layouts}"
        )
    rng = np.random.default_rng([EXPERIMENT_CODE, seed])
    train = _refs(args, "train_layouts", fit, rng)
    test = _refs(args, evaluated, held_out, rng)
    starts = []
    for ref in test:
        n_starts = 4 * len(load_kitchen_layout(ref).reachable_cells())
        if args.test_starts > n_starts:
            raise ValueError(f"--test-starts {args.test_starts}: {ref} has only {n_starts} start poses")
        starts.append([int(k) for k in rng.choice(n_starts, args.test_starts, replace=False)])
    return SeedDesign(seed, train, test, starts)


def kitchen_domain(ref: str, args: KitchenSettings, task: str | None = None) -> KitchenDomain:
    """The tabulated :class:`kitchen_sim.domain.KitchenDomain` of a stored layout with ``task``
    (default: the test task).

    Tabulating a kitchen steps PyBullet through every reachable state (about half a second), and a
    worker meets the same 30 stored kitchens again and again — each seed's training kitchens, each test
    kitchen with its source kitchen — so each is tabulated once per process. Domains are immutable and
    tabulation is deterministic, so sharing one changes no number.
    """
    return _tabulated(ref, args.bearing, task or args.test_task, content_key(ref))


def content_key(ref: str) -> str:
    """``""`` for a stored kitchen, the SHA-256 of a layout file's bytes otherwise: part of the cache key,
    so a kitchen file edited between two runs in one process is tabulated again."""
    if ref.endswith(".json"):
        return hashlib.sha256(Path(ref).read_bytes()).hexdigest()
    return ""


@lru_cache(maxsize=40)  # the 30 stored kitchens, with room to spare
def _tabulated(ref: str, bearing: bool, task: str, content: str) -> KitchenDomain:
    return KitchenDomain.from_layout(load_kitchen_layout(ref), name=ref, bearing=bearing, task=task)


# -- phase 1: the training kitchens of one seed (sequential) ----------------------------------------------


@dataclass
class KitchenTraining:
    """What the training loop of one seed produced (plain data: cheap to send between processes)."""

    design: SeedDesign
    raw_factored_sets: list[dict[str, list[str]]]
    """Algorithm 1's φ per option after each training kitchen."""
    factored_sets: list[dict[str, list[str]]]
    """φ after grouping (what the transferred options use)."""
    train_rewards: np.ndarray
    """``(kitchens, train_episodes)``: exploration curves, averaged over the starts."""
    train_log_sizes: list[int]
    train_stops: list[dict[str, dict[str, int]]]
    """Per kitchen, per option: how its executions ended."""
    tree_sizes: list[dict[str, int]]
    """Per kitchen: node count of the trees of :func:`tree_variables` (those the logs have)."""
    tables: dict[str, dict[str, float]]
    """Per training kitchen: latent states and tabulation seconds."""
    trees: dict[int, dict[str, tuple[DecisionTreeClassifier, tuple[str, ...]]]] = field(default_factory=dict)
    phi_scores: list[dict[str, dict[str, dict[str, float]]]] = field(default_factory=list)
    """Per training kitchen count, per option: Algorithm 1's φ against the ground truth."""
    phi_scores_grouped: list[dict[str, dict[str, dict[str, float]]]] = field(default_factory=list)
    """The same for φ after grouping."""
    seconds: float = 0.0
    policy_targets: list[dict[str, list[str]]] = field(default_factory=list)
    """With ``--policy-inputs portable``, per training kitchen count, per option: the objects its effects
    name (:func:`factoring.target_view.target_groups`); empty otherwise."""


def _stops(counts: np.ndarray, names: Sequence[str]) -> dict[str, dict[str, int]]:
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
    targets = []
    if args.policy_inputs == "portable":
        logs = [(s.trajectories, d.value_referents()) for s, d in zip(steps, domains)]
        targets = [
            {name: list(target_groups(logs[:n], name, phi)) for name, phi in steps[n - 1].factored_sets.items()}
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
        train_stops=[_stops(counts, names) for names, counts in explorer.stop_counts],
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
    )


# -- phase 2: evaluation in one test kitchen of one seed (parallel over kitchens) --------------------------


@dataclass(frozen=True)
class EvalUnit:
    """One test kitchen of one seed: every method, every number of training kitchens, every start."""

    seed: int
    slot: int
    """Position of the kitchen in the seed's test list; start ``k`` learns with ``("test", slot * S + k)``."""
    test_ref: str
    starts: list[int]
    source_ref: str
    factored_sets: list[dict[str, list[str]]]
    keep_q: bool
    """Keep the Q-values of every start after the last training kitchen (for the video)."""
    train_refs: tuple[str, ...] = ()
    """The seed's training kitchens, in order (their options vote on portable policies)."""
    policy_targets: list[dict[str, list[str]]] = field(default_factory=list)
    """:attr:`KitchenTraining.policy_targets` (portable policies only)."""


def transferred_options(
    args: KitchenSettings, test: KitchenDomain, source: KitchenDomain, sets: Mapping[str, Iterable[str]], n: int, unit: EvalUnit
) -> tuple[list[ExecutableOption], dict[str, str]]:
    """The factored options tested after ``n + 1`` training kitchens, by ``--policy-inputs``, and those left
    out (why).

    ``phi``: :func:`factored_options`. ``portable``: their policies also read the nearest target's egocentric
    view, voted over the training kitchens so far (:func:`factoring.target_view.apply_portable`); the test
    kitchens are then seen through :func:`evaluated_views`.
    """
    if args.policy_inputs == "phi":
        return factored_options(args, test, source.options(), sets)
    peers = [kitchen_domain(ref, args, args.train_task).options() for ref in unit.train_refs[: n + 1]]
    targets, attributes = unit.policy_targets[n], source.egocentric_attributes
    options, skips = apply_portable(source.options(), sets, targets, attributes, peers)
    return options, {skip.option: skip.reason for skip in skips}  # type: ignore[return-value]


def evaluated_views(args: KitchenSettings, views: list[KitchenDomain], unit: EvalUnit, n: int) -> list:
    """The test kitchens as the options tested after ``n + 1`` training kitchens see them.

    ``portable``: with the target view of :func:`factoring.target_view.with_target_view` appended.
    """
    if args.policy_inputs == "phi":
        return views
    return [with_target_view(v, unit.policy_targets[n], v.egocentric_attributes) for v in views]


@dataclass
class EvalResult:
    """Curves of one test kitchen, averaged over its starts, and the transferred options' stop counts."""

    factored: np.ndarray
    """``(training kitchens, episodes)``."""
    baselines: dict[str, np.ndarray]
    stops: list[dict[str, dict[str, int]]]
    """Per number of training kitchens, per option: how its executions ended (summed over starts)."""
    skipped: list[dict[str, str]]
    """Per number of training kitchens: options left out here and why."""
    q_values: list[dict[tuple, np.ndarray]]
    """With ``keep_q``: per start, the Q-values learned with the factored options after the last kitchen."""
    states: int
    seconds: float
    initiation: list[dict[str, dict[str, int]]] = field(default_factory=list)
    """Per number of training kitchens, per option: initiable states and how many it completes from."""


def factored_options(
    args: KitchenSettings, test: KitchenDomain, source: Sequence[Option], sets: Mapping[str, Iterable[str]]
) -> tuple[list[FactoredOption], dict[str, str]]:
    """The source kitchen's options factored with ``sets``, for ``test``, and those left out (why).

    Across tasks (training task ≠ test task) they are then carried to the test task by role
    (:mod:`kitchen_sim.tasks.roles`: ``pickupPan`` → ``pickupMug``, ``Pan.*`` → ``Mug.*``).
    """
    options, skips = factored_test_options("transferred", test, source, sets)
    reasons = {skip.option: skip.reason for skip in skips}
    if args.train_task != args.test_task:
        options, dropped = role_map(args.train_task, args.test_task).carry(options, test.variable_names)
        reasons.update(dropped)
    return options, reasons


def _baselines(
    args: KitchenSettings, source: Sequence[Option], views: Sequence[KitchenDomain], config, rng_for
) -> dict[str, np.ndarray]:
    """perfect (the test kitchen's own options), none and unfactored (the source options carried over)."""
    if args.train_task == args.test_task:
        return baseline_curves(source, views, config, rng_for, methods=BASELINES)
    curves = baseline_curves(source, views, config, rng_for, methods=[m for m in BASELINES if m != "unfactored"])
    carried, _ = role_map(args.train_task, args.test_task).carry([unfactored(o) for o in source], views[0].variable_names)
    curves["unfactored"] = evaluate(views, [carried] * len(views), config, rng_for).rewards
    return {method: curves[method] for method in BASELINES}


def evaluate_unit(payload: tuple[KitchenSettings, dict[Unit, EvalUnit]], key: Unit) -> EvalResult:
    """Run every method in one test kitchen (module docstring); ``key`` picks the kitchen."""
    args, units = payload
    unit = units[key]
    started = time.perf_counter()
    config = args.config()
    test = kitchen_domain(unit.test_ref, args)
    source_domain = kitchen_domain(unit.source_ref, args, args.train_task)
    source = source_domain.options()
    views = [test.with_start(int(test.tables.start_indices[k])) for k in unit.starts]
    seed_rng = rng_factory(EXPERIMENT_CODE, unit.seed)
    offset = unit.slot * len(views)

    def rng_for(key: tuple) -> np.random.Generator:  # common random numbers across methods
        return seed_rng(("test", offset + int(key[1])))

    curves, stops, skipped, q_values, initiation = [], [], [], [], []
    for n, sets in enumerate(unit.factored_sets):
        options, reasons = transferred_options(args, test, source_domain, sets, n, unit)
        keep_q = unit.keep_q and n == len(unit.factored_sets) - 1
        seen = evaluated_views(args, views, unit, n)
        result = evaluate(seen, [options] * len(views), config, rng_for, keep_q=keep_q)
        curves.append(result.rewards.mean(axis=0))
        names = [o.name for o in options]
        stops.append(_stops(np.sum(result.stop_counts, axis=0), names) if names else {})
        seen_test = evaluated_views(args, [test], unit, n)[0]
        for option in options:  # φ is checked against the source kitchen; the test kitchen may lack some
            absent = missing_variables(option, seen_test.variable_names)
            if absent:
                reasons[option.name] = f"test kitchen lacks variables of phi: {list(absent)}"
        skipped.append(reasons)
        initiation.append(initiation_precision(seen_test, options, config.gamma))
        if keep_q:
            q_values = result.q_values
    baselines = _baselines(args, source, views, config, rng_for)
    oracle = ablation_sets("oracle", source_domain, source)  # the source kitchen's ground truth, once
    for method in PHI_ABLATIONS:  # φ itself ablated: that ground truth, or random sets of its size
        sets = ablation_sets(method, source_domain, source, seed_rng(("test", unit.slot, 2)), oracle=oracle)
        options, _ = factored_options(args, test, source, sets)  # projected policies, whatever --policy-inputs
        baselines[method] = evaluate(views, [options] * len(views), config, rng_for).rewards
    return EvalResult(
        factored=np.vstack(curves),
        baselines={name: values.mean(axis=0) for name, values in baselines.items()},
        stops=stops,
        skipped=skipped,
        q_values=q_values,
        states=test.transition_table().n_states,
        seconds=time.perf_counter() - started,
        initiation=initiation,
    )
