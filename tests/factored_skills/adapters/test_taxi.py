"""The Taxi adapter and DOORMAX on gymnasium's Taxi (the issue's benchmark domain)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from factored_skills.adapters.taxi import TAXI_ACTIONS, TaxiOODomain, learn_taxi, taxi_env_id
from factoring.doormax import DoormaxAgent, DoormaxLearner, run_agent
from tests.factoring.test_doormax_exactness import assert_exact_on_seen

GAMMA = 0.95
SOUTH, NORTH, EAST, WEST, PICKUP, DROPOFF = range(6)


@pytest.fixture(scope="module")
def domain() -> TaxiOODomain:
    return TaxiOODomain()


@pytest.fixture(scope="module")
def q_star(domain) -> np.ndarray:
    return domain.optimal_q(GAMMA)


def _only(transitions):
    ((p, nxt, r, done),) = transitions
    assert p == 1.0
    return nxt, r, done


def test_the_adapter_wraps_the_registered_gymnasium_taxi(domain):
    assert taxi_env_id() in gym.envs.registry
    assert domain.n_states == 500 and (domain.n_rows, domain.n_cols) == (5, 5)
    assert len(domain.non_terminal_indices()) == 400
    assert domain.description.actions == TAXI_ACTIONS
    with pytest.raises(TypeError, match="not gymnasium's Taxi"):
        TaxiOODomain(gym.make("FrozenLake-v1"))


def test_encode_and_decode_are_inverse_on_every_taxi_state(domain):
    for i in range(domain.n_states):
        assert domain.decode(domain.encode(i)) == i
    not_taxi = domain.encode(0).set("passenger", "x", 2)  # a waiting passenger off every depot
    assert domain.decode(not_taxi) is None


def test_touch_conditions_agree_with_the_true_dynamics(domain):
    """touchN/S/E/W(taxi, wall) holds exactly where Taxi's own move in that direction is blocked."""
    names = [t.name for t in domain.description.global_terms]
    moves = {
        "touchS(taxi, wall)": SOUTH,
        "touchN(taxi, wall)": NORTH,
        "touchE(taxi, wall)": EAST,
        "touchW(taxi, wall)": WEST,
    }
    for i in domain.non_terminal_indices():
        state = domain.encode(i)
        bits = domain.description.global_condition(state)
        for name, action in moves.items():
            nxt, _, _ = _only(domain.env.unwrapped.P[i][action])
            assert bool(bits >> names.index(name) & 1) == (nxt == i), (i, name)
        row, col, _, _ = domain.env.unwrapped.decode(i)
        assert bool(bits >> names.index("on(taxi, depot)") & 1) == ((row, col) in domain.locs)


def test_optimal_values_satisfy_bellman_and_deliver_from_every_start(domain, q_star):
    values = q_star.max(axis=1)
    P = domain.env.unwrapped.P
    for i in range(domain.n_states):
        for a in range(6):
            nxt, r, done = _only(P[i][a])
            assert q_star[i, a] == pytest.approx(r + GAMMA * (0.0 if done else values[nxt]), abs=1e-8)
    for start in np.flatnonzero(domain.env.unwrapped.initial_state_distrib):
        state, steps, done = int(start), 0, False
        while not done:
            state, _, done = _only(P[state][int(q_star[state].argmax())])
            steps += 1
            assert steps <= 20


def test_an_untrained_plan_is_judged_suboptimal_everywhere(domain, q_star):
    roots = [domain.encode(i) for i in domain.non_terminal_indices()]
    agent = DoormaxAgent(domain.description, rng=np.random.default_rng(0), extra_roots=roots)
    plan = agent.plan_for(roots[0])
    assert plan.n_unknown() == 6 * len(plan.states)
    assert domain.suboptimal_states(plan, q_star) == domain.non_terminal_indices()


def test_doormax_reaches_the_optimal_taxi_policy_within_a_bounded_number_of_steps(domain, q_star):
    result = learn_taxi(0, max_steps=1500, domain=domain, q_star=q_star)
    assert result.steps_to_optimal is not None and result.steps_to_optimal <= 1000
    assert result.times_unheld == 0 and result.first_optimal == result.steps_to_optimal
    assert result.unlearnable == {}
    # what it learned is Taxi itself: every non-terminal (state, action) is predicted as P says
    P = domain.env.unwrapped.P
    for i in domain.non_terminal_indices():
        state = domain.encode(i)
        for a in range(6):
            nxt, r, done = _only(P[i][a])
            prediction = result.learner.predict(state, a)
            assert prediction is not None and prediction.reward == r and prediction.terminated == done
            if not done:
                assert domain.decode(prediction.next_state) == nxt
    # and the conditions are the textbook ones
    (east,) = result.learner.effects("east", "Taxi", "x")
    assert (east.effect_type, east.effect, east.condition) == ("arithmetic", 1, {"touchE(taxi, wall)": False})
    pickup = {e.effect_type: e for e in result.learner.effects("pickup", "Passenger", "inTaxi")}
    assert pickup["assignment"].effect == 1
    assert pickup["assignment"].condition["on(taxi, passenger)"] is True
    assert pickup["assignment"].condition["passenger.inTaxi"] is False


def test_a_taxi_run_is_fixed_by_its_seed(domain, q_star):
    a = learn_taxi(3, max_steps=250, domain=domain, q_star=q_star)
    b = learn_taxi(3, max_steps=250, domain=domain, q_star=q_star)
    assert a == b
    assert a.learner.summary() == b.learner.summary()


def test_rainy_taxi_moves_are_unlearnable_and_the_agent_keeps_going():
    """gymnasium's rainy Taxi slips sideways: DOORMAX's determinism assumption breaks, as in §4.5."""
    rainy = TaxiOODomain(gym.make(taxi_env_id(), is_rainy=True))
    agent = DoormaxAgent(rainy.description, rng=np.random.default_rng(0))
    result = run_agent(rainy, agent, seed=0, max_steps=400)
    assert result.steps == 400
    unlearnable = agent.learner.unlearnable
    assert any(key[0] in ("south", "north", "east", "west") for key in unlearnable)
    assert all("change" in reason or "effect" in reason for reason in unlearnable.values())
    # pickup and dropoff stay deterministic in rainy Taxi and stay learnable
    assert not any(key[0] in ("pickup", "dropoff") for key in unlearnable)


def test_taxi_predictions_on_seen_transitions_are_exact_along_a_random_walk():
    domain = TaxiOODomain()
    learner = DoormaxLearner(domain.description)
    rng = np.random.default_rng(7)
    state = domain.reset(seed=7)
    seen = []
    for _ in range(600):
        a = int(rng.integers(6))
        next_state, reward, terminated, truncated = domain.step(a)
        learner.observe(state, a, next_state, reward, terminated)
        seen.append((state, a, next_state, reward, terminated))
        state = domain.reset() if terminated or truncated else next_state
    assert_exact_on_seen(learner, seen)
    assert learner.unlearnable == {}  # Taxi's dynamics are conjunctions of its conditions
