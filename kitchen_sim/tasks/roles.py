"""Carrying one task's factored skills to another task by role (the cross-task experiment's mapping).

A skill of the source task maps to the target task's skill of the same *role*: same stage, same kind
(pick-up → pick-up, place → place, open → open; ``pickupPan`` → ``pickupMug``, ``placePan`` →
``placeMug``). A source skill with no such counterpart is dropped (there is nothing for it to do), and
a target skill with none (``openFridge`` when the source has no openable receptacle) is not offered: the
agent gets only what it carried over.

Variables are renamed by role too. Each stage's object type and target type trade places with the
target task's: for ``PanToStove`` → ``MugToSink``, ``Pan`` ↔ ``Mug`` and ``StoveBurner`` ↔ ``Sink``
(a swap, so no two variables of one state get the same name). A renamed object is then matched to an
instance in the target kitchen: the same suffix if that kitchen has it (``Mug_2``), else the
unsuffixed name (``Sink`` for ``StoveBurner_1``), else the first instance (``Mug_1`` for ``Pan``).
``<Object>.parentReceptacle`` holds a receptacle *type* code
(:data:`~kitchen_sim.tasks.base.RECEPTACLE_TYPES`), so its values trade places the same way (``1``
StoveBurner ↔ ``2`` Sink): "the pan rests on a burner" becomes "the mug rests in the sink". Every other
value (``visible``, ``distance``, ``bearing``, ``isPickedUp``, ``isOpen``) means the same for any
object and is kept. A carried option whose renamed variables collide (two source burners both becoming
the one ``Sink``) is left out, with the reason.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from factoring.options import FactoredOption, State, canonical_variables
from kitchen_sim.tasks import get_task
from kitchen_sim.tasks.base import RECEPTACLE_TYPES, KitchenTask

__all__ = ["RoleMap", "role_map"]


@dataclass(frozen=True)
class RoleMap:
    """How a source task's skills, object types and receptacle codes map onto a target task's."""

    source: str
    target: str
    skills: dict[str, str]
    """Source skill name → target skill name (only skills with a counterpart)."""
    types: dict[str, str]
    """Type swap, both directions (``Pan`` → ``Mug`` and ``Mug`` → ``Pan``)."""
    codes: dict[int, int]
    """``parentReceptacle`` code swap, both directions."""

    def record(self) -> dict[str, object]:
        """Plain data for ``summary.json``."""
        return {
            "source": self.source,
            "target": self.target,
            "skills": dict(self.skills),
            "types": dict(self.types),
            "receptacle_codes": {str(k): v for k, v in self.codes.items()},
        }

    def rename(self, variable: str, target_groups: Iterable[str]) -> str:
        """The target name of ``variable`` (module docstring), matched to the target kitchen's groups."""
        group, dot, attribute = variable.partition(".")
        kind, underscore, suffix = group.partition("_")
        if not dot or kind not in self.types:
            return variable
        new = self.types[kind]
        present = set(target_groups)
        for candidate in (new + underscore + suffix, new, new + "_1"):
            if candidate in present:
                return f"{candidate}.{attribute}"
        return f"{new}{underscore}{suffix}.{attribute}"

    def carry(
        self, options: Sequence[FactoredOption], target_variables: Sequence[str]
    ) -> tuple[list[FactoredOption], dict[str, str]]:
        """The options renamed for the target kitchen with ``target_variables``, and those left out (why)."""
        groups = {name.partition(".")[0] for name in target_variables}
        carried: list[FactoredOption] = []
        dropped: dict[str, str] = {}
        for option in options:
            name = self.skills.get(option.name)
            if name is None:
                dropped[option.name] = f"no skill of its role in {self.target}"
                continue
            result = self._carry_one(option, name, groups)
            if isinstance(result, str):
                dropped[name] = result
            else:
                carried.append(result)
        return carried, dropped

    def _carry_one(self, option: FactoredOption, name: str, groups: set[str]) -> FactoredOption | str:
        sets_vars = [self.rename(v, groups) for v in option.factored_state_set]
        policy_vars = [self.rename(v, groups) for v in option.policy_variables]
        for renamed in (sets_vars, policy_vars):
            if len(set(renamed)) != len(renamed):
                return f"role renaming merges variables: {sorted(renamed)}"
        phi = canonical_variables(sets_vars)
        order = [sets_vars.index(v) for v in phi]
        set_codes = self._code_columns(option.factored_state_set)
        policy_codes = self._code_columns(option.policy_variables)

        def states(values: Iterable[State]) -> frozenset[State]:
            return frozenset(tuple(self._value(s, i, set_codes) for i in order) for s in values)

        policy = {
            tuple(self._value(key, i, policy_codes) for i in range(len(key))): action
            for key, action in option.policy.items()
        }
        return FactoredOption(
            name=name,
            factored_state_set=phi,
            initiation_set=states(option.initiation_set),
            policy=policy,
            termination_set=states(option.termination_set),
            policy_variables=tuple(policy_vars),
            source_variables=tuple(self.rename(v, groups) for v in option.source_variables),
        )

    @staticmethod
    def _code_columns(variables: Sequence[str]) -> frozenset[int]:
        return frozenset(i for i, v in enumerate(variables) if v.endswith(".parentReceptacle"))

    def _value(self, state: State, i: int, code_columns: frozenset[int]) -> object:
        value = state[i]
        if i in code_columns:
            return type(value)(self.codes.get(int(value), int(value)))  # type: ignore[call-arg]
        return value


def _swap(pairs: Iterable[tuple[object, object]]) -> dict:
    table: dict = {}
    for a, b in pairs:
        if a != b:
            table[a], table[b] = b, a
    return table


def role_map(source: str | KitchenTask, target: str | KitchenTask) -> RoleMap:
    """The role mapping from ``source``'s skills to ``target``'s (module docstring)."""
    source, target = get_task(source), get_task(target)
    wanted: Mapping[tuple[int, str], str] = {(s.stage, s.kind): s.name for s in target.skills()}
    skills = {s.name: wanted[(s.stage, s.kind)] for s in source.skills() if (s.stage, s.kind) in wanted}
    stages = list(zip(source.stages, target.stages))
    types = _swap([(a.obj, b.obj) for a, b in stages] + [(a.target, b.target) for a, b in stages])
    codes = _swap((RECEPTACLE_TYPES.index(a.target), RECEPTACLE_TYPES.index(b.target)) for a, b in stages)
    return RoleMap(source.name, target.name, skills, types, codes)
