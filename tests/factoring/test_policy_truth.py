"""The policy truth of φ (π*-irrelevance): the factored option is the option where the truth was read, and
the oracle using it is never beaten by another φ read by the same transferred policies."""

from __future__ import annotations

from itertools import combinations

import numpy as np

from factoring.domain import observation_matrix
from factoring.evaluation import factored_test_options
from factoring.execution import compile_options, compiled_outcomes
from factoring.ground_truth import ground_truth
from factoring.methods import OraclePhi, PhiMethod, TestBed, compare
from factoring.options import factor_option
from factoring.phi_scores import score_phi
from factoring.policy_truth import policy_oracle_of, policy_truths, with_policy
from factoring.smdp import SMDPConfig, smdp_q_learning
from tests.factoring.toy_domains import corridor


def test_the_factored_option_executes_as_the_option_in_its_domain():
    domain = corridor(extras={"lamp": 1})
    truths = policy_truths([(domain, domain.options())])
    observations = observation_matrix(domain)
    for option in domain.options():
        truth = truths[option.name]
        assert truth.kept and truth.exact and "lamp" not in truth.variables
        factored = factor_option(option, truth.variables, "projected")
        full, ends = compiled_outcomes(
            [option], domain.variable_names, observations, domain.transition_table(), 0.9
        )
        made, made_ends = compiled_outcomes(
            [factored], domain.variable_names, observations, domain.transition_table(), 0.9
        )
        assert (made.available == full.available).all()
        assert (made_ends.end[made.available] == ends.end[full.available]).all()


def test_no_smaller_set_keeps_the_option():
    domain = corridor()
    truths = policy_truths([(domain, domain.options())])
    observations = observation_matrix(domain)
    for option in domain.options():
        size = len(truths[option.name].variables)
        full = compile_options([option], domain.variable_names, observations)
        for smaller in combinations(domain.variable_names, size - 1):
            if not smaller:
                continue
            made = compile_options(
                [factor_option(option, smaller, "projected")], domain.variable_names, observations
            )
            kept = [
                (getattr(made, t) == getattr(full, t)).all() for t in ("available", "action", "terminates")
            ]
            assert not all(kept)


def test_the_policy_truth_is_scored_beside_the_i_beta_truth():
    domain = corridor()
    truths = with_policy(ground_truth(domain), [(domain, domain.options())])
    scores = score_phi({"hasRedKey"}, truths["getRedKey"])
    assert set(scores) == {"effects", "relevant", "policy"}
    assert scores["relevant"]["f1"] == 1.0 and scores["policy"]["recall"] < 1.0  # the policy reads x too
    assert truths["getRedKey"].as_dict()["policy"] == sorted(truths["getRedKey"].policy)


class _Fixed(PhiMethod):
    name, label, glossary = "fixed", "fixed", "a given phi"

    def __init__(self, phi: frozenset[str]) -> None:
        self.phi = phi

    def sets(self, bed: TestBed, j: int):
        return {option.name: self.phi for option in bed.source_options}


def test_the_oracle_is_never_beaten_by_another_phi_beyond_noise():
    """Transferred options (projected policies) from one corridor to the same corridor started elsewhere:
    the oracle's total reward is at least every other φ's, over seeds, within two standard errors."""
    source, test = corridor(extras={"lamp": 1}), corridor(start=2, extras={"lamp": 1})
    config = SMDPConfig(n_episodes=150)
    totals: dict[str, list[float]] = {}
    for seed in range(6):

        def learn(j, options, sets, seed=seed):
            return smdp_q_learning(test, options, np.random.default_rng([seed, j]), config).episode_rewards

        bed = TestBed(
            [test],
            list(source.options()),
            learn,
            factor=lambda j, sets: factored_test_options("transferred", test, source.options(), sets)[0],
            oracle=policy_oracle_of(lambda j: [(source, source.options()), (test, test.optimal_options())]),
        )
        methods = [OraclePhi()]
        for size in (1, 2):
            for phi in combinations(("x", "hasRedKey", "redDoorOpen", "lamp"), size):
                fixed = _Fixed(frozenset(phi))
                fixed.name = "+".join(phi)
                methods.append(fixed)
        for name, curves in compare(bed, methods).items():
            totals.setdefault(name, []).append(float(curves.sum()))
    oracle = np.array(totals.pop("oracle"))
    for name, values in totals.items():
        difference = oracle - np.array(values)
        noise = 2 * difference.std(ddof=1) / np.sqrt(len(difference))
        assert difference.mean() >= -noise, name
