"""The optimistic planner: value iteration over model-reachable states, unknown = V_max (R-max)."""

from __future__ import annotations

import numpy as np
import pytest

from factoring.doormax import DoormaxAgent, OptimisticPlanner, Prediction, run_agent
from tests.factoring.test_doormax_corridor import Corridor

GAMMA = 0.9


class ChainModel:
    """A hand-written model of a corridor: ``right`` moves (the last cell pays +10 and ends), ``left``
    is known only where ``known_left`` says. Counts how often each prediction is asked for."""

    def __init__(self, length: int, known_left: set[int]):
        self.corridor = Corridor(length, goal=length)
        self.description = self.corridor.description
        self.length = length
        self.known_left = known_left
        self.versions = [0, 0]
        self.calls = 0

    def version(self, action: int) -> int:
        return self.versions[action]

    def predict(self, state, action):
        self.calls += 1
        x = state.object("agent").values[0]
        if action == 0:
            nxt = x + 1
            return Prediction(
                self.corridor.make_state(nxt), 10.0 if nxt == self.length else -1.0, nxt == self.length
            )
        if x in self.known_left:
            return Prediction(self.corridor.make_state(max(x - 1, 1)), -1.0, False)
        return None


def test_values_of_a_known_chain_match_the_closed_form():
    model = ChainModel(5, known_left={1, 2, 3, 4})
    plan = OptimisticPlanner(model, gamma=GAMMA, tolerance=1e-12).plan([model.corridor.make_state(1)])
    assert len(plan.states) == 4  # x = 1..4; the goal is absorbing and not expanded
    for x in range(1, 5):
        steps = 5 - x  # moves to the goal, the last one paying +10
        expected = sum(-(GAMMA**i) for i in range(steps - 1)) + GAMMA ** (steps - 1) * 10.0
        assert plan.value(model.corridor.make_state(x)) == pytest.approx(expected, abs=1e-9)
        assert plan.greedy_actions(model.corridor.make_state(x)) == (0,)
    assert plan.n_unknown() == 0


def test_unknown_transitions_are_worth_v_max():
    model = ChainModel(5, known_left={2, 3, 4})
    planner = OptimisticPlanner(model, gamma=GAMMA)
    plan = planner.plan([model.corridor.make_state(1)])
    v_max = model.description.reward_max / (1 - GAMMA)
    assert planner.v_max == v_max == plan.v_max
    start = model.corridor.make_state(1)
    assert plan.q_values(start)[1] == pytest.approx(v_max)
    assert plan.greedy_actions(start) == (1,)  # optimism: go and find out
    # states whose every path leads to the unknown inherit its optimism, discounted
    assert plan.value(model.corridor.make_state(2)) == pytest.approx(-1 + GAMMA * v_max)


def test_states_beyond_max_states_are_treated_as_unknown():
    model = ChainModel(8, known_left=set(range(1, 9)))
    plan = OptimisticPlanner(model, gamma=GAMMA, max_states=3).plan([model.corridor.make_state(1)])
    assert len(plan.states) == 3
    last = plan.states[-1]
    assert plan.q_values(last)[0] == pytest.approx(plan.v_max)
    with pytest.raises(KeyError, match="does not cover"):
        plan.q_values(model.corridor.make_state(7))


def test_predictions_are_cached_until_the_action_version_changes():
    model = ChainModel(6, known_left=set(range(1, 7)))
    planner = OptimisticPlanner(model, gamma=GAMMA)
    root = [model.corridor.make_state(1)]
    first = planner.plan(root)
    calls = model.calls
    again = planner.plan(root)
    assert model.calls == calls  # nothing changed, nothing re-predicted
    np.testing.assert_allclose(first.q, again.q)
    model.versions[1] += 1
    planner.plan(root)
    assert model.calls == calls + len(first.states)  # only the changed action is re-predicted


def test_planner_rejects_bad_arguments():
    model = ChainModel(3, known_left=set())
    with pytest.raises(ValueError, match="gamma"):
        OptimisticPlanner(model, gamma=1.0)
    with pytest.raises(ValueError, match="max_states"):
        OptimisticPlanner(model, max_states=0)
    with pytest.raises(ValueError, match="root"):
        OptimisticPlanner(model).plan([])


def test_agent_needs_a_generator_and_a_budget():
    corridor = Corridor(4, goal=4)
    with pytest.raises(TypeError, match="Generator"):
        DoormaxAgent(corridor.description, rng=np.random)  # the global numpy random module
    agent = DoormaxAgent(corridor.description, rng=np.random.default_rng(0))
    with pytest.raises(ValueError, match="max_steps or max_episodes"):
        run_agent(corridor, agent, seed=0)
    with pytest.raises(ValueError, match="positive"):
        run_agent(corridor, agent, seed=0, max_steps=0)


def test_agent_runs_are_fixed_by_the_seeds():
    def actions(seed: int) -> list[int]:
        corridor = Corridor(6, goal=6, start=None)
        agent = DoormaxAgent(corridor.description, rng=np.random.default_rng(seed), gamma=GAMMA)
        taken: list[int] = []
        original = agent.act

        def act(state):
            taken.append(original(state))
            return taken[-1]

        agent.act = act
        run_agent(corridor, agent, seed=seed, max_steps=80)
        return taken

    assert actions(4) == actions(4)
    assert actions(4) != actions(5)
