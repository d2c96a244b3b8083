"""The domain protocol: what the factoring core needs from an environment, and nothing more.

`factoring` imports no environment package. A grid layout (`minigrid_like.domain`) or a kitchen layout
(`kitchen_sim`) reaches it through the small :class:`Domain` protocol below:

- the **named state variables** of the observation and the **group** of each (agent, one group per
  key-door pair, vision cells, ... — Algorithm 2 needs them);
- the number of **primitive actions**;
- a way to **step**: the dynamics as integer tables over the reachable *latent* states
  (:class:`TransitionTable`), because every domain in the dissertation is deterministic and small enough
  to enumerate, and the learner then runs on integers (see :mod:`factoring.smdp`);
- the **observation** of a latent state: either a matrix ``obs[latent_state, variable]`` when the
  observation is a function of the latent state (global state, local view, redundant variables), or only
  :meth:`Domain.observe` with a random generator when it is not (noisy variables: the observation is
  resampled every step, and the Q-table is then keyed by the *observed* state);
- the domain's **options** (those an agent is handed when it starts in this domain) and its
  **optimal options** (handcrafted for this very domain: the upper-bound baseline).

:class:`TabularDomain` is a plain implementation from arrays, used by tests with tiny synthetic domains
and by environment packages that prefer composition to writing the protocol out by hand.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from factoring.options import Option

__all__ = ["Domain", "TabularDomain", "TransitionTable", "observation_matrix", "tabulate"]


@dataclass(frozen=True, eq=False)
class TransitionTable:
    """Deterministic dynamics over the reachable latent states ``0..n_states-1``.

    ``next_state[s, a]`` is the latent state after primitive action ``a`` in ``s``, ``reward[s, a]``
    the reward of that step and ``done[s, a]`` whether the episode ends with it (the goal was reached).
    ``initial_state`` is where every episode starts.
    """

    next_state: np.ndarray
    reward: np.ndarray
    done: np.ndarray
    initial_state: int

    def __post_init__(self) -> None:
        next_state = np.ascontiguousarray(self.next_state, dtype=np.int64)
        reward = np.ascontiguousarray(self.reward, dtype=np.float64)
        done = np.ascontiguousarray(self.done, dtype=np.bool_)
        if next_state.ndim != 2 or next_state.shape[0] == 0 or next_state.shape[1] == 0:
            raise ValueError(
                f"next_state must be a non-empty (states, actions) array, got {next_state.shape}"
            )
        if reward.shape != next_state.shape or done.shape != next_state.shape:
            raise ValueError(
                f"reward {reward.shape} and done {done.shape} must have next_state's shape {next_state.shape}"
            )
        n_states = next_state.shape[0]
        if next_state.min() < 0 or next_state.max() >= n_states:
            raise ValueError(f"next_state holds an index outside 0..{n_states - 1}")
        if not 0 <= int(self.initial_state) < n_states:
            raise ValueError(f"initial_state {self.initial_state} outside 0..{n_states - 1}")
        for name, value in (("next_state", next_state), ("reward", reward), ("done", done)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "initial_state", int(self.initial_state))

    @property
    def n_states(self) -> int:
        """Number of reachable latent states."""
        return int(self.next_state.shape[0])

    @property
    def n_actions(self) -> int:
        """Number of primitive actions."""
        return int(self.next_state.shape[1])

    def step(self, state: int, action: int) -> tuple[int, float, bool]:
        """One primitive step: ``(next_state, reward, done)``."""
        return (
            int(self.next_state[state, action]),
            float(self.reward[state, action]),
            bool(self.done[state, action]),
        )


@runtime_checkable
class Domain(Protocol):
    """What `factoring` needs from one domain (one layout of one environment suite).

    Observations are vectors whose entries are named by :attr:`variable_names`; the names, not the
    positions, are what factored options are written over, so two domains may order or extend their
    variables differently.
    """

    @property
    def variable_names(self) -> tuple[str, ...]:
        """Names of the observed state variables, in the order of an observation vector."""
        ...

    @property
    def variable_groups(self) -> Mapping[str, str]:
        """Group label of every variable (e.g. ``'agent'``, ``'red'``, ``'vision'``), for Algorithm 2."""
        ...

    @property
    def n_actions(self) -> int:
        """Number of primitive actions."""
        ...

    def transition_table(self) -> TransitionTable:
        """The dynamics over the reachable latent states."""
        ...

    def observation_table(self) -> np.ndarray | None:
        """``obs[latent_state, variable]`` when observations are a function of the latent state, else None."""
        ...

    def observe(self, state: int, rng: np.random.Generator) -> np.ndarray:
        """One observation of a latent state; ``rng`` feeds any observation noise (unused otherwise)."""
        ...

    def options(self) -> Sequence[Option]:
        """The options an agent is given when it starts learning in this domain."""
        ...

    def optimal_options(self) -> Sequence[Option]:
        """Options handcrafted to be optimal for this domain (the upper-bound baseline)."""
        ...


def observation_matrix(domain: Domain) -> np.ndarray:
    """The observation table of a domain, or a clear error if its observations are stochastic.

    The fast learner needs ``obs[latent, variable]``; domains whose observations are resampled every
    step (noisy variables) run on the observation-keyed reference learner instead.
    """
    table = domain.observation_table()
    if table is None:
        raise ValueError(
            "this domain's observations are not a function of its latent state (e.g. noisy variables); "
            "use factoring.smdp.smdp_q_learning_reference, which keys its Q-table by the observed state"
        )
    table = np.asarray(table)
    n_states = domain.transition_table().n_states
    if table.shape != (n_states, len(domain.variable_names)):
        raise ValueError(
            f"observation table has shape {table.shape}, expected ({n_states}, {len(domain.variable_names)})"
        )
    return table


@dataclass(frozen=True, eq=False)
class TabularDomain:
    """A :class:`Domain` given directly by arrays.

    ``observations`` is ``obs[latent, variable]``. For stochastic observations pass ``observe_fn``
    (called as ``observe_fn(state, rng)``) and leave ``observations`` as the noise-free part or None.
    """

    variable_names: tuple[str, ...]
    variable_groups: Mapping[str, str]
    transitions: TransitionTable
    observations: np.ndarray | None
    domain_options: tuple[Option, ...] = ()
    domain_optimal_options: tuple[Option, ...] = ()
    observe_fn: Callable[[int, np.random.Generator], np.ndarray] | None = None
    name: str = "tabular"
    extra: Mapping[str, object] = field(default_factory=dict)

    def __post_init__(self) -> None:
        names = tuple(self.variable_names)
        if len(set(names)) != len(names):
            raise ValueError(f"variable names must be unique, got {names}")
        missing = [n for n in names if n not in self.variable_groups]
        if missing:
            raise ValueError(f"variables without a group: {missing}")
        object.__setattr__(self, "variable_names", names)
        object.__setattr__(self, "variable_groups", dict(self.variable_groups))
        if self.observations is not None:
            obs = np.asarray(self.observations)
            if obs.shape != (self.transitions.n_states, len(names)):
                raise ValueError(
                    f"observations have shape {obs.shape}, expected ({self.transitions.n_states}, {len(names)})"
                )
            obs = obs.copy()
            obs.setflags(write=False)
            object.__setattr__(self, "observations", obs)
        elif self.observe_fn is None:
            raise ValueError("a TabularDomain needs observations or observe_fn")
        object.__setattr__(self, "domain_options", tuple(self.domain_options))
        object.__setattr__(self, "domain_optimal_options", tuple(self.domain_optimal_options))

    @property
    def n_actions(self) -> int:
        return self.transitions.n_actions

    def transition_table(self) -> TransitionTable:
        return self.transitions

    def observation_table(self) -> np.ndarray | None:
        return None if self.observe_fn is not None else self.observations

    def observe(self, state: int, rng: np.random.Generator) -> np.ndarray:
        if self.observe_fn is not None:
            return np.asarray(self.observe_fn(state, rng))
        assert self.observations is not None
        return self.observations[state]

    def options(self) -> Sequence[Option]:
        return self.domain_options

    def optimal_options(self) -> Sequence[Option]:
        return self.domain_optimal_options


def tabulate(
    initial_state: Hashable,
    step: Callable[[Hashable, int], tuple[Hashable, float, bool]],
    n_actions: int,
    max_states: int = 1_000_000,
) -> tuple[list[Hashable], TransitionTable]:
    """Enumerate the states reachable from ``initial_state`` under a pure ``step`` and tabulate them.

    ``step(state, action) -> (next_state, reward, done)`` must be deterministic. States are numbered in
    breadth-first order (the initial state is 0); a step that ends the episode still leads to a numbered
    state. Returns the states in index order and the :class:`TransitionTable`.
    """
    index: dict[Hashable, int] = {initial_state: 0}
    states: list[Hashable] = [initial_state]
    rows_next: list[list[int]] = []
    rows_reward: list[list[float]] = []
    rows_done: list[list[bool]] = []
    i = 0
    while i < len(states):
        nexts, rewards, dones = [], [], []
        for action in range(n_actions):
            successor, reward, done = step(states[i], action)
            if successor not in index:
                if len(states) >= max_states:
                    raise ValueError(f"more than {max_states} reachable states")
                index[successor] = len(states)
                states.append(successor)
            nexts.append(index[successor])
            rewards.append(float(reward))
            dones.append(bool(done))
        rows_next.append(nexts)
        rows_reward.append(rewards)
        rows_done.append(dones)
        i += 1
    table = TransitionTable(np.array(rows_next), np.array(rows_reward), np.array(rows_done), 0)
    return states, table
