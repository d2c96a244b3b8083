"""Ground truth of φ: what each option of a domain really changes and really needs, from the domain's rules.

Learned φ (Algorithm 1) is judged against this, not against downstream reward alone.
Everything is derived from the tabulated domain — :meth:`Domain.transition_table`,
:meth:`Domain.observation_table` — and the option's own ``(I, π, β)``, executed exactly as the learner
executes options (:func:`factoring.execution.compiled_outcomes`: the end state and stop reason of the
option started in every latent state). Nothing is learned and nothing is random.

Completion
    An option *can complete from* a latent state ``s`` when it can be started there (``I`` holds and π has
    an action: :attr:`CompiledOptions.available`) and its execution ends in ``β``. That is stop reason
    ``TERMINATED``, or ``EPISODE_END`` when the step that ended the episode entered ``β`` — the kitchen's
    ``placePan`` ends the episode by putting the pan on a burner, which is the option's subgoal; rule 1 of
    :mod:`factoring.stops` only names the stop after the episode. Stuck executions (``LOOP``,
    ``UNKNOWN_STATE``) and episode ends outside ``β`` are not completions.

Effects and incidental changes
    Over every completed execution, from every initiation state where the option completes, compare the
    observation at the start with the one at the end. **Effects** are the variables that differ in *every*
    such execution (``hasBlueKey`` for ``getBlueKey``); **incidental** variables differ in some but not all
    (agent position and direction, distances, view cells: they depend on where the option started). An
    option that completes nowhere has neither (the vacuous "every execution" is not read as "everything").

Preconditions, by intervention
    A variable ``v`` is a precondition when its value decides whether the option can complete: for some
    latent state ``s`` and some intervention on ``v`` at ``s``, completability flips. The tabulated domain
    holds only reachable states, so an intervention is realised by the reachable states ``s'`` with
    ``s'[v] != s[v]`` that are *closest* to ``s`` — a Lewis-style nearest world — taken in this order, the
    first tier that has any such ``s'`` for this ``(s, v)`` being the one used:

    1. **exact**: ``s'`` differs from ``s`` in ``v`` only. (``hasBlueKey`` for ``openBlueDoor``: the same
       pose with and without the key.)
    2. **incidental**: ``s'`` differs in ``v`` and otherwise only in the option's incidental variables.
       These are the variables the option's own execution moves about anyway, so letting them differ does
       not change the question asked of the option; a held key changes what a view shows, and moving a
       kitchen agent changes every object's distance together. (``redDoorOpen`` for ``getBlueKey`` with
       the agent behind the red door, where no state has that door closed.)
    3. **coupled** (``v`` non-incidental only): ``s'`` differs in ``v``, in incidental variables and in
       the fewest other non-incidental variables ``E`` — and the flip needs ``v``: no reachable state that
       keeps ``v`` and differs from ``s`` only in ``E`` (any values) and incidental variables has the
       completability of ``s'``. This is where the domain's rules tie variables together:
       ``Pan.isPickedUp``, ``Pan.parentReceptacle = held`` and ``Pan.distance = 0.5`` only ever change
       together, no intervention can tell them apart, and each is blamed. A variable that merely moves
       with a cause that can change without it is not: at a ``getBlueKey`` initiation state
       ``blueDoorOpen`` cannot open without the blue key being taken, but taking the key alone already
       makes ``getBlueKey`` uncompletable, so the flip is ``hasBlueKey``'s.

    Incidental variables are never blamed in tier 3: one that cannot change without a non-incidental
    variable (a held pan always lies ahead) is carried by that change, which is already blamed. Variables
    constant over the domain can be neither effects nor preconditions.

    The initiation set is part of the option, so completability reads it: the grid's task-ordered options
    (§3.1.1) need the earlier doors open — ``redDoorOpen`` is a precondition of ``getBlueKey`` when the
    blue key lies behind the red door — and their own subgoal not yet reached (``hasBlueKey`` is a precondition of
    ``getBlueKey`` too: it is initiable only without the key).

:class:`GroundTruth` holds the result per option; ``relevant = effects | preconditions`` is what an ideal
φ would hold where φ projects ``I`` and ``β`` only (the truth of that use); where the policy reads φ too,
its truth is ``policy`` (:func:`factoring.policy_truth.with_policy`). Scoring a learned φ against it, and the oracle-φ / random-φ ablations, are in
:mod:`factoring.phi_scores`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from factoring.domain import Domain, observation_matrix
from factoring.execution import compiled_outcomes
from factoring.options import ExecutableOption

__all__ = ["COUPLED", "EXACT", "INCIDENTAL", "GroundTruth", "completable", "ground_truth"]

EXACT, INCIDENTAL, COUPLED = "exact", "incidental", "coupled"
"""Tiers of the intervention that showed a precondition (module docstring), as :attr:`GroundTruth.evidence`."""


@dataclass(frozen=True)
class GroundTruth:
    """What one option of one domain changes and needs (definitions in the module docstring)."""

    option: str
    effects: frozenset[str]
    incidental: frozenset[str]
    preconditions: frozenset[str]
    initiable: int = 0
    """Latent states where the option can be started."""
    completed: int = 0
    """Of those, states from which its execution ends in ``β``."""
    evidence: Mapping[str, str] = field(default_factory=dict, compare=False)
    """Per precondition, the first tier that showed it: ``'exact'``, ``'incidental'`` or ``'coupled'``."""
    policy: frozenset[str] | None = None
    """The truth of φ where the policy reads it (:mod:`factoring.policy_truth`), when computed."""

    @property
    def relevant(self) -> frozenset[str]:
        """``effects | preconditions``: the variables an ideal φ holds."""
        return self.effects | self.preconditions

    def as_dict(self) -> dict[str, object]:
        """Plain JSON-ready form (sorted name lists), e.g. for a ``summary.json``."""
        return {
            "option": self.option,
            "effects": sorted(self.effects),
            "incidental": sorted(self.incidental),
            "preconditions": sorted(self.preconditions),
            "relevant": sorted(self.relevant),
            "initiable": self.initiable,
            "completed": self.completed,
            "evidence": dict(sorted(self.evidence.items())),
            **({} if self.policy is None else {"policy": sorted(self.policy)}),
        }


def ground_truth(domain: Domain, options: Sequence[ExecutableOption] | None = None) -> dict[str, GroundTruth]:
    """``{option name: GroundTruth}`` for ``options`` (default: the domain's optimal options).

    Needs the domain's observation table (observations that are a function of the latent state); raises
    ValueError for a domain whose observations are resampled every step (noisy variables).
    """
    observations = observation_matrix(domain)
    table = domain.transition_table()
    names = tuple(domain.variable_names)
    options = tuple(domain.optimal_options() if options is None else options)
    compiled, outcomes = compiled_outcomes(options, names, observations, table, 0.9)
    can_complete = completable(compiled.available, compiled.terminates, outcomes.end)
    codes = _column_codes(observations)
    varying = np.flatnonzero((codes != codes[0]).any(axis=0))
    exact_ids = dict(zip(varying.tolist(), _ids_without(codes[:, varying]), strict=True))
    truths: dict[str, GroundTruth] = {}
    for o, name in enumerate(compiled.names):
        starts = np.flatnonzero(can_complete[o])
        changed = codes[starts] != codes[outcomes.end[o, starts]]
        always = changed.all(axis=0) if starts.size else np.zeros(len(names), dtype=bool)
        sometimes = changed.any(axis=0) & ~always
        evidence = _preconditions(codes, exact_ids, can_complete[o], sometimes)
        truths[name] = GroundTruth(
            option=name,
            effects=frozenset(names[j] for j in np.flatnonzero(always)),
            incidental=frozenset(names[j] for j in np.flatnonzero(sometimes)),
            preconditions=frozenset(names[j] for j in evidence),
            initiable=int(compiled.available[o].sum()),
            completed=int(starts.size),
            evidence={names[j]: tier for j, tier in evidence.items()},
        )
    return truths


def completable(available: np.ndarray, terminates: np.ndarray, end: np.ndarray) -> np.ndarray:
    """``(O, S)`` bool: option ``o`` can be started in ``s`` and its execution from there ends in ``β``."""
    reached = np.take_along_axis(terminates, end, axis=1)
    return np.asarray(available, dtype=bool) & reached


# -- preconditions ----------------------------------------------------------------------------------


def _column_codes(observations: np.ndarray) -> np.ndarray:
    """Each column's values replaced by dense integer codes (equal values, equal codes)."""
    codes = np.empty(observations.shape, dtype=np.int64)
    for j in range(observations.shape[1]):
        codes[:, j] = np.unique(observations[:, j], return_inverse=True)[1]
    return codes


def _combine(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dense ids of the pairs ``(a[i], b[i])`` of two dense id arrays."""
    return np.unique(a * (int(b.max(initial=0)) + 1) + b, return_inverse=True)[1]


def _row_ids(codes: np.ndarray) -> np.ndarray:
    """Dense ids of the rows of ``codes`` (all zero when it has no columns)."""
    ids = np.zeros(len(codes), dtype=np.int64)
    for j in range(codes.shape[1]):
        ids = _combine(ids, codes[:, j])
    return ids


def _ids_without(codes: np.ndarray) -> list[np.ndarray]:
    """Per column ``j``: dense ids of the rows of ``codes`` with column ``j`` left out."""
    n, m = codes.shape
    prefix = [np.zeros(n, dtype=np.int64)]
    for j in range(m - 1):
        prefix.append(_combine(prefix[-1], codes[:, j]))
    suffix = np.zeros(n, dtype=np.int64)
    ids: list[np.ndarray] = [np.empty(0, dtype=np.int64)] * m
    for j in range(m - 1, -1, -1):
        ids[j] = _combine(prefix[j], suffix)
        suffix = _combine(codes[:, j], suffix)
    return ids


def _partners(group: np.ndarray, value: np.ndarray, flag: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per state: does its group hold a state with another ``value``, and one that also has the other ``flag``?"""
    pair = _combine(group, value)
    flag = flag.astype(np.int64)
    size_g, size_p = np.bincount(group), np.bincount(pair)
    true_g, true_p = np.bincount(group, weights=flag), np.bincount(pair, weights=flag)
    others = size_g[group] - size_p[pair]
    others_true = true_g[group] - true_p[pair]
    opposite = np.where(flag == 1, others - others_true, others_true)
    return others > 0, opposite > 0


def _preconditions(
    codes: np.ndarray, exact_ids: Mapping[int, np.ndarray], can_complete: np.ndarray, incidental: np.ndarray
) -> dict[int, str]:
    """Column -> tier for every variable whose intervention flips ``can_complete`` (module docstring).

    ``exact_ids[j]`` groups the states alike in every varying column but ``j`` (the varying columns are
    its keys); they do not depend on the option, so :func:`ground_truth` computes them once.
    """
    if not exact_ids or can_complete.all() or not can_complete.any():
        return {}
    fixed = [j for j in exact_ids if not incidental[j]]  # non-incidental, varying
    key = _row_ids(codes[:, fixed])  # states alike in every non-incidental variable share a key
    loose_ids = dict(zip(fixed, _ids_without(codes[:, fixed]), strict=True)) if fixed else {}
    coupled = _Coupling(codes[:, fixed], key, can_complete) if fixed else None
    found: dict[int, str] = {}
    for j in exact_ids:
        value = codes[:, j]
        has_exact, flips_exact = _partners(exact_ids[j], value, can_complete)
        if flips_exact.any():
            found[j] = EXACT
            continue
        has_loose, flips_loose = _partners(loose_ids.get(j, key), value, can_complete)
        if (flips_loose & ~has_exact).any():
            found[j] = INCIDENTAL
        elif coupled is not None and not incidental[j] and coupled.flips(fixed.index(j), ~has_loose):
            found[j] = COUPLED
    return found


_CHUNK = 1 << 21
"""Booleans per block of the key-by-key comparison in :meth:`_Coupling.flips` (bounds its memory)."""


class _Coupling:
    """Tier 3 over the distinct rows ("keys") of the non-incidental varying columns."""

    def __init__(self, fixed_codes: np.ndarray, key: np.ndarray, can_complete: np.ndarray) -> None:
        n_keys = int(key.max()) + 1
        self.key = key
        self.rows = np.zeros((n_keys, fixed_codes.shape[1]), dtype=np.int64)
        self.rows[key] = fixed_codes
        self.can_complete = can_complete
        self.has_true = np.bincount(key, weights=can_complete, minlength=n_keys) > 0
        self.has_false = np.bincount(key, weights=~can_complete, minlength=n_keys) > 0

    def flips(self, column: int, unmatched: np.ndarray) -> bool:
        """Does a coupled intervention on ``column`` flip completability at a state of ``unmatched``?"""
        n_keys, width = self.rows.shape
        keys = self.key[unmatched]
        completes = self.can_complete[unmatched]
        here_true = np.bincount(keys, weights=completes, minlength=n_keys) > 0
        here_false = np.bincount(keys, weights=~completes, minlength=n_keys) > 0
        starts = np.unique(keys)
        chunk = max(1, _CHUNK // (n_keys * width))
        for at in range(0, len(starts), chunk):
            block = starts[at : at + chunk]
            differs = self.rows[block][:, None, :] != self.rows[None, :, :]  # (keys here, keys, columns)
            extra = np.where(differs[:, :, column], differs.sum(axis=2), width + 1)
            nearest = (extra == extra.min(axis=1, keepdims=True)) & differs[:, :, column]
            for present, opposite in ((here_true, self.has_false), (here_false, self.has_true)):
                pairs = present[block][:, None] & nearest & opposite[None, :]
                for i in np.flatnonzero(pairs.any(axis=1)):
                    if self._needs_column(differs[i], np.flatnonzero(pairs[i]), column, opposite):
                        return True
        return False

    @staticmethod
    def _needs_column(differs: np.ndarray, targets: np.ndarray, column: int, opposite: np.ndarray) -> bool:
        """Is some target's flip out of reach of every key that keeps ``column`` and changes only its E?"""
        moved = differs[targets]
        moved[:, column] = False  # E: the other non-incidental columns each intervention changes
        reachable = opposite & ~differs[:, column] & differs.any(axis=1)
        partway = ~(differs[None, reachable, :] & ~moved[:, None, :]).any(axis=2)
        return bool((~partway.any(axis=1)).any())
