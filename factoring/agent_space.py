"""The hand-given agent space and the policy truth of portable options (:mod:`factoring.portable`).

A portable option's sets and policy read only the part of φ its domain's :class:`~factoring.portable.
PortableFrame` calls portable: the object flags, and of the egocentric object variables the option's
*targets* (those locating an object whose flag the option sets). Two φ follow from that frame without
any learning:

- :func:`hand_frame_sets`: φ = every portable variable of the frame, for every option — what the frame
  alone hands an option (Konidaris & Barto 2007's agent space, given by hand rather than learned). The
  portable reading keeps of it the flags and the option's targets, so the options it makes are the ones a
  learned φ containing the whole frame would make;
- :func:`class_frame_sets`: the same for a domain read through object-class variables
  (:mod:`factoring.lifted`): φ = every class-level variable (each class's egocentric attributes of its
  nearest instance, its flags, its relations ``C.on.R``), i.e. every variable but the agent's own pose —
  what the class-level reading hands an option in any layout;
- :func:`portable_policy_sets`: the policy truth (:mod:`factoring.policy_truth`, π*-irrelevance) searched
  over the option's **portable inputs** only (flags and its targets), over the source domain and every
  test domain together — the truth of the use the portable reading makes of φ. Carried by role, a test
  domain's names are read as the source domain's names of the same role (:class:`RoleRenamed`), so one
  projected policy is checked in every domain it is carried to. The option's targets are always in the
  set (a portable option without one is skipped).

:func:`portable_policy_truths` returns the :class:`~factoring.policy_truth.PolicyTruth` records; where no
subset of the portable inputs keeps an option in every domain (``kept`` false), the portable reading
cannot reproduce that option from any φ, and the records say so.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from factoring.domain import Domain, TransitionTable
from factoring.options import Option
from factoring.policy_truth import PolicyTruth, policy_truths
from factoring.portable import PortableFrame, effects

__all__ = [
    "RoleRenamed",
    "class_frame_sets",
    "hand_frame_sets",
    "portable_inputs",
    "portable_policy_sets",
    "portable_policy_truths",
]


def hand_frame_sets(options: Sequence[Option], frame: PortableFrame) -> dict[str, frozenset[str]]:
    """φ = the frame's portable variables, for every option (module docstring)."""
    return {option.name: frozenset(frame.portable) for option in options}


def class_frame_sets(
    variables: Sequence[str], classes: Iterable[str], options: Sequence[Option]
) -> dict[str, frozenset[str]]:
    """φ = the ``variables`` named after one of the object ``classes`` (``Pan.distance``, ``Pan.on.Sink``),
    for every option (module docstring)."""
    known = set(classes)
    frame = frozenset(v for v in variables if v.split(".", 1)[0] in known)
    return {option.name: frame for option in options}


def portable_inputs(option: Option, frame: PortableFrame) -> frozenset[str]:
    """What a portable option can read: the frame's flags and the egocentric variables locating an object
    whose flag the option sets (its targets)."""
    changed = set(effects(option))
    flags = {v for v in frame.portable if v not in frame.egocentric}
    targets = {v for v, flag in frame.egocentric.items() if flag in changed}
    return frozenset((flags | targets) & set(option.variables))


@dataclass(frozen=True, eq=False)
class RoleRenamed:
    """``base`` with every variable and option named as the ``source`` frame's name of the same role
    (names without a role, or whose role the source lacks, stay as they are)."""

    base: Domain
    source: PortableFrame

    def _rename(self, name: str) -> str:
        own = self.base.portable_frame().roles  # type: ignore[attr-defined]
        by_role = {role: n for n, role in self.source.roles.items()}
        return by_role.get(own.get(name, ""), name)

    @property
    def variable_names(self) -> tuple[str, ...]:
        return tuple(self._rename(n) for n in self.base.variable_names)

    @property
    def variable_groups(self) -> Mapping[str, str]:
        return {self._rename(n): g for n, g in self.base.variable_groups.items()}

    @property
    def n_actions(self) -> int:
        return self.base.n_actions

    def transition_table(self) -> TransitionTable:
        return self.base.transition_table()

    def observation_table(self) -> np.ndarray | None:
        return self.base.observation_table()

    def observe(self, state: int, rng: np.random.Generator) -> np.ndarray:
        return self.base.observe(state, rng)

    def _renamed(self, options: Sequence[Option]) -> list[Option]:
        return [
            replace(o, name=self._rename(o.name), variables=tuple(self._rename(v) for v in o.variables))
            for o in options
        ]

    def options(self) -> Sequence[Option]:
        return self._renamed(self.base.options())

    def optimal_options(self) -> Sequence[Option]:
        return self._renamed(self.base.optimal_options())


def portable_policy_truths(
    source: Domain, options: Sequence[Option], tests: Sequence[Domain], by_role: bool
) -> dict[str, PolicyTruth]:
    """The policy truth of each of ``options`` (of ``source``) over its portable inputs, kept in
    ``source`` and in every test domain with that domain's optimal option of the same name (of the same
    role with ``by_role``)."""
    frame: PortableFrame = source.portable_frame()  # type: ignore[attr-defined]
    seen = [RoleRenamed(t, frame) if by_role else t for t in tests]
    uses = [(source, list(options))] + [(t, list(t.optimal_options())) for t in seen]
    inputs = {o.name: portable_inputs(o, frame) for o in options}
    found = policy_truths(uses, inputs, candidates=inputs)  # type: ignore[arg-type]
    targets = {o.name: inputs[o.name] & set(frame.egocentric) for o in options}
    return {name: replace(t, variables=t.variables | targets[name]) for name, t in found.items()}


def portable_policy_sets(
    source: Domain, options: Sequence[Option], tests: Sequence[Domain], by_role: bool
) -> dict[str, frozenset[str]]:
    """:func:`portable_policy_truths` as φ sets (the oracle of a portable reading)."""
    return {n: t.variables for n, t in portable_policy_truths(source, options, tests, by_role).items()}
