"""Portable options: factored options whose policy and sets read only variables that mean the same thing
in every domain (the reading of §4.4 under local observability).

A factored option of §4.4 keeps φ as Algorithm 1 and 2 give it — in a local-view domain that is the
agent's absolute pose and the whole view — and its projected policy then almost never meets a state it
knows in a new layout. A *portable* option reads φ through the domain's :class:`PortableFrame`:

- its variables ``S`` are φ's **portable** variables (object flags, egocentric object variables: where
  an object sits in the agent's frame), of the egocentric ones only the option's **targets** — those
  locating an object whose flag the option changes (an *effect*: constant over ``I``, constant over
  ``β``, different between them);
- ``π*`` is the source option's policy projected onto ``S`` (majority vote, :func:`~factoring.options.
  project_policy`), ``β*`` the projection of ``β``;
- ``I*`` is the projection of ``I`` (``initiation="projected"``), or that projection *gated* on the
  target being in view (``initiation="gate"``): a policy keyed on where the target is can only act
  when the target is seen; or *learned from where executions succeed* (``initiation="classifier"``):
  the portable option is executed from every latent state of the source domain where its projected
  ``I`` holds, and a CART classifier over the projected state, fitted on whether each execution
  reached ``β*``, keeps the projected states it predicts to succeed (:func:`classified_initiation`);
- with ``mapping="role"`` the option is carried to a domain by *role* instead of by name: every name of
  the source domain with a role (``hasBlueKey`` → the key of the second pair) is renamed to the test
  domain's name of that role, so an option learned on one colour applies to whatever colour plays its
  part in the new domain. With ``mapping="name"`` (§4.4's rule) it applies where its names exist.

An option with no target in φ (φ does not see its object) is left out with a :class:`~factoring.options.
FactoringSkip`. Nothing here knows a particular environment: a domain states its frame.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Literal, Protocol, runtime_checkable

import numpy as np
from sklearn.tree import DecisionTreeClassifier

from factoring.domain import Domain, observation_matrix
from factoring.execution import compile_options, option_outcomes
from factoring.options import (
    FactoredOption,
    FactoringSkip,
    Option,
    canonical_variables,
    project_policy,
    project_states,
)
from factoring.stops import TERMINATED

__all__ = [
    "INITIATIONS",
    "MAPPINGS",
    "PortableDomain",
    "PortableFrame",
    "PortableSetting",
    "carried",
    "classified_initiation",
    "effects",
    "map_by_role",
    "portable_option",
    "portable_options",
]

Initiation = Literal["projected", "gate", "classifier"]
Mapping_ = Literal["name", "role"]
INITIATIONS: tuple[str, ...] = ("projected", "gate", "classifier")
MAPPINGS: tuple[str, ...] = ("name", "role")


@dataclass(frozen=True)
class PortableFrame:
    """What a domain says about the meaning of its variables, for portable options."""

    portable: frozenset[str]
    """variables whose meaning does not depend on the layout (object flags, egocentric object variables)"""
    egocentric: Mapping[str, str]
    """egocentric object variable -> the variable holding its object's state (the flag it locates)"""
    unseen: frozenset = frozenset()
    """values of an egocentric variable that mean the object is not in view"""
    roles: Mapping[str, str] = field(default_factory=dict)
    """variable or option name -> its role, shared by every domain (``hasBlueKey`` -> ``hasKeyB``)"""


@runtime_checkable
class PortableDomain(Protocol):
    """A domain that can state its :class:`PortableFrame`."""

    def portable_frame(self) -> PortableFrame: ...


@dataclass(frozen=True)
class PortableSetting:
    """How portable options are formed and carried (module docstring)."""

    initiation: Initiation = "gate"
    """I* as the projection of I ('projected'), that projection gated on the target being in view ('gate'),
    or the projected states a classifier of the source domain's executions predicts to succeed
    ('classifier')"""
    mapping: Mapping_ = "name"
    """carry options to a domain by variable 'name' (§4.4) or by 'role'"""

    def __post_init__(self) -> None:
        if self.initiation not in INITIATIONS:
            raise ValueError(f"initiation must be one of {INITIATIONS}, got {self.initiation!r}")
        if self.mapping not in MAPPINGS:
            raise ValueError(f"mapping must be one of {MAPPINGS}, got {self.mapping!r}")


def effects(option: Option) -> tuple[str, ...]:
    """The variables the option sets: one value over all of ``I``, another over all of ``β``."""
    found = []
    for i, name in enumerate(option.variables):
        before = {state[i] for state in option.initiation_set}
        after = {state[i] for state in option.termination_set}
        if len(before) == 1 and len(after) == 1 and before != after:
            found.append(name)
    return tuple(found)


def portable_option(
    option: Option, phi: frozenset[str], frame: PortableFrame, initiation: Initiation = "gate"
) -> FactoredOption | FactoringSkip:
    """The portable version of ``option`` under φ (module docstring), or why there is none."""
    changed = set(effects(option))
    targets = {v for v, flag in frame.egocentric.items() if flag in changed and v in phi}
    if not targets:
        return FactoringSkip(option.name, "no target: no variable of phi locates the option's object")
    keep = {v for v in phi if v in frame.portable and (v not in frame.egocentric or v in targets)}
    variables = canonical_variables(keep)
    initiation_set = project_states(option.initiation_set, option.variables, variables)
    if initiation == "gate":
        watched = [i for i, v in enumerate(variables) if v in targets]
        initiation_set = frozenset(
            s for s in initiation_set if all(s[i] not in frame.unseen for i in watched)
        )
    elif initiation not in INITIATIONS:
        raise ValueError(f"initiation must be one of {INITIATIONS}, got {initiation!r}")
    return FactoredOption(
        name=option.name,
        factored_state_set=variables,
        initiation_set=initiation_set,
        policy=project_policy(option, variables),
        termination_set=project_states(option.termination_set, option.variables, variables),
        policy_variables=variables,
        source_variables=option.variables,
    )


def classified_initiation(option: FactoredOption, domain: Domain, gamma: float) -> FactoredOption:
    """``option`` with ``I*`` learned from where its executions succeed in ``domain`` (module docstring).

    Every latent state where the option may start is one execution (the domains are deterministic, so
    each is run once); the classifier is a fully grown CART tree (``random_state=0``) over the projected
    state, labelled by whether the execution stopped in ``β*``. With no execution that succeeds, or none
    that fails, ``I*`` is all or nothing accordingly.
    """
    observations = observation_matrix(domain)
    compiled = compile_options([option], domain.variable_names, observations)
    starts = np.flatnonzero(compiled.available[0])
    if starts.size == 0:
        return replace(option, initiation_set=frozenset())
    outcomes = option_outcomes(domain.transition_table(), compiled, gamma)
    succeeded = outcomes.reason[0, starts] == TERMINATED
    position = {name: i for i, name in enumerate(domain.variable_names)}
    features = observations[np.ix_(starts, [position[v] for v in option.set_variables])]
    candidates = sorted(option.initiation_set)
    if succeeded.all() or not succeeded.any():
        return replace(option, initiation_set=frozenset(candidates if succeeded.all() else ()))
    tree = DecisionTreeClassifier(random_state=0).fit(features, succeeded)
    kept = tree.predict(np.asarray(candidates, dtype=np.float64))
    return replace(option, initiation_set=frozenset(c for c, keep in zip(candidates, kept) if keep))


def map_by_role(option: FactoredOption, source: PortableFrame, target: PortableFrame) -> FactoredOption:
    """``option`` renamed from the source domain's names to the target domain's names of the same roles.

    Names without a role in the source (or whose role the target lacks) stay as they are.
    """
    by_role = {role: name for name, role in target.roles.items()}

    def rename(name: str) -> str:
        return by_role.get(source.roles.get(name, ""), name)

    names = tuple(rename(v) for v in option.factored_state_set)
    if len(set(names)) != len(names):
        raise ValueError(f"option {option.name!r}: two variables map to one role's name in {names}")
    order = sorted(range(len(names)), key=names.__getitem__)

    def reorder(states: frozenset) -> frozenset:
        return frozenset(tuple(s[i] for i in order) for s in states)

    variables = tuple(names[i] for i in order)
    return FactoredOption(
        name=rename(option.name),
        factored_state_set=variables,
        initiation_set=reorder(option.initiation_set),
        policy={tuple(s[i] for i in order): a for s, a in option.policy.items()},
        termination_set=reorder(option.termination_set),
        policy_variables=variables,
        source_variables=option.source_variables,
    )


def portable_options(
    source_options: Sequence[Option],
    factored_sets: Mapping[str, frozenset[str]],
    source: Domain,
    setting: PortableSetting,
    gamma: float,
) -> tuple[list[FactoredOption], list[FactoringSkip]]:
    """The portable versions of ``source_options`` (from the ``source`` domain, a :class:`PortableDomain`),
    and the options left out and why; :func:`carried` takes them to each test domain.

    An option without a φ is left out as :func:`~factoring.options.apply_factoring` leaves it; ``gamma``
    is the learner's discount (the classifier's executions are the learner's option outcomes).
    """
    frame = source.portable_frame()  # type: ignore[attr-defined]
    options: list[FactoredOption] = []
    skips: list[FactoringSkip] = []
    for option in source_options:
        phi = factored_sets.get(option.name)
        if phi is None:
            skips.append(FactoringSkip(option.name, "no factored state set learned for this option"))
            continue
        if setting.initiation == "classifier":
            made = portable_option(option, frozenset(phi), frame, "projected")
            if isinstance(made, FactoredOption):
                made = classified_initiation(made, source, gamma)
        else:
            made = portable_option(option, frozenset(phi), frame, setting.initiation)
        (skips if isinstance(made, FactoringSkip) else options).append(made)  # type: ignore[arg-type]
    return options, skips


def carried(
    options: Sequence[FactoredOption], source: PortableFrame, target: PortableFrame, setting: PortableSetting
) -> list[FactoredOption]:
    """Portable options as a domain with frame ``target`` gets them: by name, or mapped by role."""
    if setting.mapping == "role":
        return [map_by_role(option, source, target) for option in options]
    return list(options)
