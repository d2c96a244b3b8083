"""The factored options and primitive Q-learning in the held-out layouts, with the steps every episode took.

The factored experiments keep one reward per episode (``curves.npz``); comparing them with PPO at equal
environment steps needs the steps as well. So each seed's factored run is done again here by the
experiment's own code with its own random streams — the same training layouts, the same φ, the same
held-out layout and start, the same SMDP Q-learning draws — and the learning runs in the held-out layout
keep :attr:`factoring.smdp.LearningResult.episode_lengths` beside the rewards:

- kitchen (:func:`kitchen_case`): the seed's training kitchens of ``factored-skills kitchen run``
  (:func:`factored_skills.experiments.kitchen.training.train_seed`); in its held-out kitchen, from its
  start pose, the first training kitchen's options factored with the φ learned after the last training
  kitchen (``factored``) and no options (``none``), keyed ``("test", k)`` as
  :func:`factored_skills.experiments.kitchen.evaluation.evaluate_unit` keys them.
- grid (:func:`grid_case`): the seed of ``factored-skills grid initial``
  (:func:`factored_skills.experiments.grid.transfer.run_grid_transfer`); in each held-out domain the
  domain's own options factored with the last φ (``factored``, §4.3's protocol) and no options
  (``none``). The rerun's reward curve is checked against the one the experiment's loop recorded
  (``matches_experiment``).

Each case also says how PPO meets the same layouts (:class:`Case`): one environment per training
layout, and the held-out layout starting where the tabular learners start. In the kitchen PPO steps
through the same tabulated transitions as the tabular learners, observed as the ``slots`` table
(:class:`~factored_skills.baselines.tabulated_kitchen.TabulatedKitchen`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from factored_skills.baselines.ppo import Run, Scaled
from factored_skills.baselines.tabulated_kitchen import TabulatedKitchen, slot_table

__all__ = ["GRID_VIEW", "Case", "grid_case", "kitchen_case"]

GRID_VIEW = 5
"""Side of the egocentric view PPO reads in the grid, beside the global state."""


@dataclass
class Case:
    """One held-out layout of one seed: the tabular learners' runs there and PPO's environments."""

    seed: int
    train_layouts: list[str]
    test_layout: str
    start: list[int]
    runs: dict[str, Run]
    """``factored`` and ``none``: every episode's return and length."""
    make_train: list[Callable[[], gym.Env]]
    make_test: Callable[[], gym.Env]
    max_steps: int
    """The episode cap of every learner here (the tabular learners' ``config.max_steps``)."""
    matches_experiment: bool | None = None
    """Grid: the rerun's rewards equal the experiment's recorded curve (None: not checked)."""


def _run(result) -> Run:
    return Run([float(r) for r in result.episode_rewards], [int(n) for n in result.episode_lengths])


def kitchen_case(args: Any, seed: int) -> list[Case]:
    """The held-out kitchens of one seed of ``kitchen run`` with ``args`` (a ``KitchenArgs``)."""
    from factored_skills.experiments.kitchen.evaluation import evaluated_views, transferred_options
    from factored_skills.experiments.kitchen.settings import EXPERIMENT_CODE, EvalUnit, kitchen_domain
    from factored_skills.experiments.kitchen.training import train_seed
    from factored_skills.experiments.plumbing import rng_factory
    from factoring.smdp import smdp_q_learning

    training = train_seed(args, seed)
    design = training.design
    config = args.config()
    rng_for = rng_factory(EXPERIMENT_CODE, seed)
    source = kitchen_domain(design.train_refs[0], args, args.train_task)
    cap = config.max_steps

    slots: dict[str, np.ndarray] = {}

    def kitchen(ref: str, domain, start: int | None = None) -> Callable[[], gym.Env]:
        if ref not in slots:
            slots[ref] = slot_table(domain, ref, args.test_task)

        def make() -> gym.Env:
            env = TabulatedKitchen(domain, slots[ref], start)
            return Scaled(gym.wrappers.TimeLimit(env, max_episode_steps=cap))

        return make

    train = [kitchen(ref, kitchen_domain(ref, args, args.train_task)) for ref in design.train_refs]
    cases = []
    last = len(training.factored_sets) - 1
    for j, ref in enumerate(design.test_refs):
        test = kitchen_domain(ref, args)
        unit = EvalUnit.of(training, j, ref, design.test_starts[j])
        # the factored options of `kitchen run` after the last training kitchen, with its policy inputs
        options = transferred_options(args, test, source, training.factored_sets[-1], last, unit)[0]
        for k, position in enumerate(design.test_starts[j]):
            view = test.with_start(int(test.tables.start_indices[position]))
            seen = evaluated_views(args, [view], unit, last, source)[0]
            key = ("test", j * len(design.test_starts[j]) + k)
            start = tuple(int(v) for v in view.states[view.start][:3])
            runs = {
                "factored": _run(smdp_q_learning(seen, options, rng_for(key), config)),
                "none": _run(smdp_q_learning(view, [], rng_for(key), config)),
            }
            cases.append(
                Case(
                    seed,
                    list(design.train_refs),
                    ref,
                    list(start),
                    runs,
                    train,
                    kitchen(ref, test, view.start),
                    cap,
                )
            )
    return cases


def grid_case(args: Any, seed: int) -> list[Case]:
    """The held-out domains of one seed of ``grid initial`` with ``args`` (an ``InitialArgs``)."""
    from factored_skills.experiments.grid.initial import EXPERIMENT_CODE, settings
    from factored_skills.experiments.grid.layouts import seed_domains, seed_layouts
    from factored_skills.experiments.grid.transfer import run_grid_transfer
    from factored_skills.experiments.plumbing import rng_factory
    from factoring.evaluation import factored_test_options
    from factoring.smdp import smdp_q_learning
    from minigrid_like.key_door_env import KeyDoorEnv

    setting = settings(args)["factored"]
    recorded = run_grid_transfer(args, seed, setting, EXPERIMENT_CODE)
    train_ids, test_ids, train_layouts, test_layouts = seed_layouts(args, seed)
    _, _, _, test = seed_domains(args, seed, setting.view_size, setting.door_initiation)
    sets = {name: frozenset(names) for name, names in recorded.factored_sets[-1].items()}
    config = args.config()
    rng_for = rng_factory(EXPERIMENT_CODE, seed)

    def grid(layout) -> Callable[[], gym.Env]:
        return lambda: Scaled(KeyDoorEnv(layout, view_size=GRID_VIEW, max_steps=config.max_steps))

    train = [grid(layout) for layout in train_layouts]
    cases, rewards = [], []
    for j, domain in enumerate(test):
        options = factored_test_options(setting.test_options, domain, list(test[0].options()), sets)[0]
        factored = smdp_q_learning(domain, options, rng_for(("test", j)), config)
        rewards.append(factored.episode_rewards)
        runs = {
            "factored": _run(factored),
            "none": _run(smdp_q_learning(domain, [], rng_for(("test", j)), config)),
        }
        start = [*test_layouts[j].agent_start, test_layouts[j].agent_direction]
        cases.append(
            Case(
                seed,
                [str(t) for t in train_ids],
                str(test_ids[j]),
                list(start),
                runs,
                train,
                grid(test_layouts[j]),
                config.max_steps,
            )
        )
    matches = bool(np.allclose(np.mean(rewards, axis=0), recorded.factored[-1]))
    for case in cases:
        case.matches_experiment = matches
    return cases
