"""DOORMAX on a tiny hand-made OO-MDP: a 1-D corridor between walls.

The corridor is the smallest domain where DOORMAX's ideas show: ``right`` changes ``agent.x`` by +1
unless a wall is touching the agent on the east, where it changes nothing. The domain also has the two
ways to break DOORMAX that the dissertation discusses (§4.5): a noisy sensor attribute and a slippery
(stochastic) move. Other DOORMAX test modules import :class:`Corridor` from here.
"""

from __future__ import annotations

import numpy as np
import pytest

from factoring.doormax import DoormaxAgent, DoormaxLearner, OOState, run_agent
from factoring.doormax.learner import TabularMemory
from factoring.doormax.oomdp import ObjectClass, OOMDPDescription, OOObject, Term

AGENT = ObjectClass("Agent", ("x",))
WALL = ObjectClass("Wall", ("x",), static=frozenset({"x"}))
GOAL = ObjectClass("Goal", ("x",), static=frozenset({"x"}))
SENSOR = ObjectClass("Sensor", ("value",))

RIGHT, LEFT = 0, 1


def _agent_x(state: OOState) -> int:
    return state.object("agent").values[0]


def _touch(class_name: str, dx: int):
    def holds(state: OOState) -> bool:
        x = _agent_x(state)
        return any(o.values[0] == x + dx for o in state.of_class(class_name))

    return holds


ALL_TERMS = (
    Term("touchE(agent, wall)", _touch("Wall", 1)),
    Term("touchW(agent, wall)", _touch("Wall", -1)),
    Term("touchE(agent, goal)", _touch("Goal", 1)),
)


def corridor_description(terms: tuple[Term, ...] = ALL_TERMS) -> OOMDPDescription:
    return OOMDPDescription(
        classes=(AGENT, WALL, GOAL, SENSOR), terms=terms, actions=("right", "left"), reward_max=10.0
    )


class Corridor:
    """Cells 1..length between walls at 0 and length + 1, plus optional interior walls and a goal.

    ``right``/``left`` move the agent one cell unless a wall is there. Stepping onto the goal gives +10
    and ends the episode; every other step gives -1. ``slip`` is the probability that a move does nothing
    (a stochastic effect); ``noisy`` adds a Sensor whose value is drawn from Normal(10, 10), rounded to
    2 dp, every step (the dissertation's noisy variable). Randomness comes from the Generator made by
    ``reset(seed=...)``.
    """

    def __init__(
        self,
        length: int = 6,
        *,
        interior_walls: tuple[int, ...] = (),
        goal: int | None = None,
        start: int | None = 1,
        slip: float = 0.0,
        noisy: bool = False,
        terms: tuple[Term, ...] = ALL_TERMS,
    ):
        self.length = length
        self.wall_positions = (0, length + 1, *interior_walls)
        self.goal = goal
        self.start = start
        self.slip = slip
        self.noisy = noisy
        self.description = corridor_description(terms)
        self.rng = np.random.default_rng(0)
        self._walls = tuple(OOObject(f"wall{i}", WALL, (x,)) for i, x in enumerate(self.wall_positions))
        self.state: OOState | None = None

    def make_state(self, x: int, sensor: float = 10.0) -> OOState:
        objects = [OOObject("agent", AGENT, (x,)), *self._walls]
        if self.goal is not None:
            objects.append(OOObject("goal", GOAL, (self.goal,)))
        if self.noisy:
            objects.append(OOObject("sensor", SENSOR, (sensor,)))
        return OOState(objects)

    def free_cells(self) -> list[int]:
        return [x for x in range(1, self.length + 1) if x not in self.wall_positions and x != self.goal]

    def _sensor(self) -> float:
        return round(float(self.rng.normal(10.0, 10.0)), 2)

    def reset(self, *, seed: int | None = None) -> OOState:
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        x = self.start if self.start is not None else int(self.rng.choice(self.free_cells()))
        self.state = self.make_state(x, self._sensor() if self.noisy else 10.0)
        return self.state

    def step(self, action: int) -> tuple[OOState, float, bool, bool]:
        assert self.state is not None, "reset first"
        x = _agent_x(self.state)
        target = x + (1 if action == RIGHT else -1)
        moved = target not in self.wall_positions and not (self.slip and self.rng.random() < self.slip)
        new_x = target if moved else x
        done = self.goal is not None and new_x == self.goal
        reward = 10.0 if done else -1.0
        self.state = self.make_state(new_x, self._sensor() if self.noisy else 10.0)
        return self.state, reward, done, False


def walk(domain: Corridor, learner: DoormaxLearner, actions: list[int], seed: int = 0) -> list[tuple]:
    """Feed a fixed action sequence to the learner (resetting on termination); return the transitions."""
    seen = []
    state = domain.reset(seed=seed)
    for a in actions:
        nxt, r, term, _ = domain.step(a)
        learner.observe(state, a, nxt, r, term)
        seen.append((state, a, nxt, r, term))
        state = domain.reset() if term else nxt
    return seen


# --------------------------------------------------------------------------------------------------
def test_recovers_move_right_effect_and_its_wall_condition():
    corridor = Corridor(length=6, terms=ALL_TERMS[:2])  # touchE(wall), touchW(wall): no goal here
    learner = DoormaxLearner(corridor.description)
    walk(corridor, learner, [RIGHT] * 7 + [LEFT] * 7)

    (right,) = learner.effects("right", "Agent", "x")
    assert (right.effect_type, right.effect) == ("arithmetic", 1)
    assert right.condition == {"touchE(agent, wall)": False}
    (left,) = learner.effects("left", "Agent", "x")
    assert (left.effect_type, left.effect) == ("arithmetic", -1)
    assert left.condition == {"touchW(agent, wall)": False}
    # "no change" under touchE(wall) is a failure condition, remembered exactly
    assert learner.failure_conditions("right", "Agent", "x") == [
        {"touchE(agent, wall)": True, "touchW(agent, wall)": False}
    ]
    # assignment (x <- 2, x <- 3, ...) cannot describe moving: its predictions overlap and it is dropped
    model = learner.attribute_model("right", "Agent", "x")
    assert "assignment" in model.removed and "overlapping" in model.removed["assignment"]
    assert learner.unlearnable == {}


def test_the_learned_conjunction_generalises_to_unseen_states():
    corridor = Corridor(length=8)
    learner = DoormaxLearner(corridor.description)
    walk(corridor, learner, [RIGHT, RIGHT, RIGHT])  # x = 1 -> 4; touchW held at x = 1 only
    assert learner.effects("right", "Agent", "x")[0].condition == {
        "touchE(agent, wall)": False,
        "touchE(agent, goal)": False,  # never seen true: DOORMAX keeps the literal
    }
    unseen = corridor.make_state(6)
    prediction = learner.predict(unseen, RIGHT)
    assert prediction is not None and _agent_x(prediction.next_state) == 7
    assert prediction.reward == -1.0 and not prediction.terminated
    # at the east wall the learned conjunction does not match and no failure was seen yet: unknown
    assert learner.predict(corridor.make_state(8), RIGHT) is None


def test_no_change_under_touch_east_wall_is_predicted_once_seen():
    corridor = Corridor(length=3)
    learner = DoormaxLearner(corridor.description)
    walk(corridor, learner, [RIGHT, RIGHT, RIGHT])  # the third move bumps into the wall
    at_wall = corridor.make_state(3)
    prediction = learner.predict(at_wall, RIGHT)
    assert prediction is not None and prediction.next_state == at_wall and prediction.reward == -1.0


def test_goal_reward_and_termination_are_learned_as_conditions():
    corridor = Corridor(length=6, goal=6, start=None)
    learner = DoormaxLearner(corridor.description)
    walk(corridor, learner, [RIGHT] * 30, seed=3)
    outcomes = learner.outcomes("right", no_change=False)
    # conditions over the state and the next state ("next ..."): the goal sits against the east wall
    assert outcomes[(10.0, True)] == {
        "touchE(agent, wall)": False,
        "touchW(agent, wall)": False,
        "touchE(agent, goal)": True,
        "next touchE(agent, wall)": True,
        "next touchW(agent, wall)": False,
        "next touchE(agent, goal)": False,
    }
    assert outcomes[(-1.0, False)]["touchE(agent, goal)"] is False


def test_agent_solves_the_corridor_by_optimistic_exploration():
    corridor = Corridor(length=7, goal=7, start=1)
    agent = DoormaxAgent(corridor.description, rng=np.random.default_rng(0), gamma=0.9)
    result = run_agent(corridor, agent, seed=0, max_episodes=6, max_episode_steps=100)
    assert result.episode_lengths[-3:] == [6, 6, 6]  # the shortest path, once the model is learned
    assert result.episode_returns[-1] == 10.0 - 5


def test_noise_makes_the_sensor_unlearnable_without_crashing():
    corridor = Corridor(length=5, goal=5, start=None, noisy=True)
    agent = DoormaxAgent(corridor.description, rng=np.random.default_rng(1), gamma=0.9)
    result = run_agent(corridor, agent, seed=1, max_steps=60, max_episode_steps=30)
    assert result.steps == 60
    unlearnable = agent.learner.unlearnable
    for action in ("right", "left"):
        reason = unlearnable[(action, "Sensor", "value")]
        assert "effect" in reason or "condition" in reason
    # the agent's own dynamics are still learned: the noise does not touch its conditions
    assert agent.learner.effects("right", "Agent", "x")[0].effect == 1
    # but a state with a new sensor reading is unknown: the model cannot predict it at all
    fresh = corridor.make_state(2, sensor=123.45)
    assert agent.learner.predict(fresh, RIGHT) is None
    assert agent.learner.predict(fresh, LEFT) is None


def test_noise_stops_the_agent_from_learning_the_task():
    """With the sensor the agent keeps exploring; without it the same budget solves the corridor."""
    budget = dict(seed=2, max_episodes=8, max_episode_steps=40)
    clean = Corridor(length=6, goal=6, start=1)
    clean_agent = DoormaxAgent(clean.description, rng=np.random.default_rng(2), gamma=0.9)
    clean_result = run_agent(clean, clean_agent, **budget)
    noisy = Corridor(length=6, goal=6, start=1, noisy=True)
    noisy_agent = DoormaxAgent(noisy.description, rng=np.random.default_rng(2), gamma=0.9)
    noisy_result = run_agent(noisy, noisy_agent, **budget)
    assert clean_result.episode_lengths[-1] == 5
    assert sum(noisy_result.episode_lengths) > sum(clean_result.episode_lengths)
    assert noisy_result.episode_lengths[-1] > 5


def test_stochastic_effect_is_declared_unlearnable():
    corridor = Corridor(length=6, slip=0.4)
    learner = DoormaxLearner(corridor.description)
    rng = np.random.default_rng(0)
    walk(corridor, learner, [int(a) for a in rng.integers(0, 2, size=200)], seed=0)
    reason = learner.unlearnable[("right", "Agent", "x")]
    assert "both with and without a change" in reason
    assert ("left", "Agent", "x") in learner.unlearnable
    # the tabular fallback still answers for states already seen, with the most frequent outcome
    seen = corridor.make_state(3)
    assert learner.predict(seen, RIGHT) is not None


def test_a_missing_condition_is_reported_not_guessed():
    """Without touchE(wall) the wall's "no change" cannot be told apart from a move: unlearnable."""
    terms = tuple(t for t in ALL_TERMS if t.name != "touchE(agent, wall)")
    corridor = Corridor(length=3, terms=terms)
    learner = DoormaxLearner(corridor.description)
    seen = walk(corridor, learner, [RIGHT, RIGHT, RIGHT, LEFT, RIGHT, RIGHT])
    assert ("right", "Agent", "x") in learner.unlearnable
    for state, a, nxt, _r, _term in seen:  # still exact on what it saw, from the tabular model
        assert learner.predict(state, a).next_state == nxt


def test_tabular_memory_predicts_the_most_frequent_outcome_ties_to_the_latest():
    memory = TabularMemory()
    corridor = Corridor(length=4)
    key = (corridor.make_state(2), RIGHT)
    moved, stayed = (corridor.make_state(3), -1.0, False), (key[0], -1.0, False)
    assert memory.mode(key) is None
    assert memory.add(key, moved) is True
    assert memory.add(key, moved) is False
    assert memory.add(key, stayed) is False and memory.mode(key) == moved  # 2 against 1
    assert memory.add(key, stayed) is True and memory.mode(key) == stayed  # 2 against 2: the latest
    assert len(memory) == 1


def test_learner_rejects_transitions_that_change_the_objects():
    corridor = Corridor(length=4, noisy=True)
    learner = DoormaxLearner(corridor.description)
    other = Corridor(length=4)
    with pytest.raises(ValueError, match="same objects"):
        learner.observe(corridor.make_state(1), RIGHT, other.make_state(2), -1.0, False)
    with pytest.raises(ValueError, match="out of range"):
        learner.predict(corridor.make_state(1), 5)
    with pytest.raises(ValueError, match="unknown action"):
        learner.effects("jump", "Agent", "x")
    with pytest.raises(ValueError, match="k"):
        DoormaxLearner(corridor.description, k=0)
