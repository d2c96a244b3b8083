"""Object-class (lifted) variables: one state vector for any number of instances of a class.

A propositional domain names its variables per instance (``Mug_1.isPickedUp``, ``Mug_2.isPickedUp``,
``StoveBurner_3.distance``). Where a kitchen holds two mugs and either completes the task, no one such
variable changes on every execution of ``pickupMug``, so Algorithm 1 finds nothing and φ is empty; and a
φ over ``Mug_1`` names an object another kitchen may not have. A domain that declares the **class** of
each of its objects (:class:`ObjectClasses`) can be read instead through class-level variables, which
mean the same in every layout whatever the number of instances:

============================  =================================================================
lifted variable               value in a state
============================  =================================================================
``C.<a>``, ``a`` egocentric   attribute ``a`` of the *nearest* instance of class ``C`` (ranked by the
                              first egocentric attribute, e.g. ``distance``; ties to the first name
                              in sorted order): "a Mug: distance / visible / bearing of the nearest"
``C.<a>``, any other ``a``    the largest value over the instances: "some Mug is picked up"
                              (``C.isPickedUp``, which also says the held object's class is ``C``)
``C.on.R``                    1 if some instance of ``C`` rests on an object of class ``R``, else 0:
                              the relation ``on(C, R)``, read from the instance variables whose values
                              name objects (:attr:`ObjectClasses.referents`; the kitchen's
                              ``parentReceptacle``)
other variables               kept as they are (``agent.x``)
============================  =================================================================

Instance ids are used only to **bind** the lifted variables in a given layout (:attr:`LiftedTable.bound`:
which instance of each class the egocentric variables read in each state); φ is learned and stored over
the lifted names, so it carries from a kitchen with one mug to a kitchen with four by name. Each lifted
variable's group (Algorithm 2) is its class, except the relations ``C.on.R``, grouped as ``C.on``: a
kitchen has a relation per receptacle class, and in the class's group they would outnumber the object's
own variables, so that Algorithm 2's threshold would read the count of receptacle classes. The relation ``C.on.R`` names the class ``R``
(:attr:`LiftedTable.referents`): the portable reading (:mod:`factoring.target_view`) then finds an
option's target class from its logged effects and reads ``R.distance`` etc. directly.

The propositional path (instance variables) stays: a domain that declares no classes, like the grid with
its named keys and doors, is read as before.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

__all__ = ["ObjectClasses", "LiftedTable", "lift", "relation_name"]


def relation_name(obj_class: str, receptacle_class: str) -> str:
    """The name of the relation variable ``on(obj_class, receptacle_class)``: ``<C>.on.<R>``."""
    return f"{obj_class}.on.{receptacle_class}"


@dataclass(frozen=True)
class ObjectClasses:
    """What a domain declares to be read through lifted variables (module docstring)."""

    classes: Mapping[str, str]
    """object group (the part of a variable's name before the first dot) -> its class"""
    egocentric: tuple[str, ...] = ()
    """attributes seen from the agent, read from the nearest instance; the first ranks nearness"""
    referents: Mapping[str, Mapping[float, tuple[str, ...]]] = field(default_factory=dict)
    """per instance variable whose values name objects, per value: the object groups it names"""


@dataclass(frozen=True, eq=False)
class LiftedTable:
    """A domain's observations read through its lifted variables."""

    variable_names: tuple[str, ...]
    variable_groups: dict[str, str]
    observations: np.ndarray
    """``obs[latent, lifted variable]`` (float64, read-only)"""
    referents: dict[str, dict[float, tuple[str, ...]]]
    """per relation variable ``C.on.R``: value 1 names the class ``R``"""
    bound: dict[str, np.ndarray]
    """per class with egocentric variables: the instance (index into :attr:`instances`) its variables read,
    per latent state"""
    instances: dict[str, tuple[str, ...]]
    """per class: its object groups in this layout, sorted"""


def _split(name: str) -> tuple[str, str]:
    group, _, attribute = name.partition(".")
    return group, attribute


def lift(
    names: Sequence[str], groups: Mapping[str, str], table: np.ndarray, declared: ObjectClasses
) -> LiftedTable:
    """``table`` (over the instance variables ``names``) read through the lifted variables of ``declared``.

    Raises ``ValueError`` when an egocentric attribute is missing for some instance of a class (the nearest
    instance could not be ranked) or a referent names an object without a class.
    """
    table = np.asarray(table, dtype=np.float64)
    column = {name: j for j, name in enumerate(names)}
    by_class: dict[str, list[str]] = {}
    for group, kind in declared.classes.items():
        by_class.setdefault(kind, []).append(group)
    present = {g for n in names for g in [_split(n)[0]]}
    instances = {c: tuple(sorted(g for g in gs if g in present)) for c, gs in by_class.items()}
    instances = {c: gs for c, gs in instances.items() if gs}
    out_names: list[str] = []
    out_groups: dict[str, str] = {}
    blocks: list[np.ndarray] = []
    referents: dict[str, dict[float, tuple[str, ...]]] = {}
    bound: dict[str, np.ndarray] = {}
    rows = np.arange(table.shape[0])

    def emit(name: str, group: str, values: np.ndarray) -> None:
        out_names.append(name)
        out_groups[name] = group
        blocks.append(values.astype(np.float64))

    for name in names:  # variables of no declared object stay as they are, first
        if _split(name)[0] not in declared.classes:
            emit(name, groups.get(name, _split(name)[0]), table[:, column[name]])
    for kind in sorted(instances):
        members = instances[kind]
        attributes = sorted({_split(n)[1] for n in names if _split(n)[0] in members})
        ego = [a for a in declared.egocentric if a in attributes]
        if ego:
            wanted = [f"{g}.{ego[0]}" for g in members]
            lacking = [w for w in wanted if w not in column]
            if lacking:
                raise ValueError(f"class {kind}: cannot rank its instances, missing {lacking}")
            nearest = np.argmin(table[:, [column[w] for w in wanted]], axis=1)
            bound[kind] = nearest
            for attribute in ego:
                cols = [column.get(f"{g}.{attribute}") for g in members]
                if any(c is None for c in cols):
                    raise ValueError(f"class {kind}: attribute {attribute!r} missing for some instance")
                emit(f"{kind}.{attribute}", kind, table[:, cols][rows, nearest])
        for attribute in attributes:
            if attribute in ego:
                continue
            cols = [column[f"{g}.{attribute}"] for g in members if f"{g}.{attribute}" in column]
            relational = [f"{g}.{attribute}" for g in members if f"{g}.{attribute}" in declared.referents]
            if not relational:
                emit(f"{kind}.{attribute}", kind, table[:, cols].max(axis=1))
                continue
            on: dict[str, np.ndarray] = {}
            for variable in relational:
                values = table[:, column[variable]]
                for value, named in declared.referents[variable].items():
                    for target in named:
                        if target not in declared.classes:
                            raise ValueError(f"{variable} = {value} names {target!r}, which has no class")
                        hit = on.setdefault(declared.classes[target], np.zeros(table.shape[0], dtype=bool))
                        hit |= values == value
            for target_class in sorted(on):
                name = relation_name(kind, target_class)
                emit(name, f"{kind}.on", on[target_class])
                referents[name] = {1.0: (target_class,)}
    observations = np.column_stack(blocks) if blocks else np.zeros((table.shape[0], 0))
    observations.setflags(write=False)
    return LiftedTable(tuple(out_names), out_groups, observations, referents, bound, instances)
