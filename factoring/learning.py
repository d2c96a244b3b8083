"""Learning factored state sets from a sequence of training domains (dissertation §3.1–3.3, Fig. 3.1).

:func:`learn_factored_sets` is the method in one call: training domains come one after another; each is
explored with SMDP Q-learning and a set of options, every option execution ``(s, o, s')`` is logged, the
per-variable trees are refitted on all logs so far (§3.2), Algorithm 1 gives φ per option and Algorithm 2
optionally groups it (§3.3). It returns one :class:`LearnedStep` per training domain.

Which options explore a training domain is the :data:`Exploration` setting — independent of which
options are later *tested* (:mod:`factoring.evaluation`):

``own``
    every training domain with its own optimal options, unfactored;
``factored``
    the first with its own options, every later one with φ learned so far applied to *its own* optimal
    options (§3.2: the factored options "are then provided to the agent to use in exploring the second
    domain"); an option φ cannot be applied to (no φ yet, or a variable the domain lacks) is used
    unfactored, since the agent has it for this domain;
``transferred``
    the first domain's options, factored with φ learned so far and acting on the projected state (§4.4:
    options learned once and carried on).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from factoring.domain import Domain
from factoring.factorer import OptionFactorer
from factoring.grouping import GroupThreshold, group_factored_sets
from factoring.options import ExecutableOption, Option, apply_factoring
from factoring.refinement import Refinement
from factoring.smdp import LearningResult, SMDPConfig, smdp_q_learning
from factoring.trajectories import Trajectories

__all__ = [
    "EXPLORATIONS",
    "Exploration",
    "LearnSetting",
    "LearnedStep",
    "Learner",
    "RngFor",
    "learn_factored_sets",
    "merged_groups",
]

Exploration = Literal["own", "factored", "transferred"]
EXPLORATIONS: tuple[str, ...] = ("own", "factored", "transferred")
RngFor = Callable[[tuple], np.random.Generator]
"""``rng_for(key)``: the Generator of one learning run, e.g. ``("train", n)`` or ``("test", j)``."""
Learner = Callable[[Domain, Sequence[ExecutableOption], np.random.Generator, SMDPConfig], LearningResult]


@dataclass(frozen=True)
class LearnSetting:
    """How the training domains are explored and how φ is formed from their logs."""

    explore: Exploration = "factored"
    """Which options explore the training domains after the first (module docstring)."""
    config: SMDPConfig = field(default_factory=SMDPConfig)
    """SMDP Q-learning in the training domains."""
    factorer: OptionFactorer = field(default_factory=lambda: OptionFactorer(random_state=0))
    """Parameters of the per-variable trees (cloned for every refit)."""
    threshold: GroupThreshold | None = None
    """Algorithm 2 threshold, or None for no grouping."""

    def __post_init__(self) -> None:
        if self.explore not in EXPLORATIONS:
            raise ValueError(f"explore must be one of {EXPLORATIONS}, got {self.explore!r}")


@dataclass(frozen=True, eq=False)
class LearnedStep:
    """The state of learning after ``n_domains`` training domains."""

    n_domains: int
    raw_factored_sets: dict[str, frozenset[str]]
    """Algorithm 1's φ per option."""
    factored_sets: dict[str, frozenset[str]]
    """φ after grouping (equal to the raw sets without grouping)."""
    factorer: OptionFactorer
    train_rewards: np.ndarray
    """Learning curve in this training domain."""
    train_log_size: int
    """Option executions logged in this training domain."""
    trajectories: Trajectories | None = None
    """This training domain's log itself (read by :func:`factoring.target_view.target_groups`)."""


def merged_groups(domains: Sequence[Domain]) -> dict[str, str]:
    """Group label of every variable name in any of ``domains`` (groups are matched by name)."""
    groups: dict[str, str] = {}
    for domain in domains:
        for name, group in domain.variable_groups.items():
            if groups.setdefault(name, group) != group:
                raise ValueError(f"variable {name!r} is in group {groups[name]!r} and {group!r}")
    return groups


def _factored_or_own(own: Sequence[Option], factored_sets: Mapping[str, frozenset[str]]) -> list:
    """A domain's options with φ applied where it can be, unfactored otherwise (same order)."""
    chosen: list[ExecutableOption] = []
    for option in own:
        factored, _ = apply_factoring([option], factored_sets, "source")
        chosen.append(factored[0] if factored else option)
    return chosen


def exploring_options(
    explore: Exploration,
    n: int,
    domain: Domain,
    source_options: Sequence[Option],
    factored_sets: Mapping[str, frozenset[str]],
) -> Sequence[ExecutableOption]:
    """The options that explore training domain ``n`` (0-based) under ``explore``."""
    if n == 0 or explore == "own":
        return list(domain.options())
    if explore == "factored":
        return _factored_or_own(domain.options(), factored_sets)
    options, _ = apply_factoring(source_options, factored_sets, "projected")
    return options


def learn_factored_sets(
    train_domains: Sequence[Domain],
    setting: LearnSetting,
    rng_for: RngFor,
    learner: Learner = smdp_q_learning,
    groups: Mapping[str, str] | None = None,
    on_step: Callable[[LearnedStep], None] | None = None,
) -> list[LearnedStep]:
    """Explore ``train_domains`` in order, refining φ after each (module docstring).

    Training domain ``n`` learns with ``rng_for(("train", n))``. ``groups`` labels the variables for
    Algorithm 2 (default: the training domains' own groups). ``on_step`` sees each step as it is made
    (the evaluation protocol of :func:`factoring.transfer.sequential_transfer` hooks in there).
    """
    if not train_domains:
        raise ValueError("at least one training domain is needed")
    source_options = list(train_domains[0].options())
    refinement = Refinement(setting.factorer)
    groups = dict(groups) if groups is not None else merged_groups(train_domains)
    steps: list[LearnedStep] = []
    factored_sets: dict[str, frozenset[str]] = {}
    for n, domain in enumerate(train_domains):
        options = exploring_options(setting.explore, n, domain, source_options, factored_sets)
        trained = learner(domain, options, rng_for(("train", n)), setting.config)
        factorer = refinement.add(trained.trajectories)
        raw = dict(factorer.factored_sets_)
        factored_sets = (
            raw if setting.threshold is None else group_factored_sets(raw, groups, setting.threshold)
        )
        step = LearnedStep(
            n_domains=n + 1,
            raw_factored_sets=raw,
            factored_sets=dict(factored_sets),
            factorer=factorer,
            train_rewards=trained.episode_rewards,
            train_log_size=len(trained.trajectories),
            trajectories=trained.trajectories,
        )
        steps.append(step)
        if on_step is not None:
            on_step(step)
    return steps
