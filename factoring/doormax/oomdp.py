"""The OO-MDP description DOORMAX learns over (Diuk, Cohen & Littman 2008; dissertation §2.3.1, §4.2).

An Object-Oriented MDP describes a state as a set of *objects*, each an instance of an *object class* with
named *attributes* (Taxi: ``x, y``; Passenger: ``x, y, inTaxi``). Dynamics are written in terms of
*conditions*: boolean terms over the state such as the relation ``touchE(taxi, wall)`` or the attribute
predicate ``passenger.inTaxi``. For every state the terms give a bit vector, the *condition* of the state,
and DOORMAX learns, per (action, attribute), which *effects* (see :mod:`.effects`) happen under which
conjunctions of those bits.

This module holds only the description types and the state representation; it knows nothing about any
particular environment. Environments reach DOORMAX through an adapter that implements :class:`OODomain`
(see :mod:`factored_skills.adapters.taxi` for gymnasium's Taxi).

Design choices, and why:

* Attributes a domain fixes for a whole episode (wall positions, the taxi's destination) are declared
  ``static`` on their class: they are part of the state (so planning distinguishes destinations) but
  DOORMAX does not try to learn their dynamics. This is the same prior knowledge Diuk's Taxi gives.
* A term is either *global* (``touchE(taxi, wall)``: one bit per state) or *targeted* at a class, in which
  case it is evaluated once per object of that class (``facing(agent, this key)``). An object's condition
  is the global bits followed by the bits of the terms targeted at its class, so one learner per
  (action, class, attribute) generalises over all objects of a class, as OO-MDP effects are class-level.
* States are immutable and hashable (the planner keys tables by them); unchanged objects are shared
  between a state and its successors so long runs stay small in memory.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

from factoring.doormax.effects import ARITHMETIC, ASSIGNMENT, EffectType


@dataclass(frozen=True)
class ObjectClass:
    """An OO-MDP object class: its name, its attributes in order, and which of them are static.

    ``static`` attributes never change within an episode (a wall's position); DOORMAX predicts them as
    unchanged instead of learning them.
    """

    name: str
    attributes: tuple[str, ...]
    static: frozenset[str] = frozenset()
    _index: dict[str, int] = field(init=False, repr=False, compare=False, hash=False)
    _dynamic: tuple[int, ...] = field(init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "attributes", tuple(self.attributes))
        object.__setattr__(self, "static", frozenset(self.static))
        if not self.name:
            raise ValueError("an object class needs a non-empty name")
        if len(set(self.attributes)) != len(self.attributes):
            raise ValueError(f"class {self.name!r} repeats an attribute: {self.attributes}")
        unknown = self.static - set(self.attributes)
        if unknown:
            raise ValueError(f"class {self.name!r}: static attributes {sorted(unknown)} are not attributes")
        object.__setattr__(self, "_index", {a: i for i, a in enumerate(self.attributes)})
        dynamic = tuple(i for i, a in enumerate(self.attributes) if a not in self.static)
        object.__setattr__(self, "_dynamic", dynamic)

    def index(self, attribute: str) -> int:
        """Position of ``attribute`` in this class's value tuples."""
        try:
            return self._index[attribute]
        except KeyError:
            raise KeyError(f"class {self.name!r} has no attribute {attribute!r}") from None

    @property
    def dynamic_indices(self) -> tuple[int, ...]:
        """Positions of the attributes DOORMAX learns (the non-static ones)."""
        return self._dynamic


@dataclass(frozen=True)
class OOObject:
    """One object of a state: a unique name, its class and its attribute values (in class order)."""

    name: str
    cls: ObjectClass = field(compare=False, repr=False)
    values: tuple[Any, ...]
    _hash: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", tuple(self.values))
        if len(self.values) != len(self.cls.attributes):
            raise ValueError(
                f"object {self.name!r} of class {self.cls.name!r} has {len(self.values)} values for "
                f"{len(self.cls.attributes)} attributes {self.cls.attributes}"
            )
        object.__setattr__(self, "_hash", hash((self.name, self.values)))

    def __hash__(self) -> int:  # computed once: states hash their objects often
        return self._hash

    @property
    def class_name(self) -> str:
        return self.cls.name

    def get(self, attribute: str) -> Any:
        """The value of one attribute, by name."""
        return self.values[self.cls.index(attribute)]

    def with_values(self, values: Sequence[Any]) -> OOObject:
        return OOObject(self.name, self.cls, tuple(values))


class OOState:
    """An immutable, hashable OO-MDP state: the objects of one domain with their attribute values.

    Two states are equal when they hold the same objects (by name, in the same order) with equal values.
    The hash is computed once, because the learner and planner key dictionaries by states.
    """

    __slots__ = ("objects", "_hash", "_by_name", "_by_class", "_memo")

    def __init__(self, objects: Iterable[OOObject]):
        objs = tuple(objects)
        names = [o.name for o in objs]
        if len(set(names)) != len(names):
            raise ValueError(f"object names must be unique within a state, got {names}")
        self.objects: tuple[OOObject, ...] = objs
        self._hash = hash(objs)
        self._by_name: dict[str, int] | None = None
        self._by_class: dict[str, tuple[OOObject, ...]] | None = None
        self._memo: dict[str, Any] | None = None

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if not isinstance(other, OOState):
            return NotImplemented
        return self._hash == other._hash and self.objects == other.objects

    def __repr__(self) -> str:
        parts = ", ".join(f"{o.name}{o.values}" for o in self.objects)
        return f"OOState({parts})"

    def __len__(self) -> int:
        return len(self.objects)

    def object(self, name: str) -> OOObject:
        """The object called ``name``."""
        if self._by_name is None:
            self._by_name = {o.name: i for i, o in enumerate(self.objects)}
        try:
            return self.objects[self._by_name[name]]
        except KeyError:
            raise KeyError(f"no object named {name!r} in this state") from None

    def of_class(self, class_name: str) -> tuple[OOObject, ...]:
        """All objects of one class, in state order (empty if there are none)."""
        by_class = self._by_class
        if by_class is not None:
            return by_class.get(class_name, ())
        if self._by_class is None:
            groups: dict[str, list[OOObject]] = {}
            for o in self.objects:
                groups.setdefault(o.cls.name, []).append(o)
            self._by_class = {k: tuple(v) for k, v in groups.items()}
        return self._by_class.get(class_name, ())

    def value(self, object_name: str, attribute: str) -> Any:
        return self.object(object_name).get(attribute)

    def release(self) -> None:
        """Drop the indexes and derived data this state built for itself (they are rebuilt on demand).

        Long runs keep many states alive (DOORMAX's tabular memory); their caches would dominate memory.
        """
        self._by_name = self._by_class = self._memo = None

    def derived(self, key: str, compute: Callable[[OOState], Any]) -> Any:
        """``compute(self)``, memoised under ``key``: for data terms derive from the (immutable) state,
        such as the set of wall cells, so that several terms do not each rebuild it."""
        if self._memo is None:
            self._memo = {}
        try:
            return self._memo[key]
        except KeyError:
            value = self._memo[key] = compute(self)
            return value

    def replace(self, updates: dict[int, tuple[Any, ...]]) -> OOState:
        """A new state with the objects at the given positions given new value tuples."""
        if not updates:
            return self
        objs = list(self.objects)
        for i, values in updates.items():
            objs[i] = objs[i].with_values(values)
        return OOState(objs)

    def set(self, object_name: str, attribute: str, value: Any) -> OOState:
        """A new state with one attribute of one object changed (convenient for hand-made domains)."""
        self.object(object_name)  # builds the index and validates the name
        assert self._by_name is not None
        i = self._by_name[object_name]
        obj = self.objects[i]
        values = list(obj.values)
        values[obj.cls.index(attribute)] = value
        return self.replace({i: tuple(values)})


@dataclass(frozen=True)
class Term:
    """A boolean condition of the OO-MDP: a relation between objects or a predicate on an attribute.

    ``holds(state)`` for a global term; for a term with ``target_class`` set, ``holds(state, obj)`` is
    evaluated for every object ``obj`` of that class and joins only those objects' conditions.

    ``reads`` optionally names the classes whose objects the term looks at (a targeted term also reads
    its target). When every term says so, conditions are cached on those objects alone, so a state that
    differs only in objects no term reads (the noisy sensors of §4.5) costs no new condition evaluation.
    """

    name: str
    holds: Callable[..., bool]
    target_class: str | None = None
    reads: tuple[str, ...] | None = None


@dataclass(frozen=True)
class OOMDPDescription:
    """Everything DOORMAX is told about a domain: classes, condition terms, actions, effect types, R_max.

    ``reward_max`` is the R-max prior: an upper bound on any one-step reward, used as the value of
    unknown transitions (planning treats them as leading to an absorbing state worth
    ``reward_max / (1 - gamma)``).
    """

    classes: tuple[ObjectClass, ...]
    terms: tuple[Term, ...]
    actions: tuple[str, ...]
    reward_max: float
    effect_types: tuple[EffectType, ...] = (ARITHMETIC, ASSIGNMENT)
    _classes: dict[str, ObjectClass] = field(init=False, repr=False, compare=False, hash=False)
    _global: tuple[Term, ...] = field(init=False, repr=False, compare=False, hash=False)
    _targeted: dict[str, tuple[Term, ...]] = field(init=False, repr=False, compare=False, hash=False)
    _reads: frozenset[str] | None = field(init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        for name in ("classes", "terms", "actions", "effect_types"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        if not self.actions:
            raise ValueError("an OO-MDP description needs at least one action")
        if len(set(self.actions)) != len(self.actions):
            raise ValueError(f"action names must be unique, got {self.actions}")
        classes = {c.name: c for c in self.classes}
        if len(classes) != len(self.classes):
            raise ValueError("object class names must be unique")
        term_names = [t.name for t in self.terms]
        if len(set(term_names)) != len(term_names):
            raise ValueError(f"term names must be unique, got {term_names}")
        for t in self.terms:
            if t.target_class is not None and t.target_class not in classes:
                raise ValueError(f"term {t.name!r} targets unknown class {t.target_class!r}")
        if not self.effect_types:
            raise ValueError("an OO-MDP description needs at least one effect type")
        if len({e.name for e in self.effect_types}) != len(self.effect_types):
            raise ValueError("effect type names must be unique")
        if not (isinstance(self.reward_max, (int, float)) and math.isfinite(self.reward_max)):
            raise ValueError(f"reward_max must be a finite number, got {self.reward_max!r}")
        object.__setattr__(self, "_classes", classes)
        object.__setattr__(self, "_global", tuple(t for t in self.terms if t.target_class is None))
        targeted = {c: tuple(t for t in self.terms if t.target_class == c) for c in classes}
        object.__setattr__(self, "_targeted", targeted)
        reads: frozenset[str] | None = None
        if all(t.reads is not None for t in self.terms):
            reads = frozenset(
                c for t in self.terms for c in (*(t.reads or ()), t.target_class) if c is not None
            )
            unknown_reads = reads - set(classes)
            if unknown_reads:
                raise ValueError(f"terms read unknown classes {sorted(unknown_reads)}")
        object.__setattr__(self, "_reads", reads)

    def object_class(self, name: str) -> ObjectClass:
        try:
            return self._classes[name]
        except KeyError:
            raise KeyError(f"no object class named {name!r}") from None

    @property
    def read_classes(self) -> frozenset[str] | None:
        """The classes the terms read, if every term declares it (else None: they may read anything)."""
        return self._reads

    def has_targeted_terms(self, class_name: str) -> bool:
        return bool(self._targeted.get(class_name))

    @property
    def global_terms(self) -> tuple[Term, ...]:
        return self._global

    def condition_terms(self, class_name: str) -> tuple[Term, ...]:
        """The terms, in bit order, of the condition of an object of ``class_name``."""
        return self._global + self._targeted.get(class_name, ())

    def global_condition(self, state: OOState) -> int:
        """The global condition bits of ``state`` (bit i = global term i holds)."""
        bits = 0
        for i, term in enumerate(self._global):
            if term.holds(state):
                bits |= 1 << i
        return bits

    def object_condition(self, state: OOState, obj: OOObject, global_bits: int) -> int:
        """The condition of ``obj`` in ``state``: the global bits, then its class's targeted terms."""
        targeted = self._targeted.get(obj.cls.name)
        if not targeted:
            return global_bits
        bits = global_bits
        offset = len(self._global)
        for j, term in enumerate(targeted):
            if term.holds(state, obj):
                bits |= 1 << (offset + j)
        return bits

    def check_state(self, state: OOState) -> None:
        """Raise ValueError unless every object of ``state`` belongs to a class of this description."""
        for o in state.objects:
            known = self._classes.get(o.cls.name)
            if known is None or known.attributes != o.cls.attributes:
                raise ValueError(f"object {o.name!r} has class {o.cls.name!r}, not one of this description's")


class OODomain(Protocol):
    """What an environment adapter offers DOORMAX: its description and an episodic step interface.

    ``step`` returns ``(next_state, reward, terminated, truncated)`` as gymnasium does; ``terminated``
    means the MDP reached an absorbing state, ``truncated`` only that the episode was cut short.
    """

    description: OOMDPDescription

    def reset(self, *, seed: int | None = None) -> OOState: ...

    def step(self, action: int) -> tuple[OOState, float, bool, bool]: ...


class EnvOODomain:
    """An :class:`OODomain` over an episodic env with gymnasium's ``reset`` / ``step`` (held in ``env``).

    ``reset`` and ``step`` pass through to the env and read each observation with :meth:`oo_state`, the
    one thing an adapter (the grid's, gymnasium's Taxi) says for itself beside its ``description``; the
    core stays free of env packages, as it only calls the two methods.
    """

    env: Any
    description: OOMDPDescription

    def oo_state(self, observation: Any) -> OOState:
        """The OO state the env is in, given its latest observation."""
        raise NotImplementedError

    def reset(self, *, seed: int | None = None) -> OOState:
        observation, _ = self.env.reset(seed=seed)
        return self.oo_state(observation)

    def step(self, action: int) -> tuple[OOState, float, bool, bool]:
        observation, reward, terminated, truncated, _ = self.env.step(int(action))
        return self.oo_state(observation), float(reward), bool(terminated), bool(truncated)
