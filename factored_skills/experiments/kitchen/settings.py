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
    (``perfect``), no options (``none``) and the first kitchen's options unfactored (``unfactored``), read
    over the variables the test kitchen shares with the first one (:class:`factoring.methods.Unfactored`).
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
    - ``--policy-inputs portable`` (default, chosen on the validation kitchens): a transferred option's
      policy also reads the egocentric variables (``visible``, ``distance``, ``bearing``) of the objects
      its effects name (:mod:`factoring.target_view`) — found from the logged executions: ``placePan``
      ends with ``Pan.on.StoveBurner`` = 1, which names the burner class — and is fitted by majority vote
      over that option in every training kitchen so far. ``I*`` and ``β*`` stay over φ. ``phi``: the
      policy reads φ, built from the first kitchen's option. With ``explore=own`` the agent has those
      options while it explores the training kitchens, so no test kitchen is read.
    - ``--variables lifted`` (default): the kitchen state names objects by class (:mod:`factoring.lifted`:
      ``Mug.distance`` of the nearest mug, ``Mug.isPickedUp`` when some mug is held, ``Mug.on.Sink``), so
      φ is the same whatever the number of mugs, and across tasks skills are carried by the binding learned
      from their executions (:mod:`factoring.binding`). ``instance``: one variable per object (``Mug_2``),
      the dissertation's reading, carried across tasks by the hand-written role table.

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
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from sklearn.tree import DecisionTreeClassifier

from factored_skills.experiments.kitchen.arguments import (  # the arguments, importable from here as before
    DEFAULT_TASK as DEFAULT_TASK,
)
from factored_skills.experiments.kitchen.arguments import PRESETS as PRESETS
from factored_skills.experiments.kitchen.arguments import KitchenArgs as KitchenArgs
from factored_skills.experiments.kitchen.arguments import KitchenSettings
from factoring.execution import StopReason
from kitchen_sim.tasks import get_task
from scenes.kitchen_dataset import load_kitchen_layout

if TYPE_CHECKING:  # tabulating imports PyBullet; reading results (`factored-skills report`) must not
    from kitchen_sim.domain import KitchenDomain

EXPERIMENT_CODE = 46  # dissertation section 4.6: keeps this experiment's random streams apart


def tree_variables(task: str, variable_names: Sequence[str]) -> tuple[str, ...]:
    """Variables whose trees are drawn (seed 0, after the first and the last training kitchen).

    The first stage's object — ``isPickedUp``, ``visible``, ``bearing`` — and its target's ``visible``,
    each of the first instance of its type in the kitchen (``Pan``, ``Mug_1``, ``StoveBurner_1``, ``Sink``);
    for ``PanToStove`` ``("Pan.isPickedUp", "Pan.visible", "Pan.bearing", "StoveBurner_1.visible")``.
    """
    stage = get_task(task).stages[0]

    def first(kind: str, attribute: str) -> list[str]:
        found = [
            v for v in variable_names if v.split(".")[0].split("_")[0] == kind and v.endswith("." + attribute)
        ]
        return found[:1]

    return tuple(
        first(stage.obj, "isPickedUp")
        + first(stage.obj, "visible")
        + first(stage.obj, "bearing")
        + first(stage.target, "visible")
    )


STOP_NAMES = tuple(reason.name.lower() for reason in StopReason)
"""Stop reasons as they appear in ``summary.json``."""


# -- the design of one seed ------------------------------------------------------------------------------


@dataclass(frozen=True)
class SeedDesign:
    """Which kitchens and start poses a seed uses (a function of the seed alone)."""

    seed: int
    train_refs: list[str]
    test_refs: list[str]
    test_starts: list[list[int]]
    """Per test kitchen: positions in its list of start states (:attr:`KitchenTables.start_indices`)."""


def kitchen_domain(ref: str, args: KitchenSettings, task: str | None = None) -> KitchenDomain:
    """The tabulated :class:`kitchen_sim.domain.KitchenDomain` of a stored layout with ``task``
    (default: the test task).

    Tabulating a kitchen steps PyBullet through every reachable state (about half a second), and a
    worker meets the same 30 stored kitchens again and again — each seed's training kitchens, each test
    kitchen with its source kitchen — so each is tabulated once per process. Domains are immutable and
    tabulation is deterministic, so sharing one changes no number.
    """
    return _tabulated(ref, args.bearing, task or args.test_task, content_key(ref), args.variables)


def content_key(ref: str) -> str:
    """``""`` for a stored kitchen, the SHA-256 of a layout file's bytes otherwise: part of the cache key,
    so a kitchen file edited between two runs in one process is tabulated again."""
    if ref.endswith(".json"):
        return hashlib.sha256(Path(ref).read_bytes()).hexdigest()
    return ""


@lru_cache(maxsize=40)  # the 30 stored kitchens, with room to spare
def _tabulated(ref: str, bearing: bool, task: str, content: str, variables: str = "lifted") -> KitchenDomain:
    from kitchen_sim.domain import KitchenDomain

    return KitchenDomain.from_layout(
        load_kitchen_layout(ref), name=ref, bearing=bearing, task=task, variables=variables
    )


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
    learned_effects: list[dict[str, list[str]]] = field(default_factory=list)
    """Per training kitchen count, per option: what the φ learner says it changes
    (:func:`factoring.controls.learned_effects`, read by the effects-only control)."""
    policy_truth: dict[str, list[str]] = field(default_factory=dict)
    """Per option, the truth of φ read by its transferred policy in the source kitchen and the seed's test
    kitchens (:mod:`factoring.policy_truth`): what φ is scored against and the oracle uses."""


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
    learned_effects: list[dict[str, list[str]]] = field(default_factory=list)
    """:attr:`KitchenTraining.learned_effects`."""
    oracle_sets: dict[str, list[str]] = field(default_factory=dict)
    """:attr:`KitchenTraining.policy_truth`: the oracle's φ (empty: the source kitchen's I/β truth)."""

    @classmethod
    def of(cls, training: KitchenTraining, slot: int, test_ref: str, starts: list[int], keep_q: bool = False):
        """The unit of test kitchen ``test_ref`` (``slot`` in its seed's list) after ``training``."""
        design = training.design
        return cls(
            seed=design.seed,
            slot=slot,
            test_ref=test_ref,
            starts=list(starts),
            source_ref=design.train_refs[0],
            factored_sets=training.factored_sets,
            keep_q=keep_q,
            train_refs=tuple(design.train_refs),
            policy_targets=training.policy_targets,
            learned_effects=training.learned_effects,
            oracle_sets=training.policy_truth,
        )


@dataclass
class EvalResult:
    """Curves of one test kitchen, averaged over its starts, and the transferred options' stop counts."""

    factored: np.ndarray
    """``(training kitchens, episodes)``."""
    baselines: dict[str, np.ndarray]
    """Per compared method, ``(episodes,)``; the controls matched to φ ``(training kitchens, episodes)``."""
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
    binding: dict[str, object] = field(default_factory=dict)
    """Across tasks with lifted variables: the learned binding (:meth:`factoring.binding.ClassBinding.record`)."""
