"""Learned binding: which object class plays which part in an option, found from its executions.

Carrying a factored option from one task to another means deciding which of the target's objects plays
the part the source's object played: ``placePan`` moves *a pan* onto *a burner*, ``placeMug`` *a mug*
into *a sink*. Rather than a table written by hand, the binding reads the options' logged executions
over lifted variables (:mod:`factoring.lifted`):

1. **effects**: the variables that changed in at least half of the option's completed executions, each
   with the value it most often ends at; egocentric variables (``distance``, ``visible``, ``bearing``)
   are left out, since the agent's walking changes them for every object;
2. **roles**: the option's *object* is the class of its effects (``Pan`` for ``placePan``; ``Fridge`` for
   ``openFridge``); its *target* is the class its end state names (the relation ``Pan.on.StoveBurner``
   ends at 1: ``StoveBurner``), none for a pick-up;
3. **signature**: the effects with the object's class written ``<object>`` and the target's ``<target>``
   (``{<object>.isPickedUp = 0, <object>.on.<target> = 1}``), so it says what the option does whatever
   it does it to;
4. **matching**: each source option is bound to the target option whose signature shares the largest
   fraction of entries (Jaccard index; ties and no overlap leave it unbound), and the classes follow:
   the source's object class to the target's object class, target to target (``Pan`` → ``Mug``,
   ``StoveBurner`` → ``Sink``). The binding is one to one, for options and classes alike (a match that
   would break that is left unbound), and classes are swapped, so no two variables of a state meet under
   one name.

:func:`carry_bound` renames a factored option's variables by that class map and gives it the bound
target option's name. The executions are read from any log of ``(start, end)`` rows; :func:`execution_log`
gives the exhaustive one of a tabulated domain (every option run once from every state it may start in;
the domains are deterministic).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from factoring.domain import Domain, observation_matrix
from factoring.execution import compile_options, option_outcomes
from factoring.options import ExecutableOption, FactoredOption, State, canonical_variables
from factoring.stops import EPISODE_END, TERMINATED

__all__ = [
    "ClassBinding",
    "OptionRoles",
    "bind_options",
    "carry_bound",
    "execution_log",
    "match_roles",
    "option_roles",
]

OBJECT, TARGET = "<object>", "<target>"


@dataclass(frozen=True)
class OptionRoles:
    """What an option does, read from its executions (module docstring)."""

    name: str
    object_class: str | None
    target_class: str | None
    signature: frozenset[tuple[str, float]]


@dataclass(frozen=True)
class ClassBinding:
    """Source option -> target option, and source class -> target class (a swap, both directions)."""

    options: dict[str, str]
    classes: dict[str, str]

    def record(self) -> dict[str, object]:
        """Plain data for ``summary.json``."""
        return {"options": dict(self.options), "classes": dict(self.classes)}

    def rename(self, variable: str) -> str:
        """``variable`` with its class (and a relation's target class) renamed; option-named prefixes too."""
        parts = variable.split(".")
        if parts[0] in self.options:
            return ".".join([self.options[parts[0]], *parts[1:]])
        parts[0] = self.classes.get(parts[0], parts[0])
        if len(parts) == 3 and parts[1] == "on":
            parts[2] = self.classes.get(parts[2], parts[2])
        return ".".join(parts)


def execution_log(
    domain: Domain, options: Sequence[ExecutableOption], gamma: float = 0.9
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per option: the observations where each completed execution (its β or the goal reached) started and
    ended in ``domain``."""
    observations = observation_matrix(domain)
    compiled = compile_options(options, domain.variable_names, observations)
    outcomes = option_outcomes(domain.transition_table(), compiled, gamma)
    log = {}
    for o, name in enumerate(compiled.names):
        starts = np.flatnonzero(compiled.available[o])
        starts = starts[np.isin(outcomes.reason[o, starts], (TERMINATED, EPISODE_END))]
        log[name] = (observations[starts], observations[outcomes.end[o, starts]])
    return log


def option_roles(
    name: str,
    starts: np.ndarray,
    ends: np.ndarray,
    variable_names: Sequence[str],
    referents: Mapping[str, Mapping[float, tuple[str, ...]]],
    egocentric: Sequence[str],
    classes: frozenset[str],
) -> OptionRoles:
    """The roles and signature of one option from its executions (``starts[i]`` -> ``ends[i]`` rows).

    Only variables of the object ``classes`` (the part of a name before the first dot) count: the agent's
    pose is nobody's role.
    """
    effects: dict[str, float] = {}
    if len(starts):
        changed = ends != starts
        for j, variable in enumerate(variable_names):
            if variable.partition(".")[0] not in classes or variable.rsplit(".", 1)[-1] in egocentric:
                continue
            if 2 * int(changed[:, j].sum()) < len(starts):
                continue
            values, counts = np.unique(ends[changed[:, j], j], return_counts=True)
            effects[variable] = float(values[np.argmax(counts)])
    classes = Counter(v.partition(".")[0] for v in effects)
    object_class = min(classes, key=lambda c: (-classes[c], c)) if classes else None
    named = sorted(
        {c for v, value in effects.items() for c in referents.get(v, {}).get(value, ())} - {object_class}
    )
    target_class = named[0] if len(named) == 1 else None
    swap = {c: r for c, r in ((object_class, OBJECT), (target_class, TARGET)) if c is not None}
    signature = frozenset((ClassBinding({}, swap).rename(v), value) for v, value in effects.items())
    return OptionRoles(name, object_class, target_class, signature)


def _roles(domain: Domain, options: Sequence[ExecutableOption], gamma: float) -> list[OptionRoles]:
    log = execution_log(domain, options, gamma)
    referents = getattr(domain, "value_referents", dict)()
    egocentric = getattr(domain, "egocentric_attributes", ())
    classes = frozenset(getattr(domain, "object_classes", {}).values())
    names = domain.variable_names
    return [option_roles(n, s, e, names, referents, egocentric, classes) for n, (s, e) in log.items()]


def bind_options(
    source: Domain,
    source_options: Sequence[ExecutableOption],
    target: Domain,
    target_options: Sequence[ExecutableOption],
    gamma: float = 0.9,
) -> ClassBinding:
    """The binding of ``source_options`` (run in ``source``) to ``target_options`` (run in ``target``):
    :func:`match_roles` of their roles read from the exhaustive logs."""
    return match_roles(_roles(source, source_options, gamma), _roles(target, target_options, gamma))


def match_roles(source: Sequence[OptionRoles], target: Sequence[OptionRoles]) -> ClassBinding:
    """Each source option bound to the target option of the most similar signature (module docstring).

    The binding is one to one. A target option that best matches two source options binds neither (which
    of them it stands for is not told by the logs), and a source option whose classes would send one
    class to two, or two classes to one, is left unbound, the options bound before it keeping theirs
    (source options in the order given).
    """
    theirs = list(target)
    matches: list[tuple[OptionRoles, OptionRoles]] = []
    for mine in source:
        scores = [
            (len(mine.signature & t.signature) / len(mine.signature | t.signature), t)
            for t in theirs
            if mine.signature | t.signature
        ]
        best = max((s for s, _ in scores), default=0.0)
        winners = [t for s, t in scores if s == best]
        if best > 0.0 and len(winners) == 1:
            matches.append((mine, winners[0]))
    chosen = Counter(t.name for _, t in matches)
    options: dict[str, str] = {}
    classes: dict[str, str] = {}
    for mine, theirs_ in matches:
        if chosen[theirs_.name] > 1:
            continue
        pairs = [
            (a, b)
            for a, b in ((mine.object_class, theirs_.object_class), (mine.target_class, theirs_.target_class))
            if a is not None and b is not None
        ]
        images = {a: b for a, b in pairs}
        merged = {**classes, **images}
        consistent = len(images) == len(pairs) or all(images[a] == b for a, b in pairs)
        if not consistent or any(classes.get(a, b) != b for a, b in pairs):
            continue  # one class to two
        if len(set(merged.values())) != len(merged):
            continue  # two classes to one
        options[mine.name] = theirs_.name
        classes = merged
    swapped = dict(classes)
    for a, b in classes.items():
        if a != b and b not in classes:
            swapped[b] = a
    return ClassBinding(options, {a: b for a, b in swapped.items() if a != b})


def carry_bound(
    options: Sequence[FactoredOption], binding: ClassBinding
) -> tuple[list[FactoredOption], dict[str, str]]:
    """The options renamed by ``binding`` (module docstring), and those left out (why)."""
    carried: list[FactoredOption] = []
    dropped: dict[str, str] = {}
    for option in options:
        name = binding.options.get(option.name)
        if name is None:
            dropped[option.name] = "no option of the target binds to it (no matching effects)"
            continue
        names = [binding.rename(v) for v in option.factored_state_set]
        policy_names = tuple(binding.rename(v) for v in option.policy_variables)
        if len(set(names)) != len(names) or len(set(policy_names)) != len(policy_names):
            dropped[option.name] = f"renaming merges variables: {sorted(names)}"
            continue
        phi = canonical_variables(names)
        order = [names.index(v) for v in phi]

        def states(values: frozenset[State], order: list[int] = order) -> frozenset[State]:
            return frozenset(tuple(s[i] for i in order) for s in values)

        carried.append(
            FactoredOption(
                name=name,
                factored_state_set=phi,
                initiation_set=states(option.initiation_set),
                policy=dict(option.policy),
                termination_set=states(option.termination_set),
                policy_variables=policy_names,
                source_variables=tuple(binding.rename(v) for v in option.source_variables),
            )
        )
    return carried, dropped
