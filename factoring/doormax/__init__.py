"""DOORMAX (Diuk, Cohen & Littman 2008): the OO-MDP baseline of the dissertation (§4.2, §4.5).

The hand-engineered upper bound the factored options are compared against: given object classes,
condition terms and effect types (an :class:`OOMDPDescription`), DOORMAX learns each action's effects on
each attribute as conjunctions of conditions and plans optimistically on the learned model. It learns in
the target domain from scratch; it is not a transfer method.

* :mod:`.oomdp` — the description types and the immutable OO-MDP state;
* :mod:`.effects`, :mod:`.conjunction` — effect types and the conjunction hypotheses;
* :mod:`.learner` — DOORMAX itself (conditions, effects, failure conditions, unlearnable attributes);
* :mod:`.planner` — R-max style value iteration over the model-reachable states;
* :mod:`.agent` — the agent and its loop over an :class:`OODomain`.

This package imports no environment package; adapters translate to it (gymnasium's Taxi:
:mod:`factored_skills.adapters.taxi`; the grid suite: :mod:`minigrid_like.oomdp`).
"""

from __future__ import annotations

from factoring.doormax.agent import DoormaxAgent, RunResult, run_agent
from factoring.doormax.conjunction import Conjunction
from factoring.doormax.effects import ARITHMETIC, ASSIGNMENT, Arithmetic, Assignment, EffectType
from factoring.doormax.learner import DoormaxLearner, LearnedEffect, Prediction
from factoring.doormax.oomdp import (
    EnvOODomain,
    ObjectClass,
    OODomain,
    OOMDPDescription,
    OOObject,
    OOState,
    Term,
)
from factoring.doormax.planner import OptimisticPlanner, Plan

__all__ = [
    "ARITHMETIC",
    "ASSIGNMENT",
    "Arithmetic",
    "Assignment",
    "Conjunction",
    "DoormaxAgent",
    "DoormaxLearner",
    "EffectType",
    "EnvOODomain",
    "LearnedEffect",
    "OODomain",
    "OOMDPDescription",
    "OOObject",
    "OOState",
    "ObjectClass",
    "OptimisticPlanner",
    "Plan",
    "Prediction",
    "RunResult",
    "Term",
    "run_agent",
]
