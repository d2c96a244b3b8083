"""Sequential transfer: learn φ over training domains and evaluate it on test domains after each.

:func:`sequential_transfer` composes the two calls of the method — :func:`factoring.learning.
learn_factored_sets` (how training domains are explored) and :func:`factoring.evaluation.evaluate`
(which options are tested) — into the protocol of the dissertation's figures: after every training
domain, the factored options learn in every test domain. The two settings are independent:

- §4.3 (initial): ``explore="factored"``, ``test_options="own"``;
- §4.4 (local view): ``explore="transferred"``, ``test_options="transferred"``;
- portable options (:mod:`factoring.portable`): ``portable`` set, the source options carried to each
  test domain through both domains' :class:`~factoring.portable.PortableFrame` instead of
  ``test_options``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from factoring.diagnostics import diagnose
from factoring.domain import Domain
from factoring.evaluation import TestOptions, evaluate, factored_test_options
from factoring.factorer import OptionFactorer
from factoring.grouping import GroupThreshold
from factoring.learning import (
    Exploration,
    LearnedStep,
    Learner,
    LearnSetting,
    RngFor,
    learn_factored_sets,
    merged_groups,
)
from factoring.methods import BASELINES, NoOptions, Perfect, PhiSets, TestBed, Unfactored, compare, method
from factoring.options import ExecutableOption, FactoringSkip, Option
from factoring.portable import PortableSetting, carried, portable_options
from factoring.smdp import SMDPConfig, smdp_q_learning

__all__ = [
    "BASELINES",
    "TransferSetting",
    "TransferStep",
    "baseline_curves",
    "merged_groups",
    "sequential_transfer",
]


@dataclass(frozen=True)
class TransferSetting:
    """How training domains are explored, which options are tested, and how φ is formed."""

    explore: Exploration = "factored"
    """Options exploring the training domains after the first (:mod:`factoring.learning`)."""
    test_options: TestOptions = "own"
    """Options learning in the test domains (:mod:`factoring.evaluation`)."""
    config: SMDPConfig = field(default_factory=SMDPConfig)
    """SMDP Q-learning hyperparameters, for training and test domains alike (as in §4.3)."""
    factorer: OptionFactorer = field(default_factory=lambda: OptionFactorer(random_state=0))
    """Parameters of the per-variable trees (cloned for every refit)."""
    threshold: GroupThreshold | None = None
    """Algorithm 2 threshold, or None for no grouping."""
    portable: PortableSetting | None = None
    """Test portable options (:mod:`factoring.portable`; every domain a ``PortableDomain``) instead of
    ``test_options``, or None."""

    def learning(self) -> LearnSetting:
        return LearnSetting(self.explore, self.config, self.factorer, self.threshold)


@dataclass(frozen=True, eq=False)
class TransferStep:
    """A :class:`LearnedStep` and what the test domains made of its factored options."""

    learned: LearnedStep
    test_rewards: np.ndarray
    """``(test domains, episodes)`` learning curves with the factored options."""
    test_skipped: list[list[FactoringSkip]]
    """Per test domain, the options that got no executable factored version."""
    test_stuck: list[dict[str, int]]
    """Per test domain, executions ended by a stuck rule, per option."""
    test_diagnostics: list[dict[str, dict[str, int]]]
    """Per test domain, per option: executions by stop reason and initiation counts (:mod:`factoring.diagnostics`)."""

    def __getattr__(self, name: str):  # n_domains, factored_sets, factorer, ... of the learned step
        if name == "learned":
            raise AttributeError(name)
        return getattr(self.learned, name)


def sequential_transfer(
    train_domains: Sequence[Domain],
    test_domains: Sequence[Domain],
    setting: TransferSetting,
    rng_for: RngFor,
    learner: Learner = smdp_q_learning,
    on_step: Callable[[TransferStep], None] | None = None,
) -> list[TransferStep]:
    """Learn φ over ``train_domains``; after each, evaluate the factored options on every test domain."""
    if not train_domains:
        raise ValueError("at least one training domain is needed")
    source_options = list(train_domains[0].options())
    steps: list[TransferStep] = []

    def portable_in(factored_sets: dict[str, frozenset[str]]) -> list[tuple[list, list[FactoringSkip]]]:
        assert setting.portable is not None
        source = train_domains[0]
        gamma = setting.config.gamma
        options, skips = portable_options(source_options, factored_sets, source, setting.portable, gamma)
        frame = source.portable_frame()  # type: ignore[attr-defined]
        frames = [domain.portable_frame() for domain in test_domains]  # type: ignore[attr-defined]
        return [(carried(options, frame, target, setting.portable), skips) for target in frames]

    def test(learned: LearnedStep) -> None:
        if setting.portable is None:
            chosen = [
                factored_test_options(setting.test_options, domain, source_options, learned.factored_sets)
                for domain in test_domains
            ]
        else:
            chosen = portable_in(learned.factored_sets)
        options_for = [options for options, _ in chosen]
        result = evaluate(test_domains, options_for, setting.config, rng_for, learner)
        diagnostics = [
            diagnose(domain, options, counts, setting.config.gamma)
            for domain, options, counts in zip(test_domains, options_for, result.stop_counts)
        ]
        step = TransferStep(
            learned, result.rewards, [skips for _, skips in chosen], result.stuck, diagnostics
        )
        steps.append(step)
        if on_step is not None:
            on_step(step)

    groups = merged_groups([*train_domains, *test_domains])
    learn_factored_sets(train_domains, setting.learning(), rng_for, learner, groups, on_step=test)
    return steps


def baseline_curves(
    source_options: Sequence[Option],
    test_domains: Sequence[Domain],
    config: SMDPConfig,
    rng_for: RngFor,
    learner: Learner = smdp_q_learning,
    methods: Sequence[str] = tuple(m.name for m in BASELINES),
) -> dict[str, np.ndarray]:
    """:func:`compare` of the named baselines on plain test domains: one ``learner`` run per test domain
    ``j`` from ``rng_for(("test", j))``."""

    def learn(j: int, options: Sequence[ExecutableOption], sets: PhiSets | None) -> np.ndarray:
        return learner(test_domains[j], options, rng_for(("test", j)), config).episode_rewards

    chosen = [method(name) for name in methods]
    if any(not isinstance(m, (Perfect, NoOptions, Unfactored)) for m in chosen):
        raise ValueError(f"baseline_curves runs baselines only ({', '.join(m.name for m in BASELINES)})")
    return compare(TestBed(test_domains, source_options, learn), chosen)
