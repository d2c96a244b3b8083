"""SMDP Q-learning: hand-computed updates, the episode cap inside options, and fast == reference."""

from __future__ import annotations

import numpy as np
import pytest

from factoring.domain import TabularDomain, TransitionTable
from factoring.options import FactoredOption, Option, factor_option
from factoring.smdp import SMDPConfig, smdp_q_learning, smdp_q_learning_reference
from factoring.stops import StopReason
from tests.factoring.toy_domains import corridor


def chain_domain() -> TabularDomain:
    """States 0..3 in a row; the only action moves right; entering 3 gives +10 and ends the episode."""
    next_state = np.array([[1], [2], [3], [3]])
    reward = np.array([[-1.0], [-1.0], [10.0], [0.0]])
    done = np.array([[False], [False], [True], [True]])
    run = Option(
        name="run",
        variables=("x",),
        initiation_set=frozenset({(0,)}),
        policy={(0,): 0, (1,): 0},
        termination_set=frozenset({(2,)}),
    )
    return TabularDomain(
        variable_names=("x",),
        variable_groups={"x": "agent"},
        transitions=TransitionTable(next_state, reward, done, 0),
        observations=np.arange(4).reshape(4, 1),
        domain_options=(run,),
    )


def seed_where(predicate) -> int:
    """The first seed whose pre-drawn uniforms satisfy ``predicate`` (the documented rng convention)."""
    for seed in range(1000):
        if predicate(np.random.default_rng(seed).random((2, 4, 2))):
            return seed
    raise AssertionError("no seed found")


def option_first(learner, **settings):
    """``learner`` greedy on the chain domain with a seed whose first decision takes the option: in
    episode 0, decision 0, primitive and option tie at Q = 0 and u1 >= 0.5 picks the option (index 1).
    Returns the result and its Q-values by state."""
    domain = chain_domain()
    seed = seed_where(lambda u: u[0, 0, 1] >= 0.5)
    config = SMDPConfig(epsilon=0.0, **settings)
    result = learner(domain, domain.options(), np.random.default_rng(seed), config)
    return result, {int(k[0]): v for k, v in result.q_values.items()}


@pytest.mark.parametrize("learner", [smdp_q_learning, smdp_q_learning_reference])
def test_smdp_update_matches_hand_computed_values(learner):
    result, q = option_first(learner, gamma=0.9, alpha=0.15, n_episodes=2, max_steps=4)
    # Option from 0: R = -1 + 0.9 * -1 = -1.9, k = 2, ends in 2 with Q(2) = 0 -> Q(0, run) = 0.15 * -1.9.
    assert q[0][1] == pytest.approx(-0.285)
    # Episode 0 then steps 2 -> 3 (+10, done): Q(2, right) = 1.5. Episode 1 is greedy on primitives:
    # Q(0, right) = 0.15 * (-1 + 0.9 * 0) ; Q(1, right) = 0.15 * (-1 + 0.9 * 1.5) ; Q(2) = 1.5 + 0.15 * 8.5.
    assert q[0][0] == pytest.approx(-0.15)
    assert q[1][0] == pytest.approx(0.0525)
    assert q[2][0] == pytest.approx(2.775)
    assert result.episode_rewards.tolist() == [8.0, 8.0]
    assert result.episode_lengths.tolist() == [3, 3]
    # The option execution is logged as (s, o, s') = (0, run, 2).
    assert result.trajectories.start.tolist() == [[0.0]]
    assert result.trajectories.end.tolist() == [[2.0]]
    assert result.stop_counts[0, StopReason.TERMINATED] == 1


@pytest.mark.parametrize("learner", [smdp_q_learning, smdp_q_learning_reference])
def test_episode_cap_cuts_an_option_and_bootstraps(learner):
    result, q = option_first(learner, gamma=0.9, alpha=0.5, n_episodes=1, max_steps=1)
    assert result.episode_lengths.tolist() == [1]
    assert result.episode_rewards.tolist() == [-1.0]
    assert result.stop_counts[0, StopReason.TRUNCATED] == 1
    assert result.trajectories.end.tolist() == [[1.0]]
    assert q[0][1] == pytest.approx(0.5 * -1.0)


def test_defaults_are_the_dissertations():
    config = SMDPConfig()
    assert (config.gamma, config.alpha, config.epsilon, config.n_episodes, config.max_steps) == (
        0.9,
        0.15,
        0.05,
        500,
        500,
    )
    with pytest.raises(ValueError, match="alpha"):
        SMDPConfig(alpha=0.0)


def assert_same(fast, reference):
    np.testing.assert_array_equal(fast.episode_rewards, reference.episode_rewards)
    np.testing.assert_array_equal(fast.episode_lengths, reference.episode_lengths)
    np.testing.assert_array_equal(fast.stop_counts, reference.stop_counts)
    np.testing.assert_array_equal(fast.trajectories.start, reference.trajectories.start)
    np.testing.assert_array_equal(fast.trajectories.option, reference.trajectories.option)
    np.testing.assert_array_equal(fast.trajectories.end, reference.trajectories.end)
    for key, values in reference.q_values.items():
        np.testing.assert_array_equal(fast.q_values[key], values)


def test_fast_learner_equals_reference_on_the_corridor():
    domain = corridor(length=8, key=2, door=4)
    config = SMDPConfig(n_episodes=60, max_steps=30, epsilon=0.2)
    for seed in range(3):
        fast = smdp_q_learning(domain, domain.options(), np.random.default_rng(seed), config)
        reference = smdp_q_learning_reference(domain, domain.options(), np.random.default_rng(seed), config)
        assert_same(fast, reference)
        assert len(fast.trajectories) > 0


def random_domain(rng: np.random.Generator, n_states: int = 25, n_actions: int = 3) -> TabularDomain:
    next_state = rng.integers(0, n_states, size=(n_states, n_actions))
    reward = rng.choice([-1.0, -2.0, 0.5], size=(n_states, n_actions))
    done = rng.random((n_states, n_actions)) < 0.03
    observations = np.column_stack([np.arange(n_states) % 5, np.arange(n_states) // 5])
    return TabularDomain(
        variable_names=("a", "b"),
        variable_groups={"a": "g", "b": "g"},
        transitions=TransitionTable(next_state, reward, done, 0),
        observations=observations,
    )


def random_options(rng: np.random.Generator, domain: TabularDomain, n: int) -> list[Option | FactoredOption]:
    rows = [tuple(r) for r in domain.observations.tolist()]
    options: list[Option | FactoredOption] = []
    for i in range(n):
        defined = rng.random(len(rows)) < 0.8  # undefined states make the option stuck there
        policy = {row: int(rng.integers(domain.n_actions)) for row, keep in zip(rows, defined) if keep}
        option = Option(
            name=f"o{i}",
            variables=domain.variable_names,
            initiation_set=frozenset(r for r in rows if rng.random() < 0.5),
            policy=policy,
            termination_set=frozenset(r for r in rows if rng.random() < 0.2),
        )
        # Every other option acts on a projection: many states share an action, so loops happen.
        options.append(factor_option(option, ["a"], "projected") if i % 2 else option)
    return options


@pytest.mark.parametrize("seed", range(6))
def test_fast_learner_equals_reference_on_random_domains(seed):
    rng = np.random.default_rng(100 + seed)
    domain = random_domain(rng)
    options = random_options(rng, domain, 3)
    config = SMDPConfig(n_episodes=40, max_steps=25, epsilon=0.3)
    fast = smdp_q_learning(domain, options, np.random.default_rng(seed), config)
    reference = smdp_q_learning_reference(domain, options, np.random.default_rng(seed), config)
    assert_same(fast, reference)


def test_random_domains_exercise_every_stop_reason():
    totals = np.zeros(len(StopReason), dtype=np.int64)
    for seed in range(6):
        rng = np.random.default_rng(100 + seed)
        domain = random_domain(rng)
        options = random_options(rng, domain, 3)
        result = smdp_q_learning(
            domain, options, np.random.default_rng(seed), SMDPConfig(n_episodes=40, max_steps=25, epsilon=0.3)
        )
        totals += result.stop_counts.sum(axis=0)
    assert (totals > 0).all(), totals


def test_noisy_observations_run_on_the_reference_learner_only():
    base = corridor()

    def noisy(state, rng):
        return np.concatenate([base.observations[state], [round(float(rng.normal(10, 10)), 2)]])

    domain = TabularDomain(
        variable_names=(*base.variable_names, "noise1"),
        variable_groups={**base.variable_groups, "noise1": "noise"},
        transitions=base.transitions,
        observations=None,
        observe_fn=noisy,
    )
    options = [factor_option(o, o.variables, "source") for o in base.options()]
    with pytest.raises(ValueError, match="reference"):
        smdp_q_learning(domain, options, np.random.default_rng(0))
    config = SMDPConfig(n_episodes=20, max_steps=30)
    result = smdp_q_learning_reference(
        domain, options, np.random.default_rng(0), config, np.random.default_rng(1)
    )
    # Options read only the noise-free variables, so they stay executable; Q is keyed by noisy observations.
    assert len(result.trajectories) > 0
    assert len(result.q_values) > base.transitions.n_states


def test_option_with_an_out_of_range_action_is_refused():
    domain = chain_domain()
    bad = Option("bad", ("x",), frozenset({(0,)}), {(0,): 7}, frozenset({(1,)}))
    with pytest.raises(ValueError, match="outside 0..0"):
        smdp_q_learning(domain, [bad], np.random.default_rng(0), SMDPConfig(n_episodes=1, max_steps=2))
