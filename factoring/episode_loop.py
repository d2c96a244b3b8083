"""The episode loop of SMDP Q-learning, compiled once for both fast learners.

:func:`factoring.smdp.smdp_q_learning` keys its Q-table by the observation of the latent state, and
:func:`factoring.smdp_observed.smdp_q_learning_observed` by the observed state, a deterministic part plus
noise redrawn at every step. Everything else is the same — the ε-greedy choice, an option executed from
its precomputed outcome, the update, the episode cap and the log of option executions — so it is
written once, in :func:`run_episodes`. The learners differ only in how a state finds its Q-row:

- :class:`LatentKeys`: the row of each latent state, fixed;
- :class:`ObservedKeys`: a hash table over ``(deterministic row, noise bits)`` that adds a zero row for
  every observation not seen before.

The loop asks ``row_of(keys, state, position)``, where ``position`` numbers the observations the run
draws, one at every episode start and one after every primitive step (inside options too); the latent
keys ignore it, the observed keys read that row of the noise block. numba compiles the loop once per key
type, choosing the keying by the type of ``keys`` (``@overload``), so neither learner pays for the other.

Both keyings live here, next to the loop, because numba's on-disk cache keys a compiled function by its
own source file only: editing a function it calls from another module would not invalidate its cache.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit
from numba.extending import overload

from factoring.stops import LOOP, N_STOP_REASONS, TRUNCATED, UNKNOWN_STATE

__all__ = [
    "EpisodeTotals",
    "ExecutionLog",
    "LatentKeys",
    "LoopSettings",
    "ObservedKeys",
    "episode_totals",
    "execution_log",
    "rehash",
    "row_of",
    "run_episodes",
]

PRIMITIVE = -1
"""The stop reason :func:`_execute` returns for a primitive action (it is not an option execution)."""


class LoopSettings(NamedTuple):
    """The hyperparameters the loop reads (see :class:`factoring.smdp.SMDPConfig`)."""

    gamma: float
    alpha: float
    epsilon: float
    max_steps: int


class EpisodeTotals(NamedTuple):
    """Filled by the loop: per episode its reward and length, per option how often each rule stopped it."""

    rewards: np.ndarray  # (episodes,) float64, undiscounted
    lengths: np.ndarray  # (episodes,) int64, primitive steps
    stops: np.ndarray  # (options, N_STOP_REASONS) int64, added to


class ExecutionLog(NamedTuple):
    """Filled by the loop: every option execution ``(s, o, s')``, with the positions of the observations
    of ``s`` and ``s'`` (see the module docstring)."""

    start: np.ndarray
    start_position: np.ndarray
    option: np.ndarray
    end: np.ndarray
    end_position: np.ndarray


def episode_totals(n_episodes: int, n_options: int) -> EpisodeTotals:
    """Zeroed totals for ``n_episodes`` episodes and ``n_options`` options."""
    return EpisodeTotals(
        np.zeros(n_episodes, dtype=np.float64),
        np.zeros(n_episodes, dtype=np.int64),
        np.zeros((n_options, N_STOP_REASONS), dtype=np.int64),
    )


def execution_log(capacity: int) -> ExecutionLog:
    """An empty log with room for ``capacity`` executions (at most one per decision, so per step)."""
    return ExecutionLog(*(np.empty(capacity, dtype=np.int64) for _ in ExecutionLog._fields))


# -- how a state finds its Q-row -----------------------------------------------------------------------


class LatentKeys(NamedTuple):
    """Q-rows fixed per latent state: ``row[s]`` (states with equal observations share a row)."""

    row: np.ndarray  # (S,) int64


class ObservedKeys(NamedTuple):
    """A growing Q-table keyed by the full observation: open addressing over ``slots``.

    The deterministic part of the observation of latent state ``s`` is row ``det_row[s]`` among the
    distinct deterministic rows; the noise of the observation at position ``p`` is ``bits[p]`` (float64
    bit patterns). Row ``r`` of the Q-table belongs to ``(key_det[r], key_bits[r])``; ``n_rows[0]`` rows
    are in use, and ``slots`` (a power of two long, ``-1`` where free) maps a hash to a row.
    """

    det_row: np.ndarray  # (S,) int64
    bits: np.ndarray  # (positions, n_noise) int64
    slots: np.ndarray  # (2^m,) int64
    key_det: np.ndarray  # (capacity,) int64
    key_bits: np.ndarray  # (capacity, n_noise) int64
    n_rows: np.ndarray  # (1,) int64


def row_of(keys, state, position):  # pragma: no cover - only the compiled overloads below are called
    """The Q-row of ``state`` observed at ``position``; implemented per key type for compiled callers."""
    raise TypeError(
        f"row_of is called from compiled code only, with LatentKeys or ObservedKeys, not {keys!r}"
    )


@overload(row_of)
def _row_of_latent(keys, state, position):
    if getattr(keys, "instance_class", None) is LatentKeys:
        return lambda keys, state, position: keys.row[state]
    return None


@overload(row_of)
def _row_of_observed(keys, state, position):
    if getattr(keys, "instance_class", None) is ObservedKeys:

        def impl(keys, state, position):  # pragma: no cover - compiled
            return _observed_row(keys, keys.det_row[state], position)

        return impl
    return None


@njit(cache=True)
def _hash(det, bits, p):  # pragma: no cover - compiled
    h = det * 2654435761 + 40503
    for j in range(bits.shape[1]):
        h = (h ^ bits[p, j]) * 1099511628211
    return h ^ (h >> 29)


@njit(cache=True)
def _observed_row(keys, det, p):  # pragma: no cover - compiled
    """The Q-row of observation ``(det, bits[p])``; a new zero row if it was never seen."""
    slots, key_det, key_bits, bits, n_rows = keys.slots, keys.key_det, keys.key_bits, keys.bits, keys.n_rows
    mask = slots.shape[0] - 1
    i = _hash(det, bits, p) & mask
    width = bits.shape[1]
    while True:
        r = slots[i]
        if r < 0:
            r = n_rows[0]
            n_rows[0] = r + 1
            slots[i] = r
            key_det[r] = det
            for j in range(width):
                key_bits[r, j] = bits[p, j]
            return r
        if key_det[r] == det:
            same = True
            for j in range(width):
                if key_bits[r, j] != bits[p, j]:
                    same = False
                    break
            if same:
                return r
        i = (i + 1) & mask


@njit(cache=True)
def rehash(keys):  # pragma: no cover - compiled
    """Enter the ``n_rows[0]`` keys in use into empty ``slots`` (after the Q-table has grown)."""
    slots, key_det, key_bits = keys.slots, keys.key_det, keys.key_bits
    mask = slots.shape[0] - 1
    for r in range(keys.n_rows[0]):
        i = _hash(key_det[r], key_bits, r) & mask
        while slots[i] >= 0:
            i = (i + 1) & mask
        slots[i] = r


# -- the loop ------------------------------------------------------------------------------------------


@njit(cache=True)
def _choose(q, row, available, s, n_actions, choices, ties, u0, u1, epsilon):  # pragma: no cover
    """ε-greedy over the primitives and the options initiable in ``s``; ties broken by ``u1``."""
    n = 0
    for a in range(n_actions):
        choices[n] = a
        n += 1
    for o in range(available.shape[0]):
        if available[o, s]:
            choices[n] = n_actions + o
            n += 1
    if u0 < epsilon:
        return choices[min(int(u1 * n), n - 1)]
    best = -np.inf
    n_ties = 0
    for i in range(n):
        value = q[row, choices[i]]
        if value > best:
            best = value
            ties[0] = choices[i]
            n_ties = 1
        elif value == best:
            ties[n_ties] = choices[i]
            n_ties += 1
    return ties[min(int(u1 * n_ties), n_ties - 1)]


@njit(cache=True)
def _execute(c, s, remaining, dynamics, options, gamma):  # pragma: no cover
    """Run choice ``c`` from ``s`` with ``remaining`` steps left in the episode.

    Returns ``(end state, discounted return, γ^k, plain reward sum, k, episode ended, stop reason)``;
    the stop reason is ``PRIMITIVE`` for a primitive action. Options use their precomputed outcome unless
    the episode cap cuts them, in which case their first ``remaining`` steps are replayed.
    """
    next_state, reward = dynamics.next_state, dynamics.reward
    n_actions = next_state.shape[1]
    if c < n_actions:
        return next_state[s, c], reward[s, c], 1.0 * gamma, reward[s, c], 1, dynamics.done[s, c], PRIMITIVE
    o = c - n_actions
    k = options.length[o, s]
    if k <= remaining:
        why = options.reason[o, s]
        if k == remaining and (why == UNKNOWN_STATE or why == LOOP):
            why = TRUNCATED  # stuck exactly at the cap: the cap's rule comes first
        return (
            options.end[o, s],
            options.discounted_return[o, s],
            options.discount[o, s],
            options.reward_sum[o, s],
            k,
            options.done[o, s],
            why,
        )
    s2 = s
    ret = 0.0
    g = 1.0
    plain = 0.0
    for _ in range(remaining):
        a = options.action[o, s2]
        r = reward[s2, a]
        ret += g * r
        plain += r
        g *= gamma
        s2 = next_state[s2, a]
    return s2, ret, g, plain, remaining, False, TRUNCATED


@njit(cache=True)
def _best_value(q, row, available, s, n_actions):  # pragma: no cover
    """max over the primitives and the options initiable in ``s`` of ``q[row, ·]``."""
    best = -np.inf
    for a in range(n_actions):
        best = max(best, q[row, a])
    for o in range(available.shape[0]):
        if available[o, s] and q[row, n_actions + o] > best:
            best = q[row, n_actions + o]
    return best


@njit(cache=True)
def run_episodes(dynamics, options, settings, uniforms, keys, q, totals, log):  # pragma: no cover
    """Learn for ``uniforms.shape[0]`` episodes from ``dynamics.initial_state``, updating ``q`` in place.

    ``dynamics`` and ``options`` are :class:`factoring.execution.Dynamics` and
    :class:`factoring.execution.OptionTables`; ``uniforms[episode, decision]`` are the two uniforms of
    each decision (see :mod:`factoring.smdp`); ``keys`` finds a state's row of ``q``. Fills ``totals``
    (indexed by episode from 0) and ``log``; returns ``(observations drawn, executions logged)``.
    """
    n_actions = dynamics.next_state.shape[1]
    n_options = options.available.shape[0]
    choices = np.empty(n_actions + n_options, dtype=np.int64)
    ties = np.empty(n_actions + n_options, dtype=np.int64)
    n_log = 0
    position = 0  # of the next observation to draw
    for episode in range(uniforms.shape[0]):
        s = dynamics.initial_state
        at = position
        position += 1
        row = row_of(keys, s, at)
        t = 0
        decision = 0
        total = 0.0
        while t < settings.max_steps:
            u0 = uniforms[episode, decision, 0]
            u1 = uniforms[episode, decision, 1]
            decision += 1
            c = _choose(q, row, options.available, s, n_actions, choices, ties, u0, u1, settings.epsilon)
            s2, ret, g, plain, k, ended, why = _execute(
                c, s, settings.max_steps - t, dynamics, options, settings.gamma
            )
            at2 = position + k - 1  # one observation per primitive step; the last is where it ended
            position += k
            if c >= n_actions:
                o = c - n_actions
                totals.stops[o, why] += 1
                log.start[n_log] = s
                log.start_position[n_log] = at
                log.option[n_log] = o
                log.end[n_log] = s2
                log.end_position[n_log] = at2
                n_log += 1
            row2 = row
            if ended:
                target = ret
            else:
                row2 = row_of(keys, s2, at2)
                target = ret + g * _best_value(q, row2, options.available, s2, n_actions)
            q[row, c] += settings.alpha * (target - q[row, c])
            total += plain
            t += k
            s = s2
            row = row2
            at = at2
            if ended:
                break
        totals.rewards[episode] = total
        totals.lengths[episode] = t
    return position, n_log
