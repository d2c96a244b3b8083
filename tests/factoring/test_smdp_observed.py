"""The fast observation-keyed learner is the reference learner, bit for bit, on small noisy domains."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from factoring.domain import TabularDomain
from factoring.options import FactoredOption, Option
from factoring.smdp import SMDPConfig, smdp_q_learning, smdp_q_learning_reference
from factoring.smdp_observed import NoisyDomain, NoisyOptionError, smdp_q_learning_observed
from tests.factoring.toy_domains import corridor


@dataclass(frozen=True, eq=False)
class NoisyCorridor:
    """A deterministic domain with ``n_noise`` variables appended, redrawn at every observation.

    ``kind`` picks the noise: ``"normal"`` (N(10, 10) to 2 dp, as in the grid suite: observations never
    repeat), ``"coin"`` (0 or 1: observations repeat, so Q-rows are found again) or ``"signed_zero"``
    (-0.0, 0.0 or 1.0: -0.0 and 0.0 must key the same row, as they do in Python tuples).
    """

    base: TabularDomain
    n_noise: int
    kind: str = "normal"

    @property
    def deterministic_names(self) -> tuple[str, ...]:
        return self.base.variable_names

    @property
    def deterministic_table(self) -> np.ndarray:
        assert self.base.observations is not None
        return self.base.observations

    @property
    def variable_names(self) -> tuple[str, ...]:
        return self.base.variable_names + tuple(f"noise{i + 1}" for i in range(self.n_noise))

    @property
    def variable_groups(self) -> dict[str, str]:
        return {**self.base.variable_groups, **{f"noise{i + 1}": "noise" for i in range(self.n_noise)}}

    @property
    def n_actions(self) -> int:
        return self.base.n_actions

    def transition_table(self):
        return self.base.transition_table()

    def observation_table(self) -> None:
        return None

    def noise_block(self, rng: np.random.Generator, rows: int) -> np.ndarray:
        shape = (rows, self.n_noise)
        if self.kind == "normal":
            return np.round(rng.normal(10.0, 10.0, shape), 2)
        if self.kind == "coin":
            return rng.integers(0, 2, shape).astype(np.float64)
        return np.array([-0.0, 0.0, 1.0])[rng.integers(0, 3, shape)]

    def observe(self, state: int, rng: np.random.Generator) -> np.ndarray:
        return np.concatenate(
            [self.deterministic_table[state].astype(np.float64), self.noise_block(rng, 1)[0]]
        )

    def options(self):
        return self.base.options()

    def optimal_options(self):
        return self.base.optimal_options()


def assert_same(fast, reference) -> None:
    np.testing.assert_array_equal(fast.episode_rewards, reference.episode_rewards)
    np.testing.assert_array_equal(fast.episode_lengths, reference.episode_lengths)
    np.testing.assert_array_equal(fast.stop_counts, reference.stop_counts)
    assert fast.trajectories.variable_names == reference.trajectories.variable_names
    assert fast.trajectories.option_names == reference.trajectories.option_names
    np.testing.assert_array_equal(fast.trajectories.start, reference.trajectories.start)
    np.testing.assert_array_equal(fast.trajectories.option, reference.trajectories.option)
    np.testing.assert_array_equal(fast.trajectories.end, reference.trajectories.end)
    assert len(fast.q_values) == len(reference.q_values)
    assert set(fast.q_values) == set(reference.q_values)
    for key, values in reference.q_values.items():
        np.testing.assert_array_equal(fast.q_values[key], values)


def both(domain, options, seed, config, block=64):
    def rngs():  # the same two streams for each learner
        return np.random.default_rng(seed), {"observation_rng": np.random.default_rng(1000 + seed)}

    rng, noise = rngs()
    fast = smdp_q_learning_observed(domain, options, rng, config, **noise, episodes_per_block=block)
    rng, noise = rngs()
    reference = smdp_q_learning_reference(domain, options, rng, config, **noise)
    return fast, reference


@pytest.mark.parametrize("kind", ["normal", "coin", "signed_zero"])
def test_matches_the_reference_exactly(kind):
    domain = NoisyCorridor(corridor(length=8, key=2, door=4), n_noise=2, kind=kind)
    assert isinstance(domain, NoisyDomain)
    config = SMDPConfig(n_episodes=40, max_steps=25, epsilon=0.2)
    for seed in range(3):
        fast, reference = both(domain, domain.options(), seed, config)
        assert_same(fast, reference)
        assert len(fast.trajectories) > 0
        assert fast.stop_counts.sum() == len(fast.trajectories)


def test_repeated_observations_share_q_rows():
    """With coin-flip noise the same observation comes back, and its row is found, not duplicated."""
    domain = NoisyCorridor(corridor(length=6, key=1, door=3), n_noise=1, kind="coin")
    config = SMDPConfig(n_episodes=30, max_steps=20, epsilon=0.1)
    fast, reference = both(domain, domain.options(), 0, config)
    assert_same(fast, reference)
    assert len(fast.q_values) < int(fast.episode_lengths.sum())  # far fewer rows than observations
    assert len(fast.q_values) <= 6 * 2 * 2 * 2  # at most (x, key, door) states times the coin


def test_small_blocks_grow_the_table_and_keep_the_stream(monkeypatch):
    """One episode per block forces table growth, rehashing and leftover noise rows between blocks (with
    no rows reserved up front); reserving them gives the same run."""
    from factoring import smdp_observed

    monkeypatch.setattr(smdp_observed, "PRESIZED_ROWS", 0)
    domain = NoisyCorridor(corridor(length=8, key=2, door=4), n_noise=3)
    config = SMDPConfig(n_episodes=25, max_steps=30, epsilon=0.3)
    for block in (1, 3, 7):
        fast, reference = both(domain, domain.options(), 4, config, block=block)
        assert_same(fast, reference)
    monkeypatch.undo()
    presized, reference = both(domain, domain.options(), 4, config, block=1)
    assert_same(presized, reference)


def test_episode_cap_cuts_options_the_same_way():
    domain = NoisyCorridor(corridor(length=9, key=3, door=6), n_noise=2)
    config = SMDPConfig(n_episodes=30, max_steps=7, epsilon=0.5)
    for seed in range(4):
        fast, reference = both(domain, domain.options(), seed, config)
        assert_same(fast, reference)
    assert fast.stop_counts[:, 2].sum() > 0  # some executions were truncated by the cap


def test_options_not_executable_here_are_kept_as_dead_columns():
    domain = NoisyCorridor(corridor(length=8, key=2, door=4), n_noise=2)
    elsewhere = FactoredOption(
        name="openBlueDoor",
        factored_state_set=("blueDoorOpen",),
        initiation_set=frozenset({(0,)}),
        policy={(0,): 1},
        termination_set=frozenset({(1,)}),
        policy_variables=("blueDoorOpen",),
    )
    options = [*domain.options(), elsewhere]
    fast, reference = both(domain, options, 2, SMDPConfig(n_episodes=20, max_steps=30))
    assert_same(fast, reference)
    assert fast.stop_counts[-1].sum() == 0


def test_without_noise_it_is_the_fast_learner():
    base = corridor(length=8, key=2, door=4)
    domain = NoisyCorridor(base, n_noise=0)
    config = SMDPConfig(n_episodes=50, max_steps=30, epsilon=0.2)
    observed = smdp_q_learning_observed(
        domain, domain.options(), np.random.default_rng(7), config, observation_rng=np.random.default_rng(0)
    )
    fast = smdp_q_learning(base, base.options(), np.random.default_rng(7), config)
    np.testing.assert_array_equal(observed.episode_rewards, fast.episode_rewards)
    np.testing.assert_array_equal(observed.trajectories.start, fast.trajectories.start)
    fast_q = {tuple(float(v) for v in key): values for key, values in fast.q_values.items()}
    assert set(observed.q_values) <= set(fast_q)
    for key, values in fast_q.items():  # the fast learner also lists states never visited (all zeros)
        np.testing.assert_array_equal(observed.q_values.get(key, np.zeros_like(values)), values)


def test_bad_input_is_refused_with_a_reason():
    domain = NoisyCorridor(corridor(length=6, key=1, door=3), n_noise=1)
    reads_noise = Option(
        name="listen",
        variables=("x", "noise1"),
        initiation_set=frozenset({(0, 10.0)}),
        policy={(0, 10.0): 1},
        termination_set=frozenset(),
    )
    with pytest.raises(NoisyOptionError, match="noise1"):
        smdp_q_learning_observed(
            domain, [reads_noise], np.random.default_rng(0), observation_rng=np.random.default_rng(0)
        )
    with pytest.raises(TypeError, match="observation_rng"):
        smdp_q_learning_observed(domain, [], np.random.default_rng(0))  # type: ignore[call-arg]
    with pytest.raises(ValueError, match="episodes_per_block"):
        smdp_q_learning_observed(
            domain,
            [],
            np.random.default_rng(0),
            observation_rng=np.random.default_rng(0),
            episodes_per_block=0,
        )
