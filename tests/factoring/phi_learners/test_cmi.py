"""The CMI φ learner: exact recovery of the ground truth's relevant sets, determinism, the learning loop."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.base import clone

from factoring.domain import observation_matrix
from factoring.execution import compiled_outcomes
from factoring.factorer import OptionFactorer
from factoring.ground_truth import ground_truth
from factoring.learning import LearnSetting, learn_factored_sets
from factoring.phi_learners import PHI_LEARNERS
from factoring.phi_learners.cmi import CMIFactorer
from factoring.refinement import Refinement
from factoring.smdp import SMDPConfig, smdp_q_learning
from factoring.trajectories import Trajectories
from minigrid_like.domain import GridDomain
from scenes.grid_sampler import suite_layout
from tests.factoring.toy_domains import corridor


def explored(domain, seed: int = 0, episodes: int = 60) -> Trajectories:
    """The log of SMDP Q-learning with the domain's own options (as a first training domain is explored)."""
    return smdp_q_learning(
        domain, list(domain.options()), np.random.default_rng(seed), SMDPConfig(n_episodes=episodes)
    ).trajectories


def relevant(domain) -> dict[str, frozenset[str]]:
    return {name: truth.relevant for name, truth in ground_truth(domain).items()}


@pytest.mark.parametrize(
    "domain",
    [
        corridor(),
        corridor(length=9, key=2, door=5, colour="blue", extras={"constant": 3.0}),
        corridor(order=["redDoorOpen", "x", "hasRedKey"]),
    ],
    ids=["corridor", "longer-with-constant", "permuted"],
)
def test_phi_is_the_ground_truths_relevant_sets_on_corridors(domain):
    factorer = CMIFactorer().fit(explored(domain))
    assert factorer.factored_sets_ == relevant(domain)


def covering_log(domain) -> Trajectories:
    """Every option executed once from every latent state it can start in: a log that covers the states."""
    options = list(domain.optimal_options())
    observations = observation_matrix(domain)
    compiled, outcomes = compiled_outcomes(
        options, domain.variable_names, observations, domain.transition_table(), 0.9
    )
    o, s = np.nonzero(compiled.available)
    return Trajectories(
        tuple(domain.variable_names),
        tuple(compiled.names),
        observations[s],
        o,
        observations[outcomes.end[o, s]],
    )


@pytest.mark.parametrize("layout", [0, 1, 2, 3])
def test_phi_is_the_ground_truths_relevant_sets_on_grid_layouts_when_the_log_covers_the_states(layout):
    domain = GridDomain(suite_layout(0, "train", layout))
    factorer = CMIFactorer().fit(covering_log(domain))
    assert factorer.factored_sets_ == relevant(domain)
    assert all(effects <= factorer.factored_sets_[o] for o, effects in factorer.effects_.items())


def test_phi_is_the_ground_truths_relevant_sets_on_a_learners_own_grid_log():
    domain = GridDomain(suite_layout(0, "train", 0))
    assert CMIFactorer().fit(explored(domain, episodes=150)).factored_sets_ == relevant(domain)


def test_phi_of_the_trees_is_not_the_ground_truth_on_the_same_log():
    """The test above can fail: CART + Algorithm 1 on the same covering log does not recover φ."""
    domain = GridDomain(suite_layout(0, "train", 0))
    assert OptionFactorer(random_state=0).fit(covering_log(domain)).factored_sets_ != relevant(domain)


def conditional_log(rng: np.random.Generator, m: int = 600) -> Trajectories:
    """``grab`` sets key 0 -> 1 (started only without it); ``use`` opens the door only when the key is held,
    started with and without it; both walk the agent to x = 3 (unchanged when it started there)."""
    key = rng.integers(0, 2, m)
    option = np.where(key == 0, rng.integers(0, 2, m), 1)
    start = np.column_stack([np.zeros(m), key, rng.integers(0, 6, m)]).astype(float)
    end = start.copy()
    end[:, 2] = 3
    end[option == 0, 1] = 1
    end[(option == 1) & (key == 1), 0] = 1
    return Trajectories(("door", "key", "x"), ("grab", "use"), start, option, end)


def test_an_effect_achieved_only_under_a_condition_brings_the_condition():
    factorer = CMIFactorer().fit(conditional_log(np.random.default_rng(0)))
    assert factorer.factored_sets_ == {"grab": {"key"}, "use": {"door", "key"}}
    assert factorer.outcome_parents_["use"] == {"door": {"key"}}
    assert factorer.effects_ == {"grab": {"key"}, "use": {"door"}}  # x moves, but not always: incidental


def test_fitting_is_deterministic_and_ignores_row_order_and_the_seed():
    log = conditional_log(np.random.default_rng(1))
    first = CMIFactorer(random_state=0).fit(log).factored_sets_
    assert CMIFactorer(random_state=0).fit(log).factored_sets_ == first
    assert CMIFactorer(random_state=123).fit(log).factored_sets_ == first
    order = np.random.default_rng(2).permutation(len(log))
    shuffled = Trajectories(
        log.variable_names, log.option_names, log.start[order], log.option[order], log.end[order]
    )
    assert CMIFactorer().fit(shuffled).factored_sets_ == first


def test_the_interface_matches_the_trees_one():
    logs = [explored(corridor()), explored(corridor(colour="blue"), seed=1)]
    cmi, cart = CMIFactorer().fit(logs), OptionFactorer(random_state=0).fit(logs)
    for name in ("variable_names_", "option_names_", "n_samples_"):
        assert getattr(cmi, name) == getattr(cart, name)
    assert set(cmi.factored_sets_) == set(cart.factored_sets_)
    assert cmi.trees_ == {} and set(cmi.feature_names_) <= set(cart.variable_names_)
    assert clone(CMIFactorer(alpha=0.05, max_parents=2)).get_params()["max_parents"] == 2
    assert PHI_LEARNERS == ("cart", "cmi")


def test_an_option_never_executed_or_rarely_executed_gets_an_empty_phi():
    log = conditional_log(np.random.default_rng(3), m=600)
    rare = Trajectories(log.variable_names, ("grab", "use", "idle"), log.start, log.option, log.end)
    assert CMIFactorer().fit(rare).factored_sets_["idle"] == frozenset()
    few = Trajectories(log.variable_names, log.option_names, log.start[:3], log.option[:3], log.end[:3])
    assert CMIFactorer().fit(few).factored_sets_ == {"grab": frozenset(), "use": frozenset()}


@pytest.mark.parametrize(
    "bad", [{"alpha": 0.0}, {"alpha": 1.0}, {"max_parents": -1}, {"min_count": 0}, {"effect_tolerance": 1.0}]
)
def test_bad_parameters_are_refused_at_fit(bad):
    with pytest.raises(ValueError):
        CMIFactorer(**bad).fit(conditional_log(np.random.default_rng(4), m=50))


def test_the_learning_loop_runs_with_it_and_refines_over_domains():
    domains = [corridor(), corridor(colour="blue", key=2, door=4)]
    setting = LearnSetting("factored", SMDPConfig(n_episodes=60), CMIFactorer())

    def rng_for(key):
        return np.random.default_rng([5, key[1]])

    steps = learn_factored_sets(domains, setting, rng_for)
    assert [s.n_domains for s in steps] == [1, 2]
    assert isinstance(steps[-1].factorer, CMIFactorer) and steps[-1].factorer.trees_ == {}
    expected = {**relevant(domains[0]), **relevant(domains[1])}
    assert steps[-1].raw_factored_sets == expected
    refinement = Refinement(CMIFactorer())
    refinement.add(steps[0].trajectories)
    assert refinement.latest.factored_sets_ == steps[0].raw_factored_sets
