"""Portable options: a factored option whose policy also sees the object its effect names, from the agent.

φ lists what an option *changes*; its projected policy (:func:`factoring.options.project_policy`) then
sees only those variables. An option that carries something *to* another object — the kitchen's
``placePan`` puts the held pan onto a burner — changes only the carried object's variables, so its
projected policy never sees where the burner is and is stuck in a kitchen it was not learned in. The
portable-option reading (Konidaris & Barto 2007: options defined in an *agent space* that means the same
in every problem) keeps ``I*`` and ``β*`` over φ and gives π* an egocentric **target view** as well.

Targets, from the logged executions (not from the option's name)
    1. **effect variables**: the variables of φ that changed in at least half of the option's logged
       executions (``Pan.isPickedUp``, ``Pan.parentReceptacle``, ... for ``placePan``);
    2. **terminal values**: the value each effect variable most often takes at the end of those
       executions (``Pan.parentReceptacle = 1``);
    3. **referents**: a domain says which object groups a value of a variable *names*
       (:class:`ObjectReferences`: the kitchen's ``parentReceptacle`` code ``1`` names that kitchen's
       ``StoveBurner`` s); the groups named by the terminal values are the option's targets.

    The targets are the union over the training domains seen so far. An option whose effects name no
    object (``pickupPan`` ends with ``parentReceptacle = -1``, held) has none and no target view.

The target view (agent space, by role rather than by name)
    Domains hold different numbers of target objects (a kitchen has 2 or 4 burners), so the policy does not
    read ``StoveBurner_3.distance`` by name. It reads ``<option>.target.<attribute>`` for each egocentric
    attribute of the domain (:attr:`ObjectReferences.egocentric_attributes`: the kitchen's ``distance``,
    ``visible``, ``bearing``): the attributes of the *nearest* target present (smallest value of the first
    attribute; ties to the first name in sorted order). :func:`with_target_view` appends these columns to
    a domain's observations; a domain with no target object gets none, so the option is not executable
    there.

The policy (learned in agent space over the training domains)
    :func:`pooled_policy`: the option of the same name in every training domain seen so far votes, in each
    of its states, for its action under the portable state (φ and the target view); the majority wins
    (ties to the lowest action), as :func:`project_policy` does for one domain. So the policy knows more
    of the portable states a new domain shows as training domains accumulate.
"""

from __future__ import annotations

from collections import Counter, defaultdict
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from factoring.domain import Domain, TransitionTable, observation_matrix
from factoring.options import FactoredOption, FactoringSkip, Option, apply_factoring, canonical_variables
from factoring.trajectories import Trajectories

__all__ = [
    "ObjectReferences",
    "TargetView",
    "apply_portable",
    "effect_variables",
    "pooled_policy",
    "target_groups",
    "target_variables",
    "with_target_view",
]

Targets = Mapping[str, Sequence[str]]
"""Option name -> the object groups its effects name."""


@runtime_checkable
class ObjectReferences(Protocol):
    """What a domain tells the portable reading beyond :class:`factoring.domain.Domain`."""

    @property
    def egocentric_attributes(self) -> tuple[str, ...]:
        """Attributes ``a`` whose variables ``<object>.<a>`` are seen from the agent; the first ranks
        nearness."""
        ...

    def value_referents(self) -> Mapping[str, Mapping[float, tuple[str, ...]]]:
        """Per variable, per value: the object groups that value names in this domain."""
        ...


def effect_variables(trajectories: Trajectories, option: str, phi: Iterable[str]) -> tuple[str, ...]:
    """The variables of ``phi`` that changed in at least half of ``option``'s executions in the log."""
    if option not in trajectories.option_names:
        return ()
    rows = trajectories.option == trajectories.option_names.index(option)
    if not rows.any():
        return ()
    columns = {name: j for j, name in enumerate(trajectories.variable_names)}
    changed = trajectories.end[rows] != trajectories.start[rows]
    total = int(rows.sum())
    return tuple(
        v for v in canonical_variables(phi) if v in columns and 2 * int(changed[:, columns[v]].sum()) >= total
    )


def _terminal_value(trajectories: Trajectories, option: str, variable: str) -> float:
    """The value ``variable`` most often takes at the end of ``option``'s executions that changed it."""
    j = trajectories.variable_names.index(variable)
    rows = trajectories.option == trajectories.option_names.index(option)
    moved = rows & (trajectories.end[:, j] != trajectories.start[:, j])
    values, counts = np.unique(trajectories.end[moved, j], return_counts=True)
    return float(values[np.argmax(counts)])  # np.unique sorts: ties go to the smallest value


def target_groups(
    logs: Sequence[tuple[Trajectories, Mapping[str, Mapping[float, tuple[str, ...]]]]],
    option: str,
    phi: Iterable[str],
) -> tuple[str, ...]:
    """The object groups ``option``'s effects name (module docstring), over ``(log, referents)`` per domain.

    Each domain's log is read with that domain's referents (the same code may name other objects there).
    """
    phi = canonical_variables(phi)
    targets: set[str] = set()
    for trajectories, referents in logs:
        for variable in effect_variables(trajectories, option, phi):
            named = referents.get(variable)
            if named:
                targets.update(named.get(_terminal_value(trajectories, option, variable), ()))
    return tuple(sorted(targets))


def target_variables(option: str, attributes: Sequence[str]) -> tuple[str, ...]:
    """The names of ``option``'s target view: ``<option>.target.<attribute>``."""
    return tuple(f"{option}.target.{a}" for a in attributes)


def _target_columns(
    values: np.ndarray, names: Sequence[str], groups: Sequence[str], attributes: Sequence[str]
) -> np.ndarray | None:
    """The target view of each row of ``values`` (over ``names``), or None if no target group is there."""
    where = {name: j for j, name in enumerate(names)}
    present = [g for g in sorted(groups) if all(f"{g}.{a}" in where for a in attributes)]
    if not present:
        return None
    per_attribute = [values[:, [where[f"{g}.{a}"] for g in present]] for a in attributes]
    nearest = np.argmin(per_attribute[0], axis=1)  # argmin takes the first of equal values: sorted names
    rows = np.arange(values.shape[0])
    return np.stack([column[rows, nearest] for column in per_attribute], axis=1)


@dataclass(frozen=True, eq=False)
class TargetView:
    """A domain with the target view of some options appended to its observations (module docstring)."""

    base: Domain
    targets: Targets
    attributes: tuple[str, ...]

    def __post_init__(self) -> None:
        observations = observation_matrix(self.base)
        base_names = tuple(self.base.variable_names)
        names, blocks = list(base_names), [observations]
        groups = dict(self.base.variable_groups)
        for option in sorted(self.targets):
            view = _target_columns(observations, base_names, self.targets[option], self.attributes)
            if view is None:
                continue  # no target object here: the option's policy inputs are missing, so it never runs
            blocks.append(view)
            for name in target_variables(option, self.attributes):
                names.append(name)
                groups[name] = f"{option}.target"
        table = np.hstack(blocks)
        table.setflags(write=False)
        object.__setattr__(self, "_names", tuple(names))
        object.__setattr__(self, "_groups", groups)
        object.__setattr__(self, "_table", table)

    @property
    def variable_names(self) -> tuple[str, ...]:
        return self._names  # type: ignore[attr-defined]

    @property
    def variable_groups(self) -> Mapping[str, str]:
        return self._groups  # type: ignore[attr-defined]

    @property
    def n_actions(self) -> int:
        return self.base.n_actions

    def transition_table(self) -> TransitionTable:
        return self.base.transition_table()

    def observation_table(self) -> np.ndarray:
        return self._table  # type: ignore[attr-defined]

    def observe(self, state: int, rng: np.random.Generator) -> np.ndarray:
        return self._table[state]  # type: ignore[attr-defined]

    def options(self) -> Sequence[Option]:
        return self.base.options()

    def optimal_options(self) -> Sequence[Option]:
        return self.base.optimal_options()


def with_target_view(domain: Domain, targets: Targets, attributes: Sequence[str]) -> TargetView:
    """``domain`` with the target view of every option in ``targets`` that has targets there."""
    return TargetView(domain, {o: tuple(g) for o, g in targets.items() if g}, tuple(attributes))


def pooled_policy(
    options: Sequence[Option], onto: Sequence[str], targets: Sequence[str], attributes: Sequence[str]
) -> dict[tuple, int]:
    """One policy over ``onto`` (φ, then the target view) from several domains' options, by majority vote.

    An option whose domain lacks a variable of φ or every target object casts no votes.
    """
    votes: dict[tuple, Counter[int]] = defaultdict(Counter)
    for option in options:
        if not option.policy:
            continue
        states = np.array(list(option.policy.keys()), dtype=np.float64)
        columns = [states]
        names = list(option.variables)
        if attributes and targets:
            view = _target_columns(states, option.variables, targets, attributes)
            if view is None:
                continue
            columns.append(view)
            names += target_variables(option.name, attributes)
        where = {name: j for j, name in enumerate(names)}
        if any(name not in where for name in onto):
            continue
        keyed = np.hstack(columns)[:, [where[name] for name in onto]]
        for key, action in zip(map(tuple, keyed.tolist()), option.policy.values()):
            votes[key][int(action)] += 1
    return {key: min(counts, key=lambda a: (-counts[a], a)) for key, counts in votes.items()}


def apply_portable(
    options: Sequence[Option],
    factored_sets: Mapping[str, Iterable[str]],
    targets: Targets,
    attributes: Sequence[str],
    peers: Sequence[Sequence[Option]],
) -> tuple[list[FactoredOption], list[FactoringSkip]]:
    """The portable version of every option that :func:`apply_factoring` can factor, and the skipped ones.

    ``targets`` gives each option's target groups (:func:`target_groups`), ``attributes`` the domain's
    egocentric attributes; ``peers`` are the options of every training domain seen so far (matched by
    name), whose policies vote. The options run in domains wrapped by :func:`with_target_view`.
    """
    factored, skipped = apply_factoring(options, factored_sets, "projected")
    portable = []
    for option in factored:
        groups = tuple(targets.get(option.name, ()))
        view = target_variables(option.name, attributes) if groups else ()
        onto = (*option.factored_state_set, *view)
        same = [o for domain in peers for o in domain if o.name == option.name]
        portable.append(
            FactoredOption(
                name=option.name,
                factored_state_set=option.factored_state_set,
                initiation_set=option.initiation_set,
                policy=pooled_policy(same, onto, groups, attributes if groups else ()),
                termination_set=option.termination_set,
                policy_variables=onto,
                source_variables=option.source_variables,
            )
        )
    return portable, skipped
