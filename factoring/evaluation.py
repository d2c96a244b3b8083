"""Evaluating options on test domains: which options are tested, the baselines, one evaluation loop.

Which options a test domain learns with is the :data:`TestOptions` setting — independent of how the
training domains were explored (:mod:`factoring.learning`):

``own``
    φ applied to the *test domain's* optimal options: their initiation and termination sets projected,
    their own policies (§4.3: this tests the factored state sets rather than the policies);
``transferred``
    φ applied to the first training domain's options, whose policies then act on the projected state —
    options carried to a domain they were not learned in (§4.4, §4.6).

Baselines (§4.2), learned in the same test domains with the same random numbers:

- ``perfect``: the test domain's own optimal options (upper bound);
- ``none``: primitive actions only (Q-learning; lower bound);
- ``unfactored``: the first training domain's options as they are — executable only where the full named
  state matches.

Two ablations of φ itself (:data:`PHI_ABLATIONS`), tested the same way as the learned φ:

- ``oracle``: φ = each option's ground truth, effects ∪ preconditions (:mod:`factoring.ground_truth`),
  derived from the rules of the domain the options come from (the test domain for ``own`` test options,
  the first training domain for ``transferred`` ones) — the best a factoring could do;
- ``random``: per option a set of the oracle's size, of variables drawn uniformly from that domain's
  variables — what the right *number* of variables is worth without the right ones.

Every learning run in test domain ``j`` draws from ``rng_for(("test", j))`` whichever method it
evaluates (common random numbers, so method differences are not sampling noise).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from factoring.domain import Domain
from factoring.execution import compiled_options
from factoring.ground_truth import ground_truth
from factoring.learning import Learner, RngFor
from factoring.options import ExecutableOption, FactoringSkip, Option, apply_factoring, unfactored
from factoring.phi_scores import oracle_sets, random_sets
from factoring.smdp import SMDPConfig, smdp_q_learning

__all__ = [
    "BASELINES",
    "PHI_ABLATIONS",
    "TEST_OPTIONS",
    "Evaluation",
    "ablation_sets",
    "TestOptions",
    "baseline_curves",
    "baseline_options",
    "evaluate",
    "factored_test_options",
    "initiable_nowhere",
]

TestOptions = Literal["own", "transferred"]
TEST_OPTIONS: tuple[str, ...] = ("own", "transferred")
BASELINES = ("perfect", "none", "unfactored")
PHI_ABLATIONS = ("oracle", "random")


def ablation_sets(
    method: str,
    truth_domain: Domain,
    options: Sequence[Option],
    rng: np.random.Generator | None = None,
    oracle: Mapping[str, frozenset[str]] | None = None,
) -> dict[str, frozenset[str]]:
    """φ of an ablation (module docstring) for ``options`` of ``truth_domain``; ``random`` needs ``rng``.

    ``oracle`` is the oracle's sets when already known (the ground truth is then not computed again).
    """
    oracle = dict(oracle) if oracle is not None else oracle_sets(ground_truth(truth_domain, options))
    if method == "oracle":
        return oracle
    if method == "random":
        if rng is None:
            raise ValueError("the random-phi ablation needs a Generator")
        return random_sets(oracle, truth_domain.variable_names, rng)
    raise ValueError(f"unknown phi ablation {method!r} (known: {', '.join(PHI_ABLATIONS)})")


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


def baseline_options(method: str, test: Domain, source_options: Sequence[Option]) -> list[ExecutableOption]:
    """The options of a baseline in ``test`` (module docstring)."""
    if method == "perfect":
        return list(test.optimal_options())
    if method == "none":
        return []
    if method == "unfactored":
        return [unfactored(o) for o in source_options]
    raise ValueError(f"unknown baseline {method!r} (known: {', '.join(BASELINES)})")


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


def baseline_curves(
    source_options: Sequence[Option],
    test_domains: Sequence[Domain],
    config: SMDPConfig,
    rng_for: RngFor,
    learner: Learner = smdp_q_learning,
    methods: Sequence[str] = BASELINES,
) -> dict[str, np.ndarray]:
    """Learning curves ``(test domains, episodes)`` of the baselines (see the module docstring).

    Where no unfactored option can start in any state of a test domain (the usual case: the full named
    state of the first training domain never recurs in another layout), its run *is* the run without
    options — the learners choose among the primitives and the initiable options only, from the same
    random numbers — so the ``none`` curve is reused instead of learning it twice.
    """
    curves: dict[str, list[np.ndarray]] = {method: [] for method in methods}
    for j, test in enumerate(test_domains):
        for method in methods:
            options = baseline_options(method, test, source_options)
            reusable = method == "unfactored" and len(curves.get("none", ())) == j + 1
            if reusable and initiable_nowhere(test, options):
                curves[method].append(curves["none"][j])
                continue
            curves[method].append(learner(test, options, rng_for(("test", j)), config).episode_rewards)
    return {method: np.vstack(values) for method, values in curves.items()}


def initiable_nowhere(domain: Domain, options: Sequence[ExecutableOption]) -> bool:
    """True when none of ``options`` can start in any latent state of ``domain`` (then learning with them
    is learning without them). False whenever that cannot be told: a domain with no table of its
    noise-free observations."""
    names, observations = domain.variable_names, domain.observation_table()
    if observations is None:
        names = getattr(domain, "deterministic_names", None)
        observations = getattr(domain, "deterministic_table", None)
        if names is None or observations is None:
            return False
    return not compiled_options(options, names, np.asarray(observations)).available.any()
