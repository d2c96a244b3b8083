"""Gymnasium's Taxi as an OO-MDP: the classic DOORMAX test bed, on an environment no one here wrote.

The adapter decodes Taxi's integer state with ``env.unwrapped.decode`` and reads walls from its map
(``env.unwrapped.desc``); it never looks at ``env.unwrapped.P`` except in :meth:`TaxiOODomain.optimal_q`,
which the benchmark uses to *judge* the agent, not to help it.

Object classes (Diuk's Taxi, plus depots):

====================  ==========================================  =====================================
class                 attributes                                  notes
====================  ==========================================  =====================================
Taxi                  x (column), y (row)                         learned
Passenger             x, y, inTaxi (0/1)                          learned; rides with the taxi
Destination           x, y                                        static for an episode
Depot                 x, y                                        static: R, G, Y, B
Wall                  x, y                                        static; map-text coordinates
====================  ==========================================  =====================================

Conditions: ``touchN/S/E/W(taxi, wall)``, ``on(taxi, passenger)``, ``on(taxi, destination)``,
``passenger.inTaxi`` and ``on(taxi, depot)``.

Choices, and why:

* **Walls** are the ``|`` and ``-`` characters of Taxi's map, placed at their (column, row) in the map
  text; the taxi's cell ``(x, y)`` sits at ``(2x + 1, y + 1)`` there, so ``touchE(taxi, wall)`` holds
  when a wall is at ``(2x + 2, y + 1)``. The map alone defines the walls, as in Diuk's description.
* **The passenger rides with the taxi**: while ``inTaxi`` its ``x, y`` are the taxi's (Taxi's integer
  state has no passenger position then). Dropping off then changes only ``inTaxi``.
* **Depots, and ``on(taxi, depot)``**, are an addition to the brief's list of conditions, needed because
  gymnasium's Taxi differs from Dietterich's and Diuk's: a drop-off at *any* depot releases the
  passenger there (reward -1; only the destination ends the episode with +20), while elsewhere it is
  illegal (-10). Without a depot condition the release is not a conjunction of the other terms and
  DOORMAX would over-generalise it to every cell.
* **Version**: the issue names ``Taxi-v3``; gymnasium 1.3 retired that id in favour of ``Taxi-v4``, whose
  default (dry, non-fickle) dynamics are the same — v4 only fixed the rainy and fickle variants. The
  adapter uses whichever of the two the installed gymnasium registers, newest first, or any env given.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

from factoring.doormax.agent import DoormaxAgent, run_agent
from factoring.doormax.learner import DoormaxLearner
from factoring.doormax.oomdp import EnvOODomain, ObjectClass, OOMDPDescription, OOObject, OOState, Term
from factoring.doormax.planner import Plan

#: Taxi's actions, in its own order.
TAXI_ACTIONS = ("south", "north", "east", "west", "pickup", "dropoff")

TAXI = ObjectClass("Taxi", ("x", "y"))
PASSENGER = ObjectClass("Passenger", ("x", "y", "inTaxi"))
DESTINATION = ObjectClass("Destination", ("x", "y"), static=frozenset({"x", "y"}))
DEPOT = ObjectClass("Depot", ("x", "y"), static=frozenset({"x", "y"}))
WALL = ObjectClass("Wall", ("x", "y"), static=frozenset({"x", "y"}))


def taxi_env_id() -> str:
    """The Taxi id the installed gymnasium registers: ``Taxi-v4`` if present, else ``Taxi-v3``."""
    for env_id in ("Taxi-v4", "Taxi-v3"):
        if env_id in gym.envs.registry:
            return env_id
    raise RuntimeError("this gymnasium registers neither Taxi-v4 nor Taxi-v3")


def _xy(obj: OOObject) -> tuple[int, int]:
    return obj.values[0], obj.values[1]


def _walls(state: OOState) -> frozenset[tuple[int, int]]:
    return state.derived("Wall cells", lambda s: frozenset(_xy(w) for w in s.of_class("Wall")))


def _touch(dx: int, dy: int):
    def holds(state: OOState) -> bool:
        x, y = _xy(state.of_class("Taxi")[0])
        return (2 * x + 1 + dx, y + 1 + dy) in _walls(state)

    return holds


def _on(class_name: str):
    def holds(state: OOState) -> bool:
        taxi = _xy(state.of_class("Taxi")[0])
        return any(_xy(o) == taxi for o in state.of_class(class_name))

    return holds


def _in_taxi(state: OOState) -> bool:
    return bool(state.of_class("Passenger")[0].values[2])


def taxi_description() -> OOMDPDescription:
    """The OO-MDP description of Taxi: classes, condition terms, actions and R_max = 20."""
    wall = ("Taxi", "Wall")
    terms = (
        Term("touchN(taxi, wall)", _touch(0, -1), reads=wall),
        Term("touchS(taxi, wall)", _touch(0, 1), reads=wall),
        Term("touchE(taxi, wall)", _touch(1, 0), reads=wall),
        Term("touchW(taxi, wall)", _touch(-1, 0), reads=wall),
        Term("on(taxi, passenger)", _on("Passenger"), reads=("Taxi", "Passenger")),
        Term("on(taxi, destination)", _on("Destination"), reads=("Taxi", "Destination")),
        Term("passenger.inTaxi", _in_taxi, reads=("Passenger",)),
        Term("on(taxi, depot)", _on("Depot"), reads=("Taxi", "Depot")),
    )
    return OOMDPDescription(
        classes=(TAXI, PASSENGER, DESTINATION, DEPOT, WALL),
        terms=terms,
        actions=TAXI_ACTIONS,
        reward_max=20.0,
    )


class TaxiOODomain(EnvOODomain):
    """A gymnasium Taxi env seen as an OO-MDP: implements :class:`~factoring.doormax.oomdp.OODomain`."""

    def __init__(self, env: gym.Env | None = None):
        self.env = env if env is not None else gym.make(taxi_env_id())
        taxi = self.env.unwrapped
        for needed in ("decode", "encode", "desc", "locs", "P"):
            if not hasattr(taxi, needed):
                raise TypeError(f"{type(taxi).__name__} is not gymnasium's Taxi (it has no {needed!r})")
        self._taxi = taxi
        desc = np.asarray(taxi.desc)
        self.n_rows = desc.shape[0] - 2
        self.n_cols = (desc.shape[1] - 1) // 2
        self.n_states = int(self.env.observation_space.n)
        self.locs = [tuple(int(v) for v in loc) for loc in taxi.locs]  # (row, col)
        self.description = taxi_description()
        self._walls = tuple(
            OOObject(f"wall{i}", WALL, (int(col), int(row)))
            for i, (row, col) in enumerate(zip(*np.nonzero(np.isin(desc, (b"|", b"-")))))
        )
        names = [desc[1 + r, 2 * c + 1].decode() for r, c in self.locs]
        self._depots = tuple(
            OOObject(f"depot{name if name.strip() else i}", DEPOT, (c, r))
            for i, (name, (r, c)) in enumerate(zip(names, self.locs))
        )
        self._states: dict[int, OOState] = {}
        self._indices: dict[OOState, int] = {}

    # --------------------------------------------------------------------------- state translation
    def encode(self, index: int) -> OOState:
        """The OO-MDP state of Taxi's integer state ``index``."""
        state = self._states.get(int(index))
        if state is not None:
            return state
        row, col, pass_loc, dest_idx = (int(v) for v in self._taxi.decode(int(index)))
        in_taxi = pass_loc == len(self.locs)
        p_row, p_col = (row, col) if in_taxi else self.locs[pass_loc]
        d_row, d_col = self.locs[dest_idx]
        objects = (
            OOObject("taxi", TAXI, (col, row)),
            OOObject("passenger", PASSENGER, (p_col, p_row, int(in_taxi))),
            OOObject("destination", DESTINATION, (d_col, d_row)),
            *self._depots,
            *self._walls,
        )
        state = OOState(objects)
        self._states[int(index)] = state
        self._indices[state] = int(index)
        return state

    def decode(self, state: OOState) -> int | None:
        """Taxi's integer state for an OO-MDP state, or None if Taxi has no such state."""
        index = self._indices.get(state)
        if index is not None:
            return index
        col, row = _xy(state.object("taxi"))
        p_col, p_row, in_taxi = state.object("passenger").values
        d = _xy(state.object("destination"))
        dest = [(c, r) for r, c in self.locs]
        if not (0 <= row < self.n_rows and 0 <= col < self.n_cols) or d not in dest:
            return None
        if in_taxi:
            if (p_col, p_row) != (col, row):
                return None
            pass_loc = len(self.locs)
        elif (p_col, p_row) in dest:
            pass_loc = dest.index((p_col, p_row))
        else:
            return None
        index = int(self._taxi.encode(row, col, pass_loc, dest.index(d)))
        return index if self.encode(index) == state else None

    def non_terminal_indices(self) -> list[int]:
        """Taxi's states an agent can act in: passenger in the taxi, or waiting away from the destination."""
        out = []
        for i in range(self.n_states):
            _, _, pass_loc, dest_idx = self._taxi.decode(i)
            if pass_loc == len(self.locs) or pass_loc != dest_idx:
                out.append(i)
        return out

    oo_state = encode  # Taxi's observation is its state index; EnvOODomain's reset and step read it so

    # ------------------------------------------------------------------------------------ judging
    def optimal_q(self, gamma: float, tolerance: float = 1e-12) -> np.ndarray:
        """Optimal action values of the true MDP (from ``env.unwrapped.P``), by value iteration."""
        n, n_actions = self.n_states, len(TAXI_ACTIONS)
        rows = [
            (s, a, p, s2, r, done)
            for s in range(n)
            for a in range(n_actions)
            for p, s2, r, done in self._taxi.P[s][a]
        ]
        s_idx, a_idx, prob, nxt, rew, done = (np.asarray(c) for c in zip(*rows))
        prob, rew, cont = prob.astype(float), rew.astype(float), 1.0 - done.astype(float)
        values = np.zeros(n)
        for _ in range(100_000):
            q = np.zeros((n, n_actions))
            np.add.at(q, (s_idx, a_idx), prob * (rew + gamma * cont * values[nxt]))
            new_values = q.max(axis=1)
            if np.abs(new_values - values).max() < tolerance:
                return q
            values = new_values
        return q

    def suboptimal_states(
        self, plan: Plan, q_star: np.ndarray, *, tolerance: float = 1e-6, tie_tolerance: float = 1e-7
    ) -> list[int]:
        """Non-terminal states where some action the plan rates best is not optimal in the true MDP.

        The plan's greedy set (all actions within ``tie_tolerance`` of its best value, since the agent
        may pick any of them) must hold only actions within ``tolerance`` of the optimal value; a state
        the plan does not cover counts as suboptimal.
        """
        indices = self.non_terminal_indices()
        bad = [i for i in indices if self.encode(i) not in plan]
        covered = [i for i in indices if self.encode(i) in plan]
        if covered:
            rows = [plan.index[self.encode(i)] for i in covered]
            q_model = plan.q[rows]
            greedy = q_model >= q_model.max(axis=1, keepdims=True) - tie_tolerance
            qs = q_star[covered]
            wrong = greedy & (qs < qs.max(axis=1, keepdims=True) - tolerance)
            bad.extend(int(i) for i in np.asarray(covered)[wrong.any(axis=1)])
        return sorted(bad)


@dataclass(frozen=True)
class TaxiLearningResult:
    """How one seed of DOORMAX on Taxi went (see :func:`learn_taxi` for the definitions)."""

    seed: int
    steps_to_optimal: int | None
    first_optimal: int | None
    times_unheld: int
    steps: int
    episodes: int
    plans: int
    unlearnable: dict[tuple[str, str, str], str]
    learner: DoormaxLearner = field(repr=False, compare=False)


def learn_taxi(
    seed: int,
    *,
    max_steps: int = 3000,
    gamma: float = 0.95,
    k: int = 3,
    domain: TaxiOODomain | None = None,
    q_star: np.ndarray | None = None,
) -> TaxiLearningResult:
    """Run DOORMAX on Taxi for ``max_steps`` steps and time when its greedy policy becomes optimal.

    Episodes start from ``reset(seed=seed)`` and then the env's own random starts; the agent's ties are
    broken by ``numpy.random.default_rng(seed)``. After every step in which the model changed, the greedy
    policy of the plan (which covers all non-terminal states) is compared with the optimal action values
    of the true MDP in every non-terminal state (:meth:`TaxiOODomain.suboptimal_states`).
    ``steps_to_optimal`` is the step count after which the policy was optimal and stayed so until the end
    of the run (None if it was not optimal at the end); ``first_optimal`` is the first step it was optimal
    and ``times_unheld`` how often it stopped being optimal afterwards.
    """
    domain = domain if domain is not None else TaxiOODomain()
    q_star = q_star if q_star is not None else domain.optimal_q(gamma)
    roots = [domain.encode(i) for i in domain.non_terminal_indices()]
    rng = np.random.default_rng(seed)
    agent = DoormaxAgent(domain.description, rng=rng, gamma=gamma, k=k, extra_roots=roots)
    status = {"optimal": False, "since": None, "first": None, "unheld": 0}

    def on_step(step: int, agent: DoormaxAgent, changed: bool) -> bool:
        if not changed:
            return False
        optimal = not domain.suboptimal_states(agent.plan_for(roots[0]), q_star)
        if optimal and not status["optimal"]:
            status["since"] = step
            if status["first"] is None:
                status["first"] = step
        elif not optimal and status["optimal"]:
            status["unheld"] += 1
        status["optimal"] = optimal
        return False

    result = run_agent(domain, agent, seed=seed, max_steps=max_steps, on_step=on_step)
    return TaxiLearningResult(
        seed=seed,
        steps_to_optimal=status["since"] if status["optimal"] else None,
        first_optimal=status["first"],
        times_unheld=status["unheld"],
        steps=result.steps,
        episodes=len(result.episode_returns),
        plans=agent.n_plans,
        unlearnable=agent.learner.unlearnable,
        learner=agent.learner,
    )
