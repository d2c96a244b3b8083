"""The methods a transfer experiment compares, one class each, and the registry every experiment reads.

A *method* turns what has been learned so far and a test domain into the options that learn there: the
learned φ applied to the options (``factored``), a φ of its own (the oracle's, or random sets), or options
that ignore φ (the test domain's optimal options, none, the source options unchanged). Each class carries
its name (the key in ``summary.json``), the label its curves get in figures and its one-sentence glossary
entry, so a new method is one class here plus one line in :data:`METHODS`; every experiment, table,
figure and glossary then has it.

A method sees the experiment through a :class:`TestBed`: the test domains, the source options, how a φ
becomes the tested options in test domain ``j`` (projected own options, transferred options, options
carried across tasks), how one learning run in test domain ``j`` is made, the domain whose rules are the
truth for ``j``, the variables a random φ is drawn from, and the learned φ at the number of training tasks
being evaluated. :func:`compare` runs a list of methods on one bed with common random numbers: every
learning run in test domain ``j`` draws from the bed's generator for ``j``, whichever method it evaluates.

Two kinds of method:

- ``uses_history = False`` (baselines and fixed-φ controls): evaluated once per seed; their numbers are
  repeated under every number of training tasks in the tables;
- ``uses_history = True`` (the learned φ and the controls matched to it): evaluated after every number of
  training tasks, from the φ learned by then (:attr:`TestBed.learned`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from factoring.controls import effects_only
from factoring.domain import Domain
from factoring.execution import initiable_nowhere
from factoring.options import ExecutableOption, Option, on_shared_variables, unfactored
from factoring.phi_scores import oracle_of, random_sets

__all__ = [
    "BASELINES",
    "CONTROLS",
    "EffectsOnlyPhi",
    "HISTORY_CONTROLS",
    "HandFrame",
    "METHODS",
    "AllVariables",
    "Factored",
    "Method",
    "NoOptions",
    "OraclePhi",
    "Perfect",
    "PhiMethod",
    "RandomPhi",
    "SizeMatchedRandomPhi",
    "TestBed",
    "Unfactored",
    "applicable",
    "compare",
    "compared",
    "glossary",
    "initiable_nowhere",
    "label",
    "matched",
    "method",
    "once",
    "oracle_of",
    "register",
    "unregister",
]

PhiSets = Mapping[str, frozenset[str]]


@dataclass(eq=False)
class TestBed:
    """An experiment's test domains as the methods see them (module docstring).

    Only ``test``, ``source_options`` and ``learn`` are always needed; the φ methods need ``factor``,
    ``oracle`` and ``pool``, the random ones ``draw``, the history methods ``learned``.
    """

    __test__ = False  # not a pytest test class

    test: Sequence[Domain]
    """The test domains (``j`` indexes them)."""
    source_options: Sequence[Option]
    """The options that are transferred: the first training domain's."""
    learn: Callable[[int, Sequence[ExecutableOption], PhiSets | None], np.ndarray]
    """One learning run in test domain ``j`` with the options (and the φ that made them, or None):
    its ``(episodes,)`` rewards."""
    factor: Callable[[int, PhiSets], list[ExecutableOption]] | None = None
    """The options tested in test domain ``j`` when φ is the given sets."""
    oracle: Callable[[int], PhiSets] | None = None
    """The ground truth's φ for test domain ``j`` (:func:`oracle_of` makes one from the truth domains)."""
    pool: Callable[[int], Sequence[str]] | None = None
    """The variables a random or all-variables φ for test domain ``j`` is made of."""
    draw: Callable[[int, int], np.random.Generator] | None = None
    """The generator of a random φ for test domain ``j``, on a method's stream (``RandomPhi.stream``)."""
    carry: Callable[[list[ExecutableOption]], list[ExecutableOption]] = list
    """The source options made usable in the test task (across tasks: by role); identity within a task."""
    learned: PhiSets | None = None
    """The learned φ after the number of training tasks being evaluated (history methods)."""
    learned_effects: PhiSets | None = None
    """What the φ learner says each option changes, at the same number of tasks
    (:func:`factoring.controls.learned_effects`)."""
    hand_frame: Callable[[int], PhiSets] | None = None
    """φ of a hand-given agent space for test domain ``j`` (:mod:`factoring.agent_space`); None: no frame."""


class Method:
    """One compared method (module docstring): a name, a label, a glossary line and its options."""

    name: ClassVar[str]
    label: ClassVar[str]
    glossary: ClassVar[str]
    uses_history: ClassVar[bool] = False
    may_start_nowhere: ClassVar[bool] = False
    """True when its options may be initiable in no state of a test domain (then :func:`compare` reuses
    the ``none`` run)."""
    requires: ClassVar[tuple[str, ...]] = ()
    """Optional :class:`TestBed` fields it needs: without them :func:`compare` leaves it out."""

    def applies(self, bed: TestBed) -> bool:
        """Whether the method can run on ``bed`` (every field it :attr:`requires` is set)."""
        return all(getattr(bed, name) is not None for name in self.requires)

    def options_for(self, bed: TestBed, j: int) -> tuple[list[ExecutableOption], PhiSets | None]:
        """The options learning in test domain ``j``, and the φ that made them (None: no φ)."""
        raise NotImplementedError


class PhiMethod(Method):
    """A method that is a φ: its options are the bed's options factored with :meth:`sets`."""

    def sets(self, bed: TestBed, j: int) -> PhiSets:
        raise NotImplementedError

    def options_for(self, bed: TestBed, j: int) -> tuple[list[ExecutableOption], PhiSets | None]:
        if bed.factor is None:
            raise ValueError(f"{self.name}: this test bed cannot factor options")
        sets = self.sets(bed, j)
        return bed.factor(j, sets), sets


class Factored(PhiMethod):
    name = "factored"
    label = "factored"
    glossary = (
        "the learned φ (the experiment's φ learner: Algorithm 1's trees or the conditional-independence"
        " learner; grouped by Algorithm 2 where set) applied to the options."
    )
    uses_history = True

    def sets(self, bed: TestBed, j: int) -> PhiSets:
        if bed.learned is None:
            raise ValueError("the factored method needs the learned phi")
        return bed.learned


class Perfect(Method):
    name = "perfect"
    label = "perfect options"
    glossary = "the test domain's own optimal options (an upper bound on options)."

    def options_for(self, bed: TestBed, j: int) -> tuple[list[ExecutableOption], PhiSets | None]:
        return list(bed.test[j].optimal_options()), None


class NoOptions(Method):
    name = "none"
    label = "no options"
    glossary = "primitive actions only, Q-learning (the lower bound)."

    def options_for(self, bed: TestBed, j: int) -> tuple[list[ExecutableOption], PhiSets | None]:
        return [], None


class Unfactored(Method):
    """The source options without factoring, read over all they share with the test domain by name
    (:func:`factoring.options.on_shared_variables`, after carrying by role across tasks): source variables
    the test domain lacks (kitchen objects it does not hold, flags of key colours it does not use) are
    projected out, test variables the source never had are not read. An option starts wherever the shared
    values match its initiation set, so nowhere where they never recur (a redundant wall distance measures
    another wall in every layout); an option sharing no variable is left out.
    """

    name = "unfactored"
    label = "unfactored options"
    glossary = (
        "the first training domain's options without factoring, over every variable the test domain shares"
        " with it by name: they start wherever those variables' values match their initiation set."
    )
    may_start_nowhere = True

    def options_for(self, bed: TestBed, j: int) -> tuple[list[ExecutableOption], PhiSets | None]:
        names = bed.test[j].variable_names
        carried = bed.carry([unfactored(o) for o in bed.source_options])
        shared = (on_shared_variables(option, names) for option in carried)
        return [option for option in shared if option is not None], None


class OraclePhi(PhiMethod):
    name = "oracle"
    label = "oracle phi"
    glossary = (
        "φ = each option's ground truth for the use the experiment makes of φ: effects ∪ preconditions"
        " where φ projects initiation and termination, the policy truth where the policy reads φ."
    )

    def sets(self, bed: TestBed, j: int) -> PhiSets:
        if bed.oracle is None:
            raise ValueError("this test bed has no truth: the oracle cannot run on it")
        return bed.oracle(j)


class RandomPhi(PhiMethod):
    name = "random"
    label = "random phi, oracle size"
    glossary = (
        "per option, as many variables as the oracle's φ, drawn uniformly: the true size, no information."
    )
    stream: ClassVar[int] = 2
    """The key of its draws (``("test", j, stream)``), apart from the learning runs' streams."""

    def sizes(self, bed: TestBed, j: int) -> PhiSets:
        """The φ whose sizes the draw matches."""
        return OraclePhi().sets(bed, j)

    def sets(self, bed: TestBed, j: int) -> PhiSets:
        if bed.draw is None or bed.pool is None:
            raise ValueError(f"{self.name}: this test bed cannot draw random phi")
        return random_sets(self.sizes(bed, j), bed.pool(j), bed.draw(j, self.stream))


class SizeMatchedRandomPhi(RandomPhi):
    name = "random_matched"
    label = "random phi, learned size"
    glossary = (
        "per option, as many variables as the learned φ has after the same number of training tasks, drawn"
        " uniformly per seed: what the learned φ's size is worth without its choice of variables."
    )
    uses_history = True
    stream = 3

    def sizes(self, bed: TestBed, j: int) -> PhiSets:
        return Factored().sets(bed, j)


class AllVariables(PhiMethod):
    name = "all_variables"
    label = "all variables"
    glossary = (
        "φ = every variable, for every option: transfer with the same initiation, termination and policy"
        " machinery but no factoring."
    )

    def sets(self, bed: TestBed, j: int) -> PhiSets:
        if bed.pool is None:
            raise ValueError("this test bed has no variable pool: all-variables phi cannot run on it")
        every = frozenset(bed.pool(j))
        return {option: every for option in OraclePhi().sets(bed, j)}


class EffectsOnlyPhi(PhiMethod):
    name = "effects_only"
    label = "effects-only phi"
    glossary = (
        "the learned φ after the same number of training tasks cut down to what the learner says the option"
        " changes: what the learned conditions (preconditions, parents) add."
    )
    uses_history = True

    def sets(self, bed: TestBed, j: int) -> PhiSets:
        if bed.learned is None or bed.learned_effects is None:
            raise ValueError("the effects-only control needs the learned phi and its effects")
        return effects_only(bed.learned, bed.learned_effects)


class HandFrame(PhiMethod):
    name = "hand_frame"
    label = "hand-given frame"
    glossary = (
        "φ = the hand-given agent space's variables for every option (the portable frame or class-level"
        " variables the reading supplies), no trees and no learning; only where such a frame exists."
    )
    requires = ("hand_frame",)

    def sets(self, bed: TestBed, j: int) -> PhiSets:
        if bed.hand_frame is None:
            raise ValueError("this test bed has no hand-given frame: the hand-frame control does not apply")
        return bed.hand_frame(j)


#: The baselines: methods that ignore φ.
BASELINES: tuple[Method, ...] = (Perfect(), NoOptions(), Unfactored())
#: The controls of φ itself that do not depend on what was learned, tested the same way as the learned φ.
CONTROLS: tuple[Method, ...] = (OraclePhi(), RandomPhi(), AllVariables(), HandFrame())
#: Every built-in method beside the learned φ evaluated once per seed, in table order.
METHODS: tuple[Method, ...] = BASELINES + CONTROLS
#: The controls matched to the learned φ: evaluated after every number of training tasks.
HISTORY_CONTROLS: tuple[Method, ...] = (SizeMatchedRandomPhi(), EffectsOnlyPhi())

#: The registry every experiment reads (through :func:`compared`, :func:`once`, :func:`matched`), in
#: table order. A new method is one class above and one entry here (or :func:`register` at run time).
_REGISTRY: list[Method] = [*METHODS, *HISTORY_CONTROLS]


def register(new: Method) -> Method:
    """Add a method to the registry (every experiment run in this process then evaluates it); returns it.

    Methods registered at run time reach the in-process and forked executors; a method meant for every
    executor belongs in :data:`_REGISTRY`.
    """
    if not isinstance(new, Method) or not getattr(new, "name", ""):
        raise TypeError("register() takes a Method instance with a name")
    if new.name in ("factored", *(m.name for m in _REGISTRY)):
        raise ValueError(f"a method named {new.name!r} is already registered")
    _REGISTRY.append(new)
    return new


def unregister(name: str) -> None:
    """Remove a method added by :func:`register` (the built-in ones stay)."""
    if name in {m.name for m in (*METHODS, *HISTORY_CONTROLS)}:
        raise ValueError(f"{name!r} is a built-in method")
    _REGISTRY[:] = [m for m in _REGISTRY if m.name != name]


def compared() -> tuple[Method, ...]:
    """Every registered method beside the learned φ, in table order."""
    return tuple(_REGISTRY)


def once() -> tuple[Method, ...]:
    """The registered methods evaluated once per seed (``uses_history`` false)."""
    return tuple(m for m in _REGISTRY if not m.uses_history)


def matched() -> tuple[Method, ...]:
    """The registered methods evaluated after every number of training tasks (``uses_history`` true)."""
    return tuple(m for m in _REGISTRY if m.uses_history)


def applicable(methods: Sequence[Method], fields: Iterable[str] = ()) -> tuple[Method, ...]:
    """``methods`` that apply where the optional :class:`TestBed` fields ``fields`` are set."""
    return tuple(m for m in methods if set(m.requires) <= set(fields))


def _everything() -> dict[str, Method]:
    return {m.name: m for m in (Factored(), *_REGISTRY)}


def method(name: str) -> Method:
    """The registered method called ``name`` (``factored`` included)."""
    known = _everything()
    if name not in known:
        raise ValueError(f"unknown method {name!r} (known: {', '.join(known)})")
    return known[name]


def label(name: str) -> str:
    """The plot label of a registered method (the name itself for anything else)."""
    known = _everything()
    return known[name].label if name in known else name


def glossary() -> dict[str, str]:
    """Name -> one-sentence definition, for the learned φ and every registered method."""
    return {name: m.glossary for name, m in _everything().items()}


def compare(bed: TestBed, methods: Sequence[Method]) -> dict[str, np.ndarray]:
    """Learning curves ``(test domains, episodes)`` of each method on ``bed``, in the order given.

    Where none of a method's options can start in any state of a test domain (unfactored options where
    the values of the variables shared with the first training domain never recur), its run *is* the run
    without options — the learners choose among the primitives and the
    initiable options only, from the same random numbers — so an already-learned ``none`` curve is
    reused instead of learning it twice. A method that does not apply to ``bed`` (:meth:`Method.applies`)
    has no curves.
    """
    methods = [m for m in methods if m.applies(bed)]
    curves: dict[str, list[np.ndarray]] = {m.name: [] for m in methods}
    for j, test in enumerate(bed.test):
        for m in methods:
            options, sets = m.options_for(bed, j)
            reusable = m.may_start_nowhere and len(curves.get("none", ())) == j + 1
            if reusable and initiable_nowhere(test, options):
                curves[m.name].append(curves["none"][j])
                continue
            curves[m.name].append(bed.learn(j, options, sets))
    return {name: np.vstack(values) for name, values in curves.items()}
