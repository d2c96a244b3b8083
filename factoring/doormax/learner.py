"""DOORMAX: learning the effects of actions in a deterministic OO-MDP (Diuk, Cohen & Littman 2008).

For every (action, object class, attribute) DOORMAX keeps, for each effect type (see :mod:`.effects`),
at most ``k`` *predictions* ``(effect, conjunction)``: "under conditions matching this conjunction the
action applies this effect". A transition ``s --a--> s'`` teaches it, for each object ``o`` and attribute:

* **no change** — ``cond(s, o)`` is stored as a *failure condition* of (a, class, attribute). Failure
  conditions are remembered exactly, never generalised: DOORMAX learns conjunctions from positive examples
  only, and "the action did nothing here" is the negative case (moving into a wall).
* **a change** — every effect type that can explain it yields an effect; the prediction with that effect
  has its conjunction generalised to also cover ``cond(s, o)`` (or a new prediction is made). A type is
  dropped for good when it cannot explain a change, when it needs more than ``k`` different effects, or
  when two of its predictions have overlapping conjunctions (one condition, two effects of one type).

**Unlearnable (action, attribute).** DOORMAX's assumption is that each (action, attribute)'s dynamics
form a tree of conditions with one deterministic effect per leaf. When the observations break it — the
same condition seen both with and without a change, or every effect type dropped — the (action, class,
attribute) is *declared unlearnable*, with the reason, and from then on it is predicted by a flat,
tabular model of the observed transitions (keyed by the full state; unseen states are unknown). This is
what happens with noisy or stochastic variables, the failure the dissertation describes in §4.5:
"In non-deterministic domains it is not possible to represent the transition dynamics in this way and so
the correct dynamics cannot be learned". It never raises.

**Rewards and termination** are learned the same way (the dissertation's DOORMAX is given no reward
function; Diuk's is): per action, and separately for transitions that changed nothing and those that
changed the state (an illegal pickup and a legal one differ exactly there), each distinct
``(reward, terminated)`` outcome gets a conjunction over the *global* condition bits of the state *and*
of the next state. Rewards are functions of ``(s, a, s')``; the next state's bits make "entered the goal"
one literal, ``on(agent, goal)`` after the step, instead of a disjunction over the directions it can
be entered from. Overlapping conjunctions for different outcomes declare that (action, branch)
unlearnable and it falls back to the tabular model.

**Prediction.** An attribute is predicted unchanged if its condition is a failure condition, else by the
effect of the matching predictions if all effect types that match agree; otherwise it is *unknown*. A
transition is known only if every attribute and the outcome are known; the planner treats unknown
transitions optimistically (R-max). In a deterministic domain every transition already observed is
predicted exactly (failures are exact, conjunctions keep covering their examples, and contradictions
move the attribute to the exact tabular model).
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass
from typing import Any

from factoring.doormax.attribute_model import TABULAR, UNKNOWN, AttributeModel
from factoring.doormax.conjunction import condition_literals
from factoring.doormax.oomdp import OOMDPDescription, OOObject, OOState
from factoring.doormax.outcome_model import OutcomeModel
from factoring.doormax.tabular_memory import TabularMemory

# AttributeModel, OutcomeModel, TabularMemory, UNKNOWN and TABULAR live in their own modules since
# they were split out of this one; importing them from here keeps working.


@dataclass(frozen=True)
class Prediction:
    """A predicted transition: the next state, the reward and whether the next state is absorbing."""

    next_state: OOState
    reward: float
    terminated: bool


@dataclass(frozen=True)
class LearnedEffect:
    """One prediction of DOORMAX, readable: ``effect_type`` ``effect`` happens when ``condition`` holds."""

    effect_type: str
    effect: Hashable
    condition: dict[str, bool]
    pattern: str


class DoormaxLearner:
    """The DOORMAX transition, reward and termination model of one OO-MDP description.

    ``observe`` learns from one transition; ``predict`` gives a :class:`Prediction` or ``None`` when the
    transition is unknown. ``version(action)`` increases whenever what the model predicts for that
    action may have changed, so a planner can cache predictions per action.
    """

    def __init__(self, description: OOMDPDescription, *, k: int = 3, max_cached_conditions: int = 200_000):
        if k < 1:
            raise ValueError(f"k (maximum effects per effect type) must be >= 1, got {k}")
        self.description = description
        self.k = k
        self.max_cached_conditions = max_cached_conditions
        n_actions = len(description.actions)
        self._attributes: dict[tuple[int, str, int], AttributeModel] = {}
        self._outcomes: dict[tuple[int, bool], OutcomeModel] = {}
        self._memory = TabularMemory()
        self._tabular_classes: dict[int, set[str]] = {}  # action -> classes with an unlearnable attribute
        self._tabular_outcomes: set[int] = set()  # actions with an unlearnable reward / termination
        self._versions = [0] * n_actions
        self._bits_cache: dict[OOState, tuple[int, tuple[int, ...], tuple[int, ...]]] = {}
        # conditions keyed by the objects the terms read (when the description says which those are)
        self._read_cache: dict[tuple[OOObject, ...], tuple[int, dict[str, int]]] = {}
        self._positions: dict[tuple[int, ...], tuple[int, ...]] = {}
        self.n_observations = 0

    # ----------------------------------------------------------------------------------- conditions
    def conditions(self, state: OOState) -> tuple[int, tuple[int, ...], tuple[int, ...]]:
        """The global condition bits of ``state``, the positions of its objects that have attributes to
        learn, and those objects' conditions (cached per state)."""
        cached = self._bits_cache.get(state)
        if cached is not None:
            return cached
        desc = self.description
        objects = state.objects
        positions = tuple(i for i, o in enumerate(objects) if o.cls.dynamic_indices)
        positions = self._positions.setdefault(positions, positions)  # one shared tuple per object layout
        reads = desc.read_classes
        if reads is None:
            g = desc.global_condition(state)
            bits = tuple(desc.object_condition(state, objects[i], g) for i in positions)
        else:
            key = tuple(o for o in objects if o.cls.name in reads)
            base = self._read_cache.get(key)
            if base is None:
                g = desc.global_condition(state)
                targeted = {
                    o.name: desc.object_condition(state, o, g)
                    for o in key
                    if desc.has_targeted_terms(o.cls.name)
                }
                if len(self._read_cache) >= self.max_cached_conditions:
                    self._read_cache.clear()
                base = self._read_cache[key] = (g, targeted)
            g, targeted = base
            bits = tuple(targeted.get(objects[i].name, g) for i in positions)
        state.release()  # the bits are what the learner needs; the state's own caches can go
        if len(self._bits_cache) >= self.max_cached_conditions:
            self._bits_cache.clear()
        cached = self._bits_cache[state] = (g, positions, bits)
        return cached

    def _action(self, action: int | str) -> int:
        if isinstance(action, str):
            try:
                return self.description.actions.index(action)
            except ValueError:
                known = self.description.actions
                raise ValueError(f"unknown action {action!r}; actions are {known}") from None
        a = int(action)
        if not 0 <= a < len(self.description.actions):
            raise ValueError(f"action {action} is out of range 0..{len(self.description.actions) - 1}")
        return a

    def _attribute_model(self, a: int, class_name: str, index: int) -> AttributeModel:
        key = (a, class_name, index)
        model = self._attributes.get(key)
        if model is None:
            n_bits = len(self.description.condition_terms(class_name))
            model = AttributeModel(self.description.effect_types, self.k, n_bits)
            self._attributes[key] = model
        return model

    def _outcome_model(self, a: int, no_change: bool) -> OutcomeModel:
        model = self._outcomes.get((a, no_change))
        if model is None:
            model = OutcomeModel(2 * len(self.description.global_terms))
            self._outcomes[(a, no_change)] = model
        return model

    # -------------------------------------------------------------------------------------- learning
    def observe(
        self, state: OOState, action: int, next_state: OOState, reward: float, terminated: bool
    ) -> bool:
        """Learn from one transition; returns whether the model (and so maybe the plan) changed."""
        a = self._action(action)
        if len(state.objects) != len(next_state.objects) or [o.name for o in state.objects] != [
            o.name for o in next_state.objects
        ]:
            raise ValueError("a transition must keep the same objects in the same order")
        self.n_observations += 1
        g, positions, object_bits = self.conditions(state)
        changed = False
        for i, bits in zip(positions, object_bits):
            obj = state.objects[i]
            new_values = next_state.objects[i].values
            for j in obj.cls.dynamic_indices:
                model = self._attribute_model(a, obj.cls.name, j)
                was_learnable = model.unlearnable is None
                changed |= model.observe(bits, obj.values[j], new_values[j])
                if was_learnable and model.unlearnable is not None:
                    self._tabular_classes.setdefault(a, set()).add(obj.cls.name)
        no_change = next_state == state
        outcome_model = self._outcome_model(a, no_change)
        was_learnable = outcome_model.unlearnable is None
        outcome_bits = self._outcome_bits(g, next_state)
        changed |= outcome_model.observe(outcome_bits, (float(reward), bool(terminated)))
        if was_learnable and outcome_model.unlearnable is not None:
            self._tabular_outcomes.add(a)
        mode_changed = self._memory.add((state, a), (next_state, float(reward), bool(terminated)))
        if mode_changed and (a in self._tabular_classes or a in self._tabular_outcomes):
            changed = True
        if changed:
            self._versions[a] += 1
        return changed

    def _outcome_bits(self, global_bits: int, next_state: OOState) -> int:
        next_bits = self.conditions(next_state)[0]
        return global_bits | next_bits << len(self.description.global_terms)

    def version(self, action: int) -> int:
        """A counter that increases whenever the predictions for ``action`` may have changed."""
        return self._versions[action]

    # ------------------------------------------------------------------------------------ prediction
    def predict(self, state: OOState, action: int) -> Prediction | None:
        """The predicted transition from ``state`` under ``action``, or None if it is unknown."""
        a = self._action(action)
        tabular: tuple[OOState, float, bool] | None = None
        tabular_looked = False
        classes = self._tabular_classes.get(a)
        if classes:  # fast path: a state never seen with this action cannot be predicted at all
            tabular, tabular_looked = self._memory.mode((state, a)), True
            if tabular is None and any(o.cls.name in classes for o in state.objects):
                return None
        g, positions, object_bits = self.conditions(state)
        updates: dict[int, tuple[Any, ...]] = {}
        for i, bits in zip(positions, object_bits):
            obj = state.objects[i]
            values = None
            for j in obj.cls.dynamic_indices:
                model = self._attributes.get((a, obj.cls.name, j))
                if model is None:
                    return None
                old = obj.values[j]
                new = model.predict(bits, old)
                if new is TABULAR:
                    if not tabular_looked:
                        tabular, tabular_looked = self._memory.mode((state, a)), True
                    if tabular is None:
                        return None
                    new = tabular[0].objects[i].values[j]
                elif new is UNKNOWN:
                    return None
                if new != old:
                    if values is None:
                        values = list(obj.values)
                    values[j] = new
            if values is not None:
                updates[i] = tuple(values)
        next_state = state.replace(updates)
        outcome_model = self._outcomes.get((a, not updates))
        if outcome_model is None:
            return None
        outcome = outcome_model.predict(self._outcome_bits(g, next_state))
        if outcome is TABULAR:
            if not tabular_looked:
                tabular = self._memory.mode((state, a))
            if tabular is None:
                return None
            outcome = (tabular[1], tabular[2])
        elif outcome is UNKNOWN:
            return None
        return Prediction(next_state, outcome[0], outcome[1])

    # --------------------------------------------------------------------------------- introspection
    def _attribute_key(self, action: int | str, class_name: str, attribute: str) -> tuple[int, str, int]:
        cls = self.description.object_class(class_name)
        return self._action(action), class_name, cls.index(attribute)

    def attribute_model(self, action: int | str, class_name: str, attribute: str) -> AttributeModel | None:
        """The raw model of one (action, class, attribute), or None if it was never observed."""
        return self._attributes.get(self._attribute_key(action, class_name, attribute))

    def effects(self, action: int | str, class_name: str, attribute: str) -> list[LearnedEffect]:
        """The predictions DOORMAX holds for (action, class, attribute), with readable conditions."""
        model = self.attribute_model(action, class_name, attribute)
        if model is None or model.unlearnable is not None:
            return []
        names = [t.name for t in self.description.condition_terms(class_name)]
        return [
            LearnedEffect(type_name, effect, conj.literals(names), conj.pattern(len(names)))
            for type_name, preds in model.predictions.items()
            for effect, conj in preds
        ]

    def failure_conditions(self, action: int | str, class_name: str, attribute: str) -> list[dict[str, bool]]:
        """The exact conditions under which the action was seen to leave the attribute unchanged."""
        model = self.attribute_model(action, class_name, attribute)
        if model is None:
            return []
        names = [t.name for t in self.description.condition_terms(class_name)]
        return [condition_literals(bits, names) for bits in sorted(model.failures)]

    @property
    def unlearnable(self) -> dict[tuple[str, str, str], str]:
        """``{(action, class, attribute): reason}`` for every attribute DOORMAX gave up on."""
        out = {}
        for (a, class_name, j), model in sorted(self._attributes.items()):
            if model.unlearnable is not None:
                attribute = self.description.object_class(class_name).attributes[j]
                out[(self.description.actions[a], class_name, attribute)] = model.unlearnable
        return out

    @property
    def unlearnable_outcomes(self) -> dict[tuple[str, str], str]:
        """``{(action, "no change" | "change"): reason}`` for reward/termination models given up on."""
        return {
            (self.description.actions[a], "no change" if no_change else "change"): model.unlearnable
            for (a, no_change), model in sorted(self._outcomes.items())
            if model.unlearnable is not None
        }

    def outcome_term_names(self) -> list[str]:
        """Names of the outcome condition bits: the global terms, then ``next <term>`` for the next state."""
        names = [t.name for t in self.description.global_terms]
        return names + [f"next {n}" for n in names]

    def outcomes(self, action: int | str, no_change: bool) -> dict[tuple[float, bool], dict[str, bool]]:
        """The learned ``{(reward, terminated): condition}`` of one (action, branch)."""
        model = self._outcomes.get((self._action(action), no_change))
        if model is None or model.unlearnable is not None:
            return {}
        names = self.outcome_term_names()
        return {outcome: conj.literals(names) for outcome, conj in model.outcomes.items()}

    def summary(self) -> dict[str, Any]:
        """A JSON-friendly picture of the learned model: effects, failure counts, unlearnable parts."""
        attributes = {}
        for (a, class_name, j), model in sorted(self._attributes.items()):
            attribute = self.description.object_class(class_name).attributes[j]
            key = f"{self.description.actions[a]} {class_name}.{attribute}"
            if model.unlearnable is not None:
                attributes[key] = {"unlearnable": model.unlearnable}
                continue
            attributes[key] = {
                "effects": [
                    {"type": e.effect_type, "effect": e.effect, "condition": e.condition}
                    for e in self.effects(a, class_name, attribute)
                ],
                "failure_conditions": len(model.failures),
                "removed_effect_types": dict(model.removed),
            }
        return {
            "observations": self.n_observations,
            "attributes": attributes,
            "unlearnable_outcomes": {f"{k[0]} ({k[1]})": v for k, v in self.unlearnable_outcomes.items()},
        }
