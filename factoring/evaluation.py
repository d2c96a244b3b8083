"""Evaluating options on test domains: which options are tested, and one evaluation loop.

Which options a test domain learns with is the :data:`TestOptions` setting — independent of how the
training domains were explored (:mod:`factoring.learning`):

``own``
    φ applied to the *test domain's* optimal options: their initiation and termination sets projected,
    their own policies (§4.3: this tests the factored state sets rather than the policies);
``transferred``
    φ applied to the first training domain's options, whose policies then act on the projected state —
    options carried to a domain they were not learned in (§4.4, §4.6).

The methods compared with the learned φ (baselines and controls of φ) are in :mod:`factoring.methods`.

Every learning run in test domain ``j`` draws from ``rng_for(("test", j))`` whichever method it
evaluates (common random numbers, so method differences are not sampling noise).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from factoring.domain import Domain
from factoring.learning import Learner, RngFor
from factoring.options import ExecutableOption, FactoringSkip, Option, apply_factoring
from factoring.smdp import SMDPConfig, smdp_q_learning

__all__ = ["TEST_OPTIONS", "Evaluation", "TestOptions", "evaluate", "factored_test_options"]

TestOptions = Literal["own", "transferred"]
TEST_OPTIONS: tuple[str, ...] = ("own", "transferred")


def factored_test_options(
    test_options: TestOptions,
    test: Domain,
    source_options: Sequence[Option],
    factored_sets: Mapping[str, frozenset[str]],
) -> tuple[list[ExecutableOption], list[FactoringSkip]]:
    """The factored options tested in ``test`` (module docstring), and the options left out and why."""
    if test_options == "own":
        return apply_factoring(test.optimal_options(), factored_sets, "source")
    if test_options == "transferred":
        return apply_factoring(source_options, factored_sets, "projected")
    raise ValueError(f"test options must be one of {TEST_OPTIONS}, got {test_options!r}")


@dataclass(frozen=True, eq=False)
class Evaluation:
    """Learning curves of one set of options in every test domain."""

    rewards: np.ndarray
    """``(test domains, episodes)``."""
    stop_counts: list[np.ndarray]
    """Per test domain: ``(options, stop reasons)`` counts of how executions ended."""
    stuck: list[dict[str, int]]
    """Per test domain, executions ended by a stuck rule, per option."""
    q_values: list[dict[tuple, np.ndarray]]
    """Per test domain: the final Q-values (only with ``keep_q``; else empty)."""


def evaluate(
    test_domains: Sequence[Domain],
    options_for: Sequence[Sequence[ExecutableOption]],
    config: SMDPConfig,
    rng_for: RngFor,
    learner: Learner = smdp_q_learning,
    keep_q: bool = False,
) -> Evaluation:
    """SMDP Q-learning in every test domain ``j`` with ``options_for[j]``, from ``rng_for(("test", j))``."""
    curves, stops, stuck, q_values = [], [], [], []
    for j, (test, options) in enumerate(zip(test_domains, options_for, strict=True)):
        result = learner(test, options, rng_for(("test", j)), config)
        curves.append(result.episode_rewards)
        stops.append(result.stop_counts)
        stuck.append(result.stuck_counts())
        if keep_q:
            q_values.append(result.q_values)
    rewards = np.vstack(curves) if curves else np.zeros((0, config.n_episodes))
    return Evaluation(rewards, stops, stuck, q_values)
