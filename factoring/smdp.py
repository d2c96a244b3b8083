"""SMDP Q-learning over primitive actions plus options (Sutton, Precup & Singh 1999).

In state ``s`` the agent chooses among all primitive actions and the options *available* in ``s`` (the
projected state lies in the initiation set and the policy has an action there). A choice ``c`` that runs
for ``k`` primitive steps with rewards ``r_0..r_{k-1}`` and ends in ``s'`` updates

    Q(s, c) += α [R + γ^k max_{c' available in s'} Q(s', c') − Q(s, c)],    R = Σ_{i<k} γ^i r_i

with the bootstrap term dropped when the episode ended (goal reached). A primitive is the case ``k = 1``.
An option cut short by the episode cap bootstraps from where it was cut (truncation is not termination).
The Q-table is keyed by the full **observed** state, initialised to 0 — or, given ``key_variables``, by
the observed values of those variables only (the top level over a state abstraction,
:mod:`factoring.abstraction`; options still read the whole observation).

Action selection is ε-greedy over the available choices, ties among the greedy ones broken at random.
Randomness comes only from the passed Generator, drawn up front as two uniforms per decision
(``rng.random((n_episodes, max_steps, 2))``: a decision takes at least one step): ``u0 < ε`` explores,
and ``u1`` picks the index among the available choices (exploring) or among the tied greedy ones.
Choices are ordered primitives first, then options in the given order. The convention is what makes the
two implementations below give bit-identical results:

- :func:`smdp_q_learning` — the fast learner: integer latent states, precomputed option outcomes
  (:mod:`factoring.execution`), and the compiled episode loop of :mod:`factoring.episode_loop`.
- :func:`smdp_q_learning_reference` — plain Python, written directly from the equations: it keys Q by the
  observed state tuple, evaluates options on observations as it goes, and accepts observations that are
  not a function of the latent state (noisy variables; ``observation_rng`` feeds the noise).

Every option execution is logged as ``(s, o, s')``; primitive steps are not logged.
Defaults are the dissertation's (§4.3): γ = 0.9, α = 0.15, ε = 0.05, 500 episodes of at most 500 steps.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from factoring.domain import Domain, observation_matrix
from factoring.episode_loop import LatentKeys, episode_totals, execution_log, run_episodes
from factoring.execution import compiled_outcomes, dynamics, option_tables
from factoring.options import ExecutableOption, missing_variables
from factoring.smdp_config import SMDPConfig
from factoring.stops import CONTINUE, N_STOP_REASONS, StopReason, first_stop
from factoring.trajectories import Trajectories

__all__ = ["LearningResult", "SMDPConfig", "key_columns", "smdp_q_learning", "smdp_q_learning_reference"]


def key_columns(names: Sequence[str], key_variables: Sequence[str] | None) -> np.ndarray:
    """The columns of ``names`` that key the Q-table: all, or those of ``key_variables`` in ``names`` order."""
    if key_variables is None:
        return np.arange(len(names), dtype=np.int64)
    unknown = sorted(set(key_variables) - set(names))
    if unknown:
        raise ValueError(f"key variables not in the observation: {unknown}")
    wanted = set(key_variables)
    return np.array([i for i, name in enumerate(names) if name in wanted], dtype=np.int64)


@dataclass(frozen=True, eq=False)
class LearningResult:
    """What one learning run produced."""

    episode_rewards: np.ndarray
    """Undiscounted reward of every episode (the learning curve)."""
    episode_lengths: np.ndarray
    """Primitive steps of every episode."""
    trajectories: Trajectories
    """Every option execution ``(s, o, s')`` over the domain's named variables."""
    stop_counts: np.ndarray
    """``(options, len(StopReason))``: how often each option stopped for each :class:`StopReason`."""
    q_values: dict[tuple, np.ndarray]
    """Final Q-values per observed state tuple (primitives first, then options)."""

    @property
    def primitive_steps(self) -> int:
        """Total primitive steps taken (options count every step they executed)."""
        return int(self.episode_lengths.sum())

    def stuck_counts(self) -> dict[str, int]:
        """Per option name, executions ended by a stuck rule (unknown projected state or loop)."""
        names = self.trajectories.option_names
        stuck = self.stop_counts[:, [reason for reason in StopReason if reason.stuck]].sum(axis=1)
        return {name: int(n) for name, n in zip(names, stuck)}


def draw_uniforms(rng: np.random.Generator, config: SMDPConfig) -> np.ndarray:
    """The two uniforms of every possible decision, drawn up front (see the module docstring)."""
    return rng.random((config.n_episodes, config.max_steps, 2))


def smdp_q_learning(
    domain: Domain,
    options: Sequence[ExecutableOption],
    rng: np.random.Generator,
    config: SMDPConfig = SMDPConfig(),
    key_variables: Sequence[str] | None = None,
) -> LearningResult:
    """Learn in ``domain`` with its primitives plus ``options`` (the fast learner; see the module docstring).

    Needs observations that are a function of the latent state (``domain.observation_table()``). The
    Q-table is keyed by ``key_variables`` (default: every variable); ``q_values`` by their values.
    """
    table = domain.transition_table()
    observations = observation_matrix(domain)
    names = tuple(domain.variable_names)
    compiled, outcomes = compiled_outcomes(options, names, observations, table, config.gamma)
    keyed = observations if key_variables is None else observations[:, key_columns(names, key_variables)]
    unique_obs, obs_index = np.unique(keyed, axis=0, return_inverse=True)
    obs_index = np.ascontiguousarray(obs_index.reshape(-1), dtype=np.int64)
    q = np.zeros((unique_obs.shape[0], table.n_actions + compiled.n_options), dtype=np.float64)
    totals = episode_totals(config.n_episodes, compiled.n_options)
    log = execution_log(config.n_episodes * config.max_steps)
    _, n_log = run_episodes(
        dynamics(table),
        option_tables(compiled, outcomes),
        config.loop_settings(),
        draw_uniforms(rng, config),
        LatentKeys(obs_index),
        q,
        totals,
        log,
    )
    observed = observations.astype(np.float64)
    trajectories = Trajectories(
        names, compiled.names, observed[log.start[:n_log]], log.option[:n_log], observed[log.end[:n_log]]
    )
    q_values = {tuple(unique_obs[i].tolist()): q[i].copy() for i in np.unique(obs_index)}
    return LearningResult(totals.rewards, totals.lengths, trajectories, totals.stops, q_values)


def smdp_q_learning_reference(
    domain: Domain,
    options: Sequence[ExecutableOption],
    rng: np.random.Generator,
    config: SMDPConfig = SMDPConfig(),
    observation_rng: np.random.Generator | None = None,
) -> LearningResult:
    """Plain-Python SMDP Q-learning keyed by observed state tuples (see the module docstring).

    Gives the same result as :func:`smdp_q_learning` on domains with deterministic observations, and also
    runs where ``domain.observe(s, observation_rng)`` is stochastic.
    """
    table = domain.transition_table()
    names = tuple(domain.variable_names)
    n_actions = table.n_actions
    n_options = len(options)
    if observation_rng is None:
        if domain.observation_table() is None:
            raise ValueError("this domain's observations are stochastic: pass observation_rng")
        observation_rng = np.random.default_rng(0)  # never drawn from: observations are deterministic
    position = {name: i for i, name in enumerate(names)}
    readers = []  # per option: (set index, policy index) or None when not executable here
    for option in options:
        if missing_variables(option, names):
            readers.append(None)
        else:
            readers.append(
                (
                    [position[v] for v in option.set_variables],
                    [position[v] for v in option.policy_variables],
                )
            )

    def observe(state: int) -> tuple:
        return tuple(np.asarray(domain.observe(state, observation_rng), dtype=np.float64).tolist())

    def policy_action(o: int, obs: tuple) -> int | None:
        reader = readers[o]
        if reader is None:
            return None
        return options[o].policy.get(tuple(obs[i] for i in reader[1]))

    def in_set(o: int, obs: tuple, which: frozenset) -> bool:
        reader = readers[o]
        return reader is not None and tuple(obs[i] for i in reader[0]) in which

    def available(obs: tuple) -> list[int]:
        found = list(range(n_actions))
        for o in range(n_options):
            if in_set(o, obs, options[o].initiation_set) and policy_action(o, obs) is not None:
                found.append(n_actions + o)
        return found

    q: dict[tuple, np.ndarray] = {}

    def q_row(obs: tuple) -> np.ndarray:
        if obs not in q:
            q[obs] = np.zeros(n_actions + n_options)
        return q[obs]

    uniforms = draw_uniforms(rng, config)
    rewards = np.zeros(config.n_episodes)
    lengths = np.zeros(config.n_episodes, dtype=np.int64)
    stops = np.zeros((n_options, N_STOP_REASONS), dtype=np.int64)
    log_start: list[tuple] = []
    log_option: list[int] = []
    log_end: list[tuple] = []
    for episode in range(config.n_episodes):
        s = table.initial_state
        obs = observe(s)
        t = 0
        decision = 0
        total = 0.0
        while t < config.max_steps:
            choices = available(obs)
            values = q_row(obs)
            u0, u1 = uniforms[episode, decision]
            decision += 1
            if u0 < config.epsilon:
                c = choices[min(int(u1 * len(choices)), len(choices) - 1)]
            else:
                best = max(values[i] for i in choices)
                ties = [i for i in choices if values[i] == best]
                c = ties[min(int(u1 * len(ties)), len(ties) - 1)]
            remaining = config.max_steps - t
            if c < n_actions:
                s2, r, ended = table.step(s, c)
                obs2 = observe(s2)
                ret, plain, g, k = r, r, 1.0 * config.gamma, 1
            else:
                o = c - n_actions
                visited = {s}
                s2, obs2 = s, obs
                ret, plain, g, k = 0.0, 0.0, 1.0, 0
                while True:
                    a = policy_action(o, obs2)
                    assert a is not None
                    s2, r, ended = table.step(s2, a)
                    obs2 = observe(s2)
                    ret += g * r
                    plain += r
                    g *= config.gamma
                    k += 1
                    why = first_stop(
                        ended,
                        in_set(o, obs2, options[o].termination_set),
                        k == remaining,
                        policy_action(o, obs2) is not None,
                        s2 in visited,
                    )
                    if why != CONTINUE:
                        break
                    visited.add(s2)
                stops[o, why] += 1
                log_start.append(obs)
                log_option.append(o)
                log_end.append(obs2)
            if ended:
                target = ret
            else:
                after = q_row(obs2)
                target = ret + g * max(after[i] for i in available(obs2))
            values[c] += config.alpha * (target - values[c])
            total += plain
            t += k
            s, obs = s2, obs2
            if ended:
                break
        rewards[episode] = total
        lengths[episode] = t
    width = len(names)
    trajectories = Trajectories(
        names,
        tuple(o.name for o in options),
        np.array(log_start, dtype=np.float64).reshape(-1, width),
        np.array(log_option, dtype=np.int64),
        np.array(log_end, dtype=np.float64).reshape(-1, width),
    )
    return LearningResult(rewards, lengths, trajectories, stops, q)
