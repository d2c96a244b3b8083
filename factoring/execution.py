"""Running options in a domain: where each option is available, what it does, and why it stops.

The learner runs on integer latent states. :func:`compile_options` evaluates, once per domain, every
option on every latent state's observation — by variable *name* — giving three tables:

- ``available[o, s]``: the projected state lies in the initiation set **and** the policy has an action
  there (an option whose policy is undefined at ``s`` cannot start there);
- ``action[o, s]``: the policy's action, or ``-1`` where it has none;
- ``terminates[o, s]``: the projected state lies in the termination set.

An option not executable in the domain (its φ or its policy names a variable the domain lacks) is kept as
a column that is never available, so option indices stay stable across domains.

An execution from ``s`` applies ``action`` step by step and stops at the first rule of
:mod:`factoring.stops` that holds (episode end, termination set, step cap, no action for the projected
state, revisited latent state); the step cap belongs to the learner's episode, so the outcomes cached here
never stop for it.

Because all of this is deterministic, :func:`option_outcomes` precomputes, per ``(option, state)``, the end
state, length ``k``, discounted return ``Σ γ^i r_i``, ``γ^k``, undiscounted reward and stop reason — the
learner then executes an option in O(1) unless the episode cap cuts it short. :class:`Dynamics` and
:class:`OptionTables` hand these arrays to the compiled learners as two named groups.
"""

from __future__ import annotations

from collections import OrderedDict, namedtuple
from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import NamedTuple

import numpy as np
from numba import njit

from factoring.domain import Domain, TransitionTable
from factoring.options import ExecutableOption, missing_variables
from factoring.stops import CONTINUE, StopReason, first_stop

__all__ = [
    "OUTCOME_FIELDS",
    "CompiledOptions",
    "Dynamics",
    "OptionOutcomes",
    "OptionTables",
    "StopReason",
    "compile_options",
    "compiled_options",
    "compiled_outcomes",
    "dynamics",
    "initiable_nowhere",
    "option_outcomes",
    "option_tables",
]
# StopReason lives in factoring.stops; it is re-exported here for callers that import it with the tables.


@dataclass(frozen=True, eq=False)
class CompiledOptions:
    """Options evaluated on every latent state of one domain (see the module docstring)."""

    names: tuple[str, ...]
    available: np.ndarray  # (O, S) bool
    action: np.ndarray  # (O, S) int64, -1 where the policy has no action
    terminates: np.ndarray  # (O, S) bool
    missing: dict[str, tuple[str, ...]]  # option name -> variables the domain lacks (not executable)

    @property
    def n_options(self) -> int:
        return len(self.names)


def _positions(names: Sequence[str], variable_names: Sequence[str]) -> list[int]:
    where = {name: i for i, name in enumerate(variable_names)}
    return [where[name] for name in names]


def compile_options(
    options: Sequence[ExecutableOption], variable_names: Sequence[str], observations: np.ndarray
) -> CompiledOptions:
    """Evaluate options on the observation ``observations[s]`` of every latent state, by variable name."""
    n_states = observations.shape[0]
    n_options = len(options)
    available = np.zeros((n_options, n_states), dtype=np.bool_)
    action = np.full((n_options, n_states), -1, dtype=np.int64)
    terminates = np.zeros((n_options, n_states), dtype=np.bool_)
    missing: dict[str, tuple[str, ...]] = {}
    rows = observations.tolist()
    for o, option in enumerate(options):
        absent = missing_variables(option, variable_names)
        if absent:
            missing[option.name] = absent
            continue
        set_index = _positions(option.set_variables, variable_names)
        policy_index = _positions(option.policy_variables, variable_names)
        initiation, termination, policy = option.initiation_set, option.termination_set, option.policy
        for s, row in enumerate(rows):
            key = tuple(row[i] for i in set_index)
            terminates[o, s] = key in termination
            chosen = policy.get(tuple(row[i] for i in policy_index), -1)
            action[o, s] = chosen
            available[o, s] = chosen >= 0 and key in initiation
    return CompiledOptions(
        names=tuple(o.name for o in options),
        available=available,
        action=action,
        terminates=terminates,
        missing=missing,
    )


@dataclass(frozen=True, eq=False)
class OptionOutcomes:
    """The deterministic result of starting each option in each latent state (where it is available).

    All arrays are ``(O, S)``; entries where the option is not available are meaningless (length 0).
    """

    end: np.ndarray  # int64 latent state where the execution stopped
    length: np.ndarray  # int64 number of primitive steps k
    discounted_return: np.ndarray  # float64 Σ_{i<k} γ^i r_i
    discount: np.ndarray  # float64 γ^k, computed by repeated multiplication
    reward_sum: np.ndarray  # float64 Σ r_i (for the episode's undiscounted reward)
    done: np.ndarray  # bool: the episode ended during the execution
    reason: np.ndarray  # int64 StopReason (TRUNCATED never appears: no cap here)


class Dynamics(NamedTuple):
    """A :class:`TransitionTable`'s arrays as the compiled kernels take them (numba reads named tuples)."""

    next_state: np.ndarray  # (S, A) int64
    reward: np.ndarray  # (S, A) float64
    done: np.ndarray  # (S, A) bool
    initial_state: int


def dynamics(table: TransitionTable) -> Dynamics:
    """The kernels' view of ``table`` (the same arrays, not copies)."""
    return Dynamics(table.next_state, table.reward, table.done, table.initial_state)


OUTCOME_FIELDS = tuple(f.name for f in fields(OptionOutcomes))
"""The :class:`OptionOutcomes` arrays, in their order (what :class:`OptionTables` carries after the two
:class:`CompiledOptions` tables)."""

OptionTables = namedtuple("OptionTables", ("available", "action", *OUTCOME_FIELDS))  # type: ignore[misc]
OptionTables.__doc__ = """What the compiled learners read about a domain's options, all ``(O, S)``: the
:class:`CompiledOptions` tables the choice needs (``available``, ``action``), then every
:class:`OptionOutcomes` array under its own name. The fields are derived from :class:`OptionOutcomes`, so
an outcome added there reaches the learners without a second list; numba reads it as any named tuple."""


def option_tables(compiled: CompiledOptions, outcomes: OptionOutcomes) -> OptionTables:
    """The learners' view of compiled options and their outcomes (the same arrays, not copies)."""
    return OptionTables(compiled.available, compiled.action, *(getattr(outcomes, f) for f in OUTCOME_FIELDS))


@njit(cache=True)
def _outcomes_kernel(dynamics, available, action, terminates, gamma):  # pragma: no cover
    next_state, reward, done = dynamics.next_state, dynamics.reward, dynamics.done
    n_options, n_states = available.shape
    end = np.zeros((n_options, n_states), dtype=np.int64)
    length = np.zeros((n_options, n_states), dtype=np.int64)
    ret = np.zeros((n_options, n_states), dtype=np.float64)
    disc = np.ones((n_options, n_states), dtype=np.float64)
    rsum = np.zeros((n_options, n_states), dtype=np.float64)
    fin = np.zeros((n_options, n_states), dtype=np.bool_)
    reason = np.zeros((n_options, n_states), dtype=np.int64)
    stamp = np.full(n_states, -1, dtype=np.int64)
    run = 0
    for o in range(n_options):
        for s in range(n_states):
            if not available[o, s]:
                continue
            run += 1
            stamp[s] = run
            x = s
            total = 0.0
            g = 1.0
            plain = 0.0
            k = 0
            while True:
                a = action[o, x]
                r = reward[x, a]
                total += g * r
                plain += r
                g *= gamma
                ended = done[x, a]
                x = next_state[x, a]
                k += 1
                why = first_stop(ended, terminates[o, x], False, action[o, x] >= 0, stamp[x] == run)
                if why != CONTINUE:
                    break
                stamp[x] = run
            end[o, s] = x
            length[o, s] = k
            ret[o, s] = total
            disc[o, s] = g
            rsum[o, s] = plain
            fin[o, s] = ended
            reason[o, s] = why
    return end, length, ret, disc, rsum, fin, reason


def option_outcomes(table: TransitionTable, compiled: CompiledOptions, gamma: float) -> OptionOutcomes:
    """Precompute every available option's execution from every latent state (no episode cap)."""
    if compiled.n_options == 0:
        empty_i = np.zeros((0, table.n_states), dtype=np.int64)
        empty_f = np.zeros((0, table.n_states), dtype=np.float64)
        return OptionOutcomes(
            empty_i, empty_i, empty_f, empty_f, empty_f, np.zeros((0, table.n_states), np.bool_), empty_i
        )
    end, length, ret, disc, rsum, fin, reason = _outcomes_kernel(
        dynamics(table), compiled.available, compiled.action, compiled.terminates, float(gamma)
    )
    return OptionOutcomes(end, length, ret, disc, rsum, fin, reason)


# -- remembering recent compilations -------------------------------------------------------------------
#
# An experiment runs many learners with the *same* option objects on the *same* tables: one run per start
# pose of a kitchen, per test domain and method. Compiling the options and precomputing their outcomes is
# a pure function of those objects, so the last few results are kept, keyed by object identity. Each
# entry holds its key objects, so an id cannot be reused by another object while the entry lives.
# Domains, tables and options are immutable by convention throughout the package.

_RECENT = 32
_compiled: OrderedDict[tuple, tuple[tuple, CompiledOptions]] = OrderedDict()
_outcomes: OrderedDict[tuple, tuple[tuple, OptionOutcomes]] = OrderedDict()


def _remember(cache: OrderedDict, key_objects: tuple, extra: tuple, make):
    key = (*map(id, key_objects), *extra)
    hit = cache.get(key)
    if hit is not None and all(a is b for a, b in zip(hit[0], key_objects, strict=True)):
        cache.move_to_end(key)
        return hit[1]
    value = make()
    cache[key] = (key_objects, value)
    while len(cache) > _RECENT:
        cache.popitem(last=False)
    return value


def compiled_options(
    options: Sequence[ExecutableOption], variable_names: Sequence[str], observations: np.ndarray
) -> CompiledOptions:
    """:func:`compile_options`, reusing a recent computation with the same option objects, names and
    observation array (the one :func:`compiled_outcomes` makes)."""
    names = tuple(variable_names)
    return _remember(
        _compiled, (*options, observations), (names,), lambda: compile_options(options, names, observations)
    )


def compiled_outcomes(
    options: Sequence[ExecutableOption],
    variable_names: Sequence[str],
    observations: np.ndarray,
    table: TransitionTable,
    gamma: float,
) -> tuple[CompiledOptions, OptionOutcomes]:
    """:func:`compile_options`, a check that every action is one of the table's, then
    :func:`option_outcomes`, each reusing a recent identical computation.

    Identical means the same option objects in the same order, the same observation array, the same
    dynamics arrays (``next_state``, ``reward``, ``done``; the start state does not matter) and ``gamma``.
    """
    compiled = compiled_options(options, variable_names, observations)
    if compiled.action.size and compiled.action.max() >= table.n_actions:
        bad = compiled.names[int(np.argmax(compiled.action.max(axis=1)))]
        raise ValueError(f"option {bad!r} chooses an action outside 0..{table.n_actions - 1}")
    outcomes = _remember(
        _outcomes,
        (compiled, table.next_state, table.reward, table.done),
        (float(gamma),),
        lambda: option_outcomes(table, compiled, gamma),
    )
    return compiled, outcomes


def initiable_nowhere(domain: Domain, options: Sequence[ExecutableOption]) -> bool:
    """True when none of ``options`` can start in any latent state of ``domain`` (then learning with them
    is learning without them). False whenever that cannot be told: a domain with no table of its
    noise-free observations."""
    names, observations = domain.variable_names, domain.observation_table()
    if observations is None:
        names = getattr(domain, "deterministic_names", None)
        observations = getattr(domain, "deterministic_table", None)
        if names is None or observations is None:
            return False
    return not compiled_options(options, names, np.asarray(observations)).available.any()
