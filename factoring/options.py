"""Options and factored options, written over variable *names*.

An :class:`Option` is the classic triple of Sutton, Precup & Singh (1999): an initiation set ``I``, a
policy ``π`` and a termination set ``β`` (deterministic termination: the option stops when it reaches
a state of ``β``). All three are written over the full named state of the domain the option came from:
a state is a tuple of values in the order of :attr:`Option.variables`.

A :class:`FactoredOption` ``(I*, π*, β*, φ)`` (dissertation §3.1, Definition 3) writes its initiation
and termination sets over its *factored state set* φ only: ``I*`` and ``β*`` are the projections of
``I`` and ``β`` onto φ. φ is stored in a canonical order (sorted by name), so neither the position of a
variable in some domain's vector nor the number of variables there matters.

Mapping to a new domain is by name (:func:`missing_variables`): a factored option is executable in a
domain that has every variable of φ (and of its policy's input); otherwise it is not executable there.

Two kinds of policy are supported:

- **source policy** (``policy_source="source"``): π* is the option's own policy over its full state. This is
  the initial experiment of §4.3, where φ is applied to the *test domain's* optimal options.
- **projected policy** (``policy_source="projected"``): π* acts on the projected state, a mapping from
  φ-tuples to actions built once from the source option by majority vote (ties → lowest action). This is
  §4.4: options learned once in the first local-view domain and carried to new domains. In a new domain the
  current state may project onto a φ-tuple the policy has never seen: the option then cannot choose an
  action, so it *terminates* there — the "stuck" rule, counted by the learner as ``unknown_state``.
"""

from __future__ import annotations

from collections import Counter, defaultdict
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Literal, Protocol

import numpy as np

__all__ = [
    "ExecutableOption",
    "FactoredOption",
    "FactoringSkip",
    "Option",
    "State",
    "apply_factoring",
    "canonical_variables",
    "factor_option",
    "missing_variables",
    "on_shared_variables",
    "project_policy",
    "project_states",
    "state_tuple",
    "unfactored",
]

State = tuple
"""A state written as a tuple of variable values, in the order of some tuple of variable names."""


def state_tuple(values: Iterable[object]) -> State:
    """A hashable state from a vector: numpy scalars become Python numbers (``1 == 1.0`` hash alike)."""
    if isinstance(values, np.ndarray):
        return tuple(values.tolist())
    return tuple(v.item() if isinstance(v, np.generic) else v for v in values)


def canonical_variables(names: Iterable[str]) -> tuple[str, ...]:
    """The canonical order of a factored state set: sorted by name, without duplicates."""
    return tuple(sorted(set(names)))


class ExecutableOption(Protocol):
    """What the learner needs from any option: sets over some names, a policy over some names."""

    name: str

    @property
    def set_variables(self) -> tuple[str, ...]: ...

    @property
    def policy_variables(self) -> tuple[str, ...]: ...

    initiation_set: frozenset[State]
    termination_set: frozenset[State]
    policy: Mapping[State, int]


@dataclass(frozen=True, eq=False)
class Option:
    """An option ``(I, π, β)`` over the full named state ``variables`` of the domain it was built in.

    ``policy`` maps a state (tuple over ``variables``) to a primitive action; it must be defined on every
    state of ``initiation_set`` that the option is meant to start from (the learner only offers the option
    where it is). ``termination_set`` holds the states where the option stops.
    """

    name: str
    variables: tuple[str, ...]
    initiation_set: frozenset[State]
    policy: Mapping[State, int]
    termination_set: frozenset[State]

    def __post_init__(self) -> None:
        variables = tuple(self.variables)
        if len(set(variables)) != len(variables):
            raise ValueError(f"option {self.name!r}: duplicate variable names in {variables}")
        object.__setattr__(self, "variables", variables)
        object.__setattr__(self, "initiation_set", frozenset(self.initiation_set))
        object.__setattr__(self, "termination_set", frozenset(self.termination_set))
        object.__setattr__(self, "policy", dict(self.policy))
        width = len(variables)
        for label, states in (
            ("initiation set", self.initiation_set),
            ("termination set", self.termination_set),
            ("policy", self.policy.keys()),
        ):
            bad = next((s for s in states if len(s) != width), None)
            if bad is not None:
                raise ValueError(f"option {self.name!r}: {label} state {bad} does not have {width} values")

    @property
    def set_variables(self) -> tuple[str, ...]:
        """Names the initiation and termination sets are written over (all of them)."""
        return self.variables

    @property
    def policy_variables(self) -> tuple[str, ...]:
        """Names the policy reads (all of them)."""
        return self.variables


@dataclass(frozen=True, eq=False)
class FactoredOption:
    """A factored option ``(I*, π*, β*, φ)``: sets over φ, a policy over ``policy_variables``.

    ``factored_state_set`` (φ) is in canonical (sorted) order; ``initiation_set`` and ``termination_set``
    are tuples over φ in that order. ``policy_variables`` is φ for a projected policy, or the source
    option's variables for a source policy.
    """

    name: str
    factored_state_set: tuple[str, ...]
    initiation_set: frozenset[State]
    policy: Mapping[State, int]
    termination_set: frozenset[State]
    policy_variables: tuple[str, ...]
    source_variables: tuple[str, ...] = field(default=())

    @property
    def set_variables(self) -> tuple[str, ...]:
        """Names the initiation and termination sets are written over: φ."""
        return self.factored_state_set


def project_states(
    states: Iterable[State], variables: Sequence[str], onto: Sequence[str]
) -> frozenset[State]:
    """Project states written over ``variables`` onto the names ``onto`` (in that order).

    Raises ValueError naming the variables of ``onto`` that ``variables`` lacks.
    """
    position = {name: i for i, name in enumerate(variables)}
    absent = [name for name in onto if name not in position]
    if absent:
        raise ValueError(f"cannot project onto variables absent from the state: {absent}")
    index = [position[name] for name in onto]
    return frozenset(tuple(state[i] for i in index) for state in states)


def project_policy(option: Option, onto: Sequence[str]) -> dict[State, int]:
    """The option's policy as a function of the projected state, by majority vote.

    Several full states can share one projection and disagree on the action; the action chosen in most of
    them wins, ties going to the lowest action index, so the result is deterministic.
    """
    absent = [name for name in onto if name not in option.variables]
    if absent:
        raise ValueError(f"option {option.name!r} has no variables {absent}")
    return _vote(option.policy, option.variables, onto)


def _vote(policy: Mapping[State, int], variables: Sequence[str], onto: Sequence[str]) -> dict[State, int]:
    """``policy`` (keyed by states over ``variables``) keyed by their projection onto ``onto``: the
    action chosen in most of the states that share a projection, ties to the lowest action."""
    position = {name: i for i, name in enumerate(variables)}
    index = [position[name] for name in onto]
    votes: dict[State, Counter[int]] = defaultdict(Counter)
    for state, action in policy.items():
        votes[tuple(state[i] for i in index)][int(action)] += 1
    return {key: min(counts, key=lambda a: (-counts[a], a)) for key, counts in votes.items()}


def factor_option(
    option: Option,
    factored_state_set: Iterable[str],
    policy_source: Literal["source", "projected"] = "source",
) -> FactoredOption:
    """Apply a factored state set φ to an option: project ``I`` and ``β`` onto φ (by name).

    ``policy_source="source"`` keeps the option's own policy over its full state; ``"projected"`` makes
    the policy act on the projected state (:func:`project_policy`). Raises ValueError if the option's
    state lacks a variable of φ — the factored option would not be executable in its own domain.
    """
    phi = canonical_variables(factored_state_set)
    initiation = project_states(option.initiation_set, option.variables, phi)
    termination = project_states(option.termination_set, option.variables, phi)
    if policy_source == "source":
        policy: Mapping[State, int] = option.policy
        policy_variables = option.variables
    elif policy_source == "projected":
        policy = project_policy(option, phi)
        policy_variables = phi
    else:
        raise ValueError(f"policy_source must be 'source' or 'projected', got {policy_source!r}")
    return FactoredOption(
        name=option.name,
        factored_state_set=phi,
        initiation_set=initiation,
        policy=policy,
        termination_set=termination,
        policy_variables=tuple(policy_variables),
        source_variables=option.variables,
    )


def unfactored(option: Option) -> FactoredOption:
    """The option transferred without factoring: φ is its whole source state (the baseline of §4.2)."""
    phi = canonical_variables(option.variables)
    position = {name: i for i, name in enumerate(option.variables)}
    order = [position[name] for name in phi]

    def reorder(states: Iterable[State]) -> frozenset[State]:
        return frozenset(tuple(s[i] for i in order) for s in states)

    return FactoredOption(
        name=option.name,
        factored_state_set=phi,
        initiation_set=reorder(option.initiation_set),
        policy=option.policy,
        termination_set=reorder(option.termination_set),
        policy_variables=option.variables,
        source_variables=option.variables,
    )


def on_shared_variables(option: FactoredOption, variable_names: Iterable[str]) -> FactoredOption | None:
    """``option`` read over the variables it shares, by name, with a domain of ``variable_names``.

    Its initiation and termination sets are projected onto the variables of its sets that the domain has,
    its policy onto the variables of its policy that the domain has (majority vote, as
    :func:`project_policy`); variables the domain has and the option never read stay unread. The option
    itself is returned when the domain has every variable it reads, None when it shares no variable of its
    sets or of its policy (it could start nowhere there). A name is taken to mean the same in both domains:
    whether it does (``wallDist1`` measures another wall cell in every grid layout) is not known without a
    factoring, so such a variable's value must recur for the option to start.
    """
    present = set(variable_names)
    phi = tuple(name for name in option.factored_state_set if name in present)
    inputs = tuple(name for name in option.policy_variables if name in present)
    if not phi or not inputs:
        return None
    if phi == option.factored_state_set and inputs == option.policy_variables:
        return option
    sets = option.factored_state_set
    return FactoredOption(
        name=option.name,
        factored_state_set=phi,
        initiation_set=project_states(option.initiation_set, sets, phi),
        policy=_vote(option.policy, option.policy_variables, inputs),
        termination_set=project_states(option.termination_set, sets, phi),
        policy_variables=inputs,
        source_variables=option.source_variables,
    )


def missing_variables(option: ExecutableOption, variable_names: Iterable[str]) -> tuple[str, ...]:
    """Variables the option reads that a domain with ``variable_names`` lacks (empty → executable there)."""
    present = set(variable_names)
    needed = dict.fromkeys((*option.set_variables, *option.policy_variables))
    return tuple(name for name in needed if name not in present)


@dataclass(frozen=True)
class FactoringSkip:
    """Why an option got no factored version: it had no learned φ, or φ names variables it lacks."""

    option: str
    reason: str


def apply_factoring(
    options: Iterable[Option],
    factored_sets: Mapping[str, Iterable[str]],
    policy_source: Literal["source", "projected"] = "source",
) -> tuple[list[FactoredOption], list[FactoringSkip]]:
    """Factor every option that has a learned φ (looked up by option name).

    An option whose name has no φ (its task was never seen in training) or whose state lacks a variable of
    its φ (e.g. φ names ``yellowDoorOpen`` in a domain without a yellow door) is left out: the learned
    factoring does not make it executable here. So is an option whose φ is empty (no tree attributed any
    change to it): its ``I*`` and ``β*`` would hold everywhere, making it a one-step copy of a primitive
    available in every domain — our decision, the dissertation does not discuss the case. The skipped
    options are returned with the reason.
    """
    factored: list[FactoredOption] = []
    skipped: list[FactoringSkip] = []
    for option in options:
        if option.name not in factored_sets:
            skipped.append(FactoringSkip(option.name, "no factored state set learned for this option"))
            continue
        phi = canonical_variables(factored_sets[option.name])
        if not phi:
            skipped.append(FactoringSkip(option.name, "empty factored state set"))
            continue
        absent = [name for name in phi if name not in option.variables]
        if absent:
            skipped.append(FactoringSkip(option.name, f"domain lacks variables of phi: {absent}"))
            continue
        factored.append(factor_option(option, phi, policy_source))
    return factored, skipped
