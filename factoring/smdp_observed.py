"""Fast SMDP Q-learning keyed by the *observed* state, for observations with noisy variables (§4.5).

:func:`factoring.smdp.smdp_q_learning_reference` is the definition of SMDP Q-learning over observed
states: its Q-table is keyed by the full observation, so a domain whose observation carries
variables redrawn at every step (the noisy variables of §4.5) gets a new Q-row almost every step. It is
plain Python, and a 500-episode run of 1000-step episodes holds half a million observation tuples in a
dict — too slow and too big for ten seeds of five noise levels. :func:`smdp_q_learning_observed` computes
the *same* learning run (bit-identical rewards, lengths, stop counts, logs and Q-values; the tests check
it) with a numba kernel:

- The observation must split into a **deterministic part**, a function of the latent state given as a
  table ``deterministic_table[latent, variable]``, followed by a **noise part** drawn from the observation
  generator (:class:`NoisyDomain`). Options must read only deterministic variables (every option of the
  grid suite does: a policy cannot be keyed by values that never repeat); then where an option is
  available, what it does and where it stops depend on the latent state only, and its executions are
  precomputed as in the fast learner (:mod:`factoring.execution`).
- The Q-table is a hash table keyed by ``(deterministic row, noise values)``: the deterministic part by
  its index among the distinct rows of the table, the noise part by the exact bit patterns of its float64
  values (with ``-0.0`` folded onto ``0.0``, since Python's tuples treat them as equal). Keys are compared
  in full, so a hash collision never merges two observations (:class:`~factoring.episode_loop.ObservedKeys`;
  this module grows it between blocks of episodes).
- The noise is drawn in blocks from ``observation_rng`` with ``domain.noise_block(rng, rows)``, which must
  give the same values as ``rows`` successive draws of ``domain.observe`` (numpy Generators do: a block of
  normals is the same stream as the draws one row at a time). The reference learner draws one observation
  at every episode start and after every primitive step (inside options too); this learner uses the same
  rows in the same order. It draws whole episodes' worth ahead, so afterwards ``observation_rng`` has
  advanced further than the reference would leave it: give every learning run its own generator.

The random-number convention for action selection is the one of :mod:`factoring.smdp`: two uniforms per
decision drawn up front as ``rng.random((n_episodes, max_steps, 2))``, and the episode loop is the one
the latent-state learner runs (:mod:`factoring.episode_loop`), keyed by that hash table.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from factoring.domain import Domain, TransitionTable
from factoring.episode_loop import ObservedKeys, episode_totals, execution_log, rehash, run_episodes
from factoring.execution import (
    CompiledOptions,
    OptionOutcomes,
    compiled_outcomes,
    dynamics,
    option_tables,
)
from factoring.options import ExecutableOption
from factoring.smdp import LearningResult, SMDPConfig, draw_uniforms, key_columns
from factoring.trajectories import Trajectories

__all__ = ["NoisyDomain", "NoisyOptionError", "ObservedQTable", "smdp_q_learning_observed"]


@runtime_checkable
class NoisyDomain(Domain, Protocol):
    """A :class:`~factoring.domain.Domain` whose observation is a deterministic part plus fresh noise.

    ``variable_names`` must be ``deterministic_names`` followed by the noise variables, and
    ``observe(s, rng)`` must equal ``deterministic_table[s]`` followed by one row of
    ``noise_block(rng, 1)``; successive blocks continue one stream, so ``noise_block(rng, a)`` then
    ``noise_block(rng, b)`` equals ``noise_block(rng, a + b)``.
    """

    @property
    def deterministic_names(self) -> tuple[str, ...]:
        """Names of the variables that are a function of the latent state (the leading columns)."""
        ...

    @property
    def deterministic_table(self) -> np.ndarray:
        """``obs[latent, deterministic variable]``."""
        ...

    def noise_block(self, rng: np.random.Generator, rows: int) -> np.ndarray:
        """``rows`` successive draws of the noise variables, shape ``(rows, n_noise)``, float64."""
        ...


class NoisyOptionError(ValueError):
    """An option reads a noisy variable; only the reference learner evaluates such options."""


class ObservedQTable(Mapping):
    """The final Q-values per observed state tuple, built into tuples only when read.

    A noisy run has about one row per step, so turning every row into a Python tuple up front would cost
    more than the run; lookups and iteration build the dict on first use.
    """

    def __init__(self, det_rows: np.ndarray, key_det: np.ndarray, key_bits: np.ndarray, q: np.ndarray):
        self._det_rows = det_rows
        self._key_det = key_det
        self._key_bits = key_bits
        self._q = q
        self._dict: dict[tuple, np.ndarray] | None = None

    def _built(self) -> dict[tuple, np.ndarray]:
        if self._dict is None:
            det = self._det_rows[self._key_det].tolist()
            noise = self._key_bits.view(np.float64).tolist()
            self._dict = {tuple(d + n): self._q[i] for i, (d, n) in enumerate(zip(det, noise))}
        return self._dict

    def __getitem__(self, key: tuple) -> np.ndarray:
        return self._built()[tuple(key)]

    def __iter__(self) -> Iterator[tuple]:
        return iter(self._built())

    def __len__(self) -> int:
        return int(self._q.shape[0])


def _noise_bits(block: np.ndarray, rows: int, n_noise: int) -> np.ndarray:
    values = np.ascontiguousarray(np.asarray(block, dtype=np.float64).reshape(rows, n_noise))
    if np.isnan(values).any():
        raise ValueError("noise_block returned NaN: observations with NaN cannot key a Q-table")
    return (values + 0.0).view(np.int64)  # + 0.0 folds -0.0 onto 0.0


PRESIZED_ROWS = 1 << 20
"""Q-rows reserved up front (at most the run's bound, ``episodes x (max_steps + 1)``): a run that keys a new
row at nearly every step (noise) then never grows and rehashes its table — measured as a fifth of a noisy
paper-preset unit — while a run with a huge bound still starts small and grows by blocks."""


def _initial_capacity(n_episodes: int, per_episode: int, episodes_per_block: int) -> int:
    """Room for the first block, or for every row the run can key if that is at most :data:`PRESIZED_ROWS`."""
    bound = n_episodes * per_episode
    return bound if bound <= PRESIZED_ROWS else min(n_episodes, episodes_per_block) * per_episode


def _table_size(capacity: int) -> int:
    return 1 << max(4, int(2 * capacity - 1).bit_length())


def _empty_keys(det_row: np.ndarray, n_noise: int, capacity: int) -> ObservedKeys:
    """A hash table with room for ``capacity`` Q-rows and no noise block yet."""
    return ObservedKeys(
        det_row,
        np.zeros((0, n_noise), dtype=np.int64),
        np.full(_table_size(capacity), -1, dtype=np.int64),
        np.zeros(capacity, dtype=np.int64),
        np.zeros((capacity, n_noise), dtype=np.int64),
        np.zeros(1, dtype=np.int64),
    )


def _grown(keys: ObservedKeys, q: np.ndarray, capacity: int) -> tuple[ObservedKeys, np.ndarray]:
    """The hash table and Q-table with room for ``capacity`` rows: rows in use kept, slots rebuilt."""
    used = int(keys.n_rows[0])
    grown = _empty_keys(keys.det_row, keys.key_bits.shape[1], capacity)
    grown = grown._replace(bits=keys.bits, n_rows=keys.n_rows)
    grown.key_det[:used] = keys.key_det[:used]
    grown.key_bits[:used] = keys.key_bits[:used]
    rehash(grown)
    q_grown = np.zeros((capacity, q.shape[1]), dtype=np.float64)
    q_grown[:used] = q[:used]
    return grown, q_grown


def _compiled(
    domain: NoisyDomain, options: Sequence[ExecutableOption], table: TransitionTable, gamma: float
) -> tuple[CompiledOptions, OptionOutcomes]:
    """The options compiled on the deterministic table, refused if one reads a noisy variable."""
    names = tuple(domain.variable_names)
    det_names = tuple(domain.deterministic_names)
    if names[: len(det_names)] != det_names:
        raise ValueError("variable_names must start with deterministic_names (the noise comes last)")
    noise_names = frozenset(names[len(det_names) :])
    det_table = np.asarray(domain.deterministic_table)
    if det_table.shape != (table.n_states, len(det_names)):
        raise ValueError(
            f"deterministic table has shape {det_table.shape}, expected ({table.n_states}, {len(det_names)})"
        )
    for option in options:
        noisy = sorted((set(option.set_variables) | set(option.policy_variables)) & noise_names)
        if noisy:
            raise NoisyOptionError(
                f"option {option.name!r} reads noisy variables {noisy}; use smdp_q_learning_reference"
            )
    return compiled_outcomes(options, det_names, det_table, table, gamma)


def smdp_q_learning_observed(
    domain: NoisyDomain,
    options: Sequence[ExecutableOption],
    rng: np.random.Generator,
    config: SMDPConfig = SMDPConfig(),
    *,
    observation_rng: np.random.Generator,
    episodes_per_block: int = 64,
    key_variables: Sequence[str] | None = None,
) -> LearningResult:
    """SMDP Q-learning keyed by the observed state; the same run as the reference learner, fast.

    ``rng`` drives action selection, ``observation_rng`` the noise (see the module docstring; required,
    unlike the reference learner's, since every domain here has noise); noise is drawn
    ``episodes_per_block`` episodes' worth at a time. Raises :class:`NoisyOptionError` if an option reads
    a noisy variable. ``key_variables`` (default: every variable) restricts the deterministic part of the
    Q-table's key to those variables; every noisy variable of the domain stays in the key (abstract them
    away in the domain, :class:`factoring.abstraction.AbstractedDomain`).
    """
    if episodes_per_block < 1:
        raise ValueError(f"episodes_per_block must be >= 1, got {episodes_per_block}")
    table = domain.transition_table()
    compiled, outcomes = _compiled(domain, options, table, config.gamma)
    tables = option_tables(compiled, outcomes)
    names = tuple(domain.variable_names)
    n_noise = len(names) - len(domain.deterministic_names)
    det_table = np.asarray(domain.deterministic_table)
    keyed = det_table
    if key_variables is not None:
        noise_names = set(names[len(domain.deterministic_names) :])
        if not noise_names <= set(key_variables):
            raise ValueError(
                f"every noisy variable keys the Q-table; missing {sorted(noise_names - set(key_variables))}"
            )
        det_names = tuple(domain.deterministic_names)
        keyed = det_table[:, key_columns(det_names, [n for n in key_variables if n not in noise_names])]
    det_rows, det_index = np.unique(keyed, axis=0, return_inverse=True)
    det_float = det_table.astype(np.float64)
    uniforms = draw_uniforms(rng, config)
    settings = config.loop_settings()

    per_episode = config.max_steps + 1  # observations one episode can draw (and Q-rows it can add)
    capacity = _initial_capacity(config.n_episodes, per_episode, episodes_per_block)
    keys = _empty_keys(np.ascontiguousarray(det_index.reshape(-1), dtype=np.int64), n_noise, capacity)
    q = np.zeros((capacity, table.n_actions + compiled.n_options), dtype=np.float64)
    totals = episode_totals(config.n_episodes, compiled.n_options)
    starts, chosen, ends = [], [], []
    episode = 0
    while episode < config.n_episodes:
        last = min(config.n_episodes, episode + episodes_per_block)
        needed = (last - episode) * per_episode
        if int(keys.n_rows[0]) + needed > capacity:
            capacity = max(2 * capacity, int(keys.n_rows[0]) + needed)
            keys, q = _grown(keys, q, capacity)
        fresh = needed - keys.bits.shape[0]  # the rows left over from the last block come first
        if fresh > 0:
            drawn = _noise_bits(domain.noise_block(observation_rng, fresh), fresh, n_noise)
            keys = keys._replace(bits=np.ascontiguousarray(np.vstack([keys.bits, drawn])))
        log = execution_log((last - episode) * config.max_steps)
        block = totals._replace(rewards=totals.rewards[episode:last], lengths=totals.lengths[episode:last])
        drawn_rows, n_log = run_episodes(
            dynamics(table), tables, settings, uniforms[episode:last], keys, q, block, log
        )
        noise = keys.bits.view(np.float64)
        starts.append(np.hstack([det_float[log.start[:n_log]], noise[log.start_position[:n_log]]]))
        ends.append(np.hstack([det_float[log.end[:n_log]], noise[log.end_position[:n_log]]]))
        chosen.append(log.option[:n_log].copy())
        keys = keys._replace(bits=keys.bits[drawn_rows:])
        episode = last
    used = int(keys.n_rows[0])
    width = len(names)
    trajectories = Trajectories(
        names,
        compiled.names,
        np.vstack(starts).reshape(-1, width),
        np.concatenate(chosen),
        np.vstack(ends).reshape(-1, width),
    )
    q_values = ObservedQTable(
        det_rows.astype(np.float64), keys.key_det[:used], keys.key_bits[:used], q[:used]
    )
    return LearningResult(
        totals.rewards,
        totals.lengths,
        trajectories,
        totals.stops,
        q_values,  # type: ignore[arg-type]
    )
