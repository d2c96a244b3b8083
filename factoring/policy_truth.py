"""The truth of φ for a policy that reads it: the fewest variables whose projection keeps the option.

:mod:`factoring.ground_truth` answers "what does the option change and need" — the truth of φ where φ
only projects the initiation and termination sets (the option keeps its own policy over the full state).
Where the transferred policy *reads* φ (:func:`factoring.options.factor_option` with ``"projected"``: π*
votes the source policy onto φ-tuples; ``I*`` and ``β*`` are projections on the same φ), a φ without the
variables the policy reads (position, direction, distances) makes another option. Its truth is the
π*-irrelevance abstraction of Li, Walsh & Littman (2006), per option: the smallest set of variables such
that, over the reachable states of every tabulated domain the option is used in,

1. where it can start and where it stops are functions of the projection (``I* ∩ S = I ∩ S`` with the
   policy's action there, ``β* ∩ S = β ∩ S``);
2. the action is a function of the projection over every state its executions pass through (where an
   execution stopped for want of an action, "no action" is that state's label).

The domains are read *together*: one function of φ must give the source option's actions in its own
domain and the same-named optimal option's actions in each test domain, since one projected policy is
carried to all of them; and every φ-tuple a test domain's option starts or acts in must be met in the
source domain (3, coverage: the voted policy knows only the source's tuples). In the source domain the
factored option then *is* the option (every execution the same, step for step), which
:func:`policy_truths` confirms by compiling it; in a test domain it acts as that domain's optimal option.
Where no set meets 1–3 in every domain (a test kitchen shows tuples no source state has), the truth is the
set with the fewest violations the greedy search finds, and ``kept`` is False.

Search: subsets of the varying variables in increasing size (variables splitting the states alike are one
candidate, the first in preference order standing for them), the ``preferred`` variables first within a
size, then the source domain's order. When the exhaustive search would pass :data:`SEARCH_BUDGET`
subsets, a greedy forward selection (fewest violations: states whose label the projection gets wrong, test states whose tuple the
source lacks)
then backward elimination gives an irreducible set, and ``exact`` is False. Nothing is learned and nothing is random.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from itertools import combinations
from math import comb

import numpy as np

from factoring.domain import Domain, observation_matrix
from factoring.execution import compile_options
from factoring.ground_truth import GroundTruth, ground_truth
from factoring.options import Option, factor_option

__all__ = ["SEARCH_BUDGET", "PolicyTruth", "policy_oracle_of", "policy_truths", "with_policy"]

Uses = Sequence[tuple[Domain, Sequence[Option]]]
"""The domains a projected policy is used in, each with its options: the source domain (whose options are
factored) first, then the test domains with their optimal options."""

SEARCH_BUDGET = 2500
"""Most subsets the exhaustive search tests before it falls back to greedy selection."""


@dataclass(frozen=True)
class PolicyTruth:
    """One option's policy truth (module docstring)."""

    option: str
    variables: frozenset[str]
    exact: bool
    """True when the exhaustive search proved no smaller set keeps the option."""
    kept: bool = True
    """True when the set meets conditions 1–3 in every domain (module docstring)."""
    violations: int = 0
    """States whose label the projection gets wrong plus test states whose tuple the source lacks (0 when
    ``kept``)."""
    labelled: int = 0
    """States the conditions are checked on, over every domain (starts and stops everywhere, actions
    where executions pass): the scale of ``violations``."""


def policy_truths(
    uses: Uses,
    preferred: Mapping[str, Iterable[str]] | None = None,
    candidates: Mapping[str, Iterable[str]] | None = None,
) -> dict[str, PolicyTruth]:
    """``{option name: PolicyTruth}`` of the options of ``uses[0]`` (the source domain and the options
    whose φ is sought), kept in every domain of ``uses`` with that domain's same-named option;
    ``preferred[name]`` are tried first among subsets of one size. ``candidates[name]``, where given,
    are the only variables searched for that option (the inputs a reading lets its policy see); such a
    search is exhaustive within the budget and, where no subset keeps the option, returns the subset with
    the fewest violations (``kept`` False)."""
    source, options = uses[0]
    common = [n for n in source.variable_names if all(n in d.variable_names for d, _ in uses[1:])]
    blocks = []
    for domain, domain_options in uses:
        observations = observation_matrix(domain)
        where = {n: i for i, n in enumerate(domain.variable_names)}
        compiled = compile_options(domain_options, domain.variable_names, observations)
        blocks.append((observations[:, [where[n] for n in common]], compiled, domain.transition_table()))
    codes = _codes(np.vstack([b[0] for b in blocks]))
    found: dict[str, PolicyTruth] = {}
    for option in options:
        parts = []
        for _, compiled, table in blocks:
            if option.name in compiled.names and option.name not in compiled.missing:
                o = compiled.names.index(option.name)
                parts.append(
                    _labels(compiled.available[o], compiled.action[o], compiled.terminates[o], table)
                )
            else:  # not used in this domain: nothing to keep there
                parts.append(_Labels.nothing(table.n_states))
        labels = _Labels.joined(parts)
        source_rows = np.zeros(len(labels.acting), dtype=bool)
        source_rows[: blocks[0][2].n_states] = True
        allowed = None if candidates is None else set(candidates.get(option.name, ()))
        order = _candidates(codes, common, set((preferred or {}).get(option.name, ())), allowed)
        search = _Search(option, source, common, codes, labels, source_rows)
        found[option.name] = search.smallest(order, fewest=allowed is not None)
    return found


@dataclass(frozen=True, eq=False)
class _Labels:
    """What the projection must keep: ``start_stop`` (available * 2 + terminates) on ``anywhere``, the
    action on ``acting``."""

    start_stop: np.ndarray
    action: np.ndarray
    anywhere: np.ndarray
    acting: np.ndarray

    @staticmethod
    def nothing(n: int) -> _Labels:
        zero = np.zeros(n, dtype=np.int64)
        return _Labels(zero, zero, zero.astype(bool), zero.astype(bool))

    @staticmethod
    def joined(parts: Sequence[_Labels]) -> _Labels:
        return _Labels(*(np.concatenate([getattr(p, f) for p in parts]) for f in _FIELDS))


_FIELDS = ("start_stop", "action", "anywhere", "acting")


def _labels(available: np.ndarray, action: np.ndarray, terminates: np.ndarray, table) -> _Labels:
    """The states every execution passes through, walked from every start by the rules of
    :mod:`factoring.stops` (episode end, termination, no action, revisited state)."""
    acting = np.zeros(len(available), dtype=bool)
    for start in np.flatnonzero(available):
        seen: set[int] = set()
        s = int(start)
        while True:
            seen.add(s)
            acting[s] = True
            a = int(action[s])
            ended, s = bool(table.done[s, a]), int(table.next_state[s, a])
            if ended or terminates[s] or s in seen:
                break
            if action[s] < 0:
                acting[s] = True  # stopped for want of an action: the factored option must stop there too
                break
    start_stop = available.astype(np.int64) * 2 + terminates.astype(np.int64)
    return _Labels(start_stop, np.asarray(action, dtype=np.int64), np.ones(len(available), bool), acting)


def _codes(observations: np.ndarray) -> np.ndarray:
    codes = np.empty(observations.shape, dtype=np.int64)
    for j in range(observations.shape[1]):
        codes[:, j] = np.unique(observations[:, j], return_inverse=True)[1].reshape(-1)
    return codes


def _combine(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dense ids of the pairs ``(a[i], b[i])`` of two dense id arrays."""
    return np.unique(a * (int(b.max(initial=0)) + 1) + b, return_inverse=True)[1].reshape(-1)


def _candidates(
    codes: np.ndarray, names: Sequence[str], preferred: set[str], allowed: set[str] | None = None
) -> list[int]:
    """Varying columns (of ``allowed`` names, where given), one per distinct partition of the states, the
    preferred ones first."""
    order = sorted(range(len(names)), key=lambda j: (names[j] not in preferred, j))
    if allowed is not None:
        order = [j for j in order if names[j] in allowed]
    kept, partitions = [], set()
    for j in order:
        column = codes[:, j]
        if (column == column[0]).all():
            continue
        first, partition = np.unique(column, return_index=True, return_inverse=True)[1:]
        rank = np.argsort(np.argsort(first))  # renumbered by first appearance: equal splits, equal keys
        key = rank[partition.reshape(-1)].tobytes()
        if key not in partitions:
            partitions.add(key)
            kept.append(j)
    return kept


def _conflicts(group: np.ndarray, label: np.ndarray) -> int:
    """How many states carry another label than the most common one of their group (the states whose
    label a function of the group gets wrong)."""
    if not len(group):
        return 0
    pair = _combine(group, label - label.min())
    first = np.zeros(int(pair.max()) + 1, dtype=np.int64)
    first[pair] = group  # the group of each pair
    most = np.zeros(int(group.max()) + 1, dtype=np.int64)
    np.maximum.at(most, first, np.bincount(pair))
    return int(len(group) - most.sum())


class _Search:
    def __init__(self, option: Option, source: Domain, names, codes, labels: _Labels, source_rows) -> None:
        self.option, self.names, self.codes, self.labels = option, names, codes, labels
        self.source = source
        self.rows = int(source_rows.sum())  # the source domain's rows come first
        self.source_rows = source_rows
        available = (labels.start_stop >= 2) & labels.anywhere
        self.test_starts = available & ~source_rows
        self.test_acting = labels.acting & ~source_rows
        self.source_acting = labels.acting & source_rows
        self.groups: dict[tuple[int, ...], np.ndarray] = {(): np.zeros(len(codes), dtype=np.int64)}

    def group(self, columns: tuple[int, ...]) -> np.ndarray:
        if columns not in self.groups:
            self.groups[columns] = _combine(self.group(columns[:-1]), self.codes[:, columns[-1]])
        return self.groups[columns]

    def violations(self, columns: tuple[int, ...]) -> int:
        group, labels = self.group(tuple(sorted(columns))), self.labels
        uncovered = (~np.isin(group[self.test_starts], group[self.source_rows])).sum() + (
            ~np.isin(group[self.test_acting], group[self.source_acting])
        ).sum()
        return (
            _conflicts(group[labels.anywhere], labels.start_stop[labels.anywhere])
            + _conflicts(group[labels.acting], labels.action[labels.acting])
            + int(uncovered)
        )

    def keeps(self, columns: tuple[int, ...]) -> bool:
        """No group with two labels, and in the source domain the factored option compiles to the option
        (which catches collisions with the option's states outside the reachable ones)."""
        phi = [self.names[j] for j in columns]
        if not phi or any(n not in self.option.variables for n in phi) or self.violations(columns):
            return False
        observations, names = observation_matrix(self.source), self.source.variable_names
        full = compile_options([self.option], names, observations)
        made = compile_options([factor_option(self.option, phi, "projected")], names, observations)
        acting = self.labels.acting[: self.rows]
        return bool(
            (made.available == full.available).all()
            and (made.terminates == full.terminates).all()
            and (made.action[0, acting] == full.action[0, acting]).all()
        )

    def smallest(self, order: list[int], fewest: bool = False) -> PolicyTruth:
        """The first subset that keeps the option, by size; with none (or past the budget), the greedy
        search's set (or, ``fewest``, the subset with the fewest violations, the smaller and earlier
        first)."""
        spent, best = 0, (self.violations(()), ())
        for size in range(1, len(order) + 1):
            spent += comb(len(order), size)
            if spent > SEARCH_BUDGET:
                return self._greedy(order)
            for subset in combinations(order, size):
                if self.keeps(subset):
                    return self._truth(subset, exact=True)
                best = min(best, (self.violations(subset), subset), key=lambda b: b[0]) if fewest else best
        return self._truth(best[1], exact=False, kept=False) if fewest else self._greedy(order)

    def _greedy(self, order: list[int]) -> PolicyTruth:
        chosen: tuple[int, ...] = ()
        score = self.violations(chosen)
        while len(chosen) < len(order) and not self.keeps(chosen):
            rest = [j for j in order if j not in chosen]
            best = min(rest, key=lambda j: self.violations((*chosen, j)))
            if self.violations((*chosen, best)) >= score:
                break  # no variable removes a violation: the fewest this search reaches
            chosen, score = (*chosen, best), self.violations((*chosen, best))
        kept = self.keeps(chosen)
        for j in sorted(chosen, key=order.index, reverse=True):  # drop what is not needed, latest first
            fewer = tuple(k for k in chosen if k != j)
            if self.keeps(fewer) if kept else fewer and self.violations(fewer) <= score:
                chosen = fewer
        return self._truth(chosen, exact=False, kept=kept)

    def _truth(self, columns: Iterable[int], exact: bool, kept: bool = True) -> PolicyTruth:
        columns = tuple(columns)
        wrong = 0 if kept else self.violations(columns)
        labelled = int(self.labels.anywhere.sum() + self.labels.acting.sum())
        return PolicyTruth(
            self.option.name, frozenset(self.names[j] for j in columns), exact, kept, wrong, labelled
        )


def with_policy(truths: Mapping[str, GroundTruth], uses: Uses) -> dict[str, GroundTruth]:
    """``truths`` (of the options of ``uses[0]``) with their :attr:`GroundTruth.policy` filled in, the
    relevant variables tried first."""
    found = policy_truths(uses, {name: truth.relevant for name, truth in truths.items()})
    return {
        name: replace(truth, policy=found[name].variables) if name in found else truth
        for name, truth in truths.items()
    }


def policy_oracle_of(uses_for: Callable[[int], Uses]) -> Callable[[int], dict[str, frozenset[str]]]:
    """The :attr:`factoring.methods.TestBed.oracle` of a test bed whose policies read φ: φ of test domain
    ``j`` = the policy truth of ``uses_for(j)``, computed once per tuple of domains (kept, so their ids
    stay their own)."""
    cache: dict[tuple[int, ...], tuple[Uses, dict[str, frozenset[str]]]] = {}

    def oracle(j: int) -> dict[str, frozenset[str]]:
        uses = uses_for(j)
        key = tuple(id(domain) for domain, _ in uses)
        if key not in cache:
            relevant = {}
            source, options = uses[0]
            if source.observation_table() is not None:
                relevant = {n: t.relevant for n, t in ground_truth(source, options).items()}
            found = policy_truths(uses, relevant)
            cache[key] = (uses, {name: truth.variables for name, truth in found.items()})
        return cache[key][1]

    return oracle
