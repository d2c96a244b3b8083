"""Recent option compilations are reused by identity, and reuse changes no result."""

from __future__ import annotations

import copy

import numpy as np

from factoring.domain import TransitionTable
from factoring.execution import compile_options, compiled_outcomes, option_outcomes
from factoring.smdp import SMDPConfig, smdp_q_learning
from tests.factoring.test_smdp import assert_same, random_domain, random_options


def test_the_same_objects_reuse_the_compilation_and_a_new_start_state_too():
    rng = np.random.default_rng(7)
    domain = random_domain(rng)
    options = random_options(rng, domain, 3)
    table = domain.transition_table()
    first = compiled_outcomes(options, domain.variable_names, domain.observations, table, 0.9)
    again = compiled_outcomes(options, domain.variable_names, domain.observations, table, 0.9)
    assert again[0] is first[0] and again[1] is first[1]
    other_start = TransitionTable(table.next_state, table.reward, table.done, 3)
    assert (
        compiled_outcomes(options, domain.variable_names, domain.observations, other_start, 0.9)[1]
        is first[1]
    )
    assert (
        compiled_outcomes(options, domain.variable_names, domain.observations, table, 0.5)[1] is not first[1]
    )


def test_equal_but_new_objects_are_compiled_afresh_to_equal_tables():
    rng = np.random.default_rng(8)
    domain = random_domain(rng)
    options = random_options(rng, domain, 3)
    table = domain.transition_table()
    cached, _ = compiled_outcomes(options, domain.variable_names, domain.observations, table, 0.9)
    copy = domain.observations.copy()
    fresh, outcomes = compiled_outcomes(options, domain.variable_names, copy, table, 0.9)
    assert fresh is not cached
    direct = compile_options(options, domain.variable_names, copy)
    np.testing.assert_array_equal(fresh.action, direct.action)
    np.testing.assert_array_equal(outcomes.end, option_outcomes(table, direct, 0.9).end)


def test_a_learning_run_that_reuses_a_compilation_equals_a_fresh_one():
    rng = np.random.default_rng(9)
    domain = random_domain(rng)
    options = random_options(rng, domain, 4)
    config = SMDPConfig(n_episodes=30, max_steps=25, epsilon=0.3)
    smdp_q_learning(domain, options, np.random.default_rng(1), config)  # compiles and remembers
    reused = smdp_q_learning(domain, options, np.random.default_rng(1), config)
    copies = [copy.copy(option) for option in options]  # equal options, new objects: compiled afresh
    fresh = smdp_q_learning(domain, copies, np.random.default_rng(1), config)
    assert_same(reused, fresh)
