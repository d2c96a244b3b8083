"""The abstraction a factoring implies: which variables it keeps, and learning over it."""

from __future__ import annotations

import numpy as np
import pytest

from factored_skills.experiments.grid.extra_variable_domains import build_domain
from factoring.abstraction import AbstractedDomain, implied_variables
from factoring.domain import TabularDomain
from factoring.options import apply_factoring
from factoring.smdp import SMDPConfig, smdp_q_learning, smdp_q_learning_reference
from factoring.smdp_observed import smdp_q_learning_observed
from scenes.grid_sampler import sample_suite


@pytest.fixture(scope="module")
def noisy():
    return build_domain("noisy", sample_suite(0).test[3], 3, 5, "reachable", 0)


def test_the_agent_and_every_phi_variable_are_kept_in_domain_order(noisy):
    names, groups = noisy.variable_names, noisy.variable_groups
    sets = {"a": {"noise2", "v3"}, "b": {"hasAbsentKey"}}
    assert implied_variables(names, groups, sets) == ("x", "y", "direction", "v3", "noise2")
    assert implied_variables(names, groups, {}) == ("x", "y", "direction")


def test_noise_in_no_phi_leaves_the_observation(noisy):
    kept = implied_variables(noisy.variable_names, noisy.variable_groups, {"a": {"noise2", "v3"}})
    abstracted = AbstractedDomain(noisy, kept)
    assert abstracted.variable_names == (*noisy.deterministic_names, "noise2")
    assert abstracted.observation_table() is None
    block = noisy.noise_block(np.random.default_rng(4), 5)
    np.testing.assert_array_equal(abstracted.noise_block(np.random.default_rng(4), 5), block[:, [1]])
    row = abstracted.observe(7, np.random.default_rng(4))
    np.testing.assert_array_equal(
        row,
        noisy.observe(7, np.random.default_rng(4))[
            [*range(len(noisy.deterministic_names)), len(noisy.deterministic_names) + 1]
        ],
    )
    deterministic = AbstractedDomain(noisy, ("x", "y", "direction", "v3"))
    assert deterministic.variable_names == noisy.deterministic_names
    np.testing.assert_array_equal(deterministic.observation_table(), noisy.deterministic_table)
    with pytest.raises(ValueError, match="does not have"):
        AbstractedDomain(noisy, ("x", "elsewhere"))


def test_a_keyed_run_is_the_reference_run_over_the_projected_observation(noisy):
    """Options reading only kept variables: the fast learner keyed by the kept variables is exactly the
    reference learner in a domain observed through them."""
    colour = noisy.colours[0]
    flags = {f"has{colour.capitalize()}Key", f"{colour}DoorOpen"}
    options, skipped = apply_factoring(
        noisy.options(), {o.name: flags | {"x", "y"} for o in noisy.options()}, "projected"
    )
    assert len(options) == 4 and not skipped
    kept = implied_variables(noisy.variable_names, noisy.variable_groups, {"o": flags})
    abstracted = AbstractedDomain(noisy, kept)
    columns = [noisy.variable_names.index(n) for n in kept]
    projected = TabularDomain(
        kept,
        {n: noisy.variable_groups[n] for n in kept},
        noisy.transition_table(),
        noisy.deterministic_table[:, columns],
    )
    config = SMDPConfig(n_episodes=8, max_steps=120, epsilon=0.3)
    fast = smdp_q_learning(
        abstracted, options, np.random.default_rng(3), config, key_variables=abstracted.key_variables
    )
    reference = smdp_q_learning_reference(projected, options, np.random.default_rng(3), config)
    np.testing.assert_array_equal(fast.episode_rewards, reference.episode_rewards)
    np.testing.assert_array_equal(fast.stop_counts, reference.stop_counts)
    for key, values in reference.q_values.items():  # the fast learner also lists rows never visited
        np.testing.assert_array_equal(fast.q_values[key], values)
    full = smdp_q_learning(abstracted, options, np.random.default_rng(3), config)
    assert len(full.q_values) > len(fast.q_values)  # the abstraction merges observations


def test_the_observed_learner_keys_by_kept_noise_and_refuses_dropped_noise(noisy):
    kept = ("x", "y", "direction", "noise2")
    abstracted = AbstractedDomain(noisy, kept)
    config = SMDPConfig(n_episodes=3, max_steps=40, epsilon=0.3)
    result = smdp_q_learning_observed(
        abstracted,
        [],
        np.random.default_rng(1),
        config,
        observation_rng=np.random.default_rng(2),
        key_variables=kept,
    )
    assert all(len(key) == 4 for key in result.q_values)
    with pytest.raises(ValueError, match="every noisy variable"):
        smdp_q_learning_observed(
            noisy,
            [],
            np.random.default_rng(1),
            config,
            observation_rng=np.random.default_rng(2),
            key_variables=kept,
        )
