"""Lifted kitchen variables over the stored layouts: φ is never empty, and bindings are learned across tasks.

Each stored training layout hosting a task is tabulated with lifted variables; every skill is run from
every state it may start in (:func:`factoring.binding.execution_log`) and Algorithm 1 (the kitchen
experiment's trees) reads φ from those executions. With per-instance names a kitchen holding two mugs
gives ``pickupMug`` an empty φ (neither ``Mug_1.isPickedUp`` nor ``Mug_2.isPickedUp`` changes on every
execution); with class-level names none is empty.
"""

from __future__ import annotations

import re
from functools import lru_cache

import numpy as np
import pytest

from factored_skills.experiments.kitchen.settings import KitchenArgs
from factoring.binding import bind_options, carry_bound, execution_log
from factoring.options import apply_factoring
from factoring.trajectories import Trajectories
from kitchen_sim.domain import KitchenDomain
from kitchen_sim.tasks import TASKS
from scenes.kitchen_dataset import kitchen_task_split, load_kitchen_layout


@lru_cache(maxsize=64)
def lifted_domain(ref: str, task: str) -> KitchenDomain:
    return KitchenDomain.from_layout(load_kitchen_layout(ref), name=ref, task=task, variables="lifted")


def hosting(task: str, part: str) -> list[str]:
    return [f"{part}/{i}" for i in kitchen_task_split(task)[part]]


def completions(domain: KitchenDomain) -> Trajectories:
    log = execution_log(domain, domain.options())
    names = tuple(log)
    return Trajectories(
        domain.variable_names,
        names,
        np.vstack([log[n][0] for n in names]),
        np.concatenate([np.full(len(log[n][0]), k) for k, n in enumerate(names)]),
        np.vstack([log[n][1] for n in names]),
    )


@pytest.mark.parametrize("task", sorted(TASKS))
def test_phi_is_never_empty_for_a_skill_that_completes_in_a_stored_training_kitchen(task):
    for ref in hosting(task, "train"):
        log = completions(lifted_domain(ref, task))
        completed = {log.option_names[k] for k in np.unique(log.option)}
        assert completed == {s.name for s in TASKS[task].skills()}, ref
        phi = KitchenArgs().factorer(0).fit(log).factored_sets_
        empty = sorted(o for o in completed if not phi[o])
        assert not empty, f"{ref} {task}: empty phi for {empty}"
        assert not any(re.search(r"_\d+$", v.split(".")[0]) for p in phi.values() for v in p)  # classes only


@pytest.mark.parametrize("source", sorted(TASKS))
def test_the_binding_learned_across_tasks_pairs_pick_up_with_pick_up_and_place_with_place(source):
    train = lifted_domain(hosting(source, "train")[0], source)
    for target in sorted(set(TASKS) - {source}):
        test = lifted_domain(hosting(target, "test")[0], target)
        binding = bind_options(train, train.options(), test, test.options())
        kinds = {
            name: next(k for k in ("pickup", "place", "open") if name.startswith(k))
            for name in binding.options
        }
        assert all(binding.options[s].startswith(kinds[s]) for s in binding.options)
        assert {kinds[s] for s in binding.options} == {"pickup", "place"}
        source_object = TASKS[source].stages[-1].obj
        assert binding.classes[source_object] == TASKS[target].stages[-1].obj
        assert binding.classes[TASKS[source].stages[-1].target] == TASKS[target].stages[-1].target


def test_carried_options_read_the_target_tasks_class_variables():
    train = lifted_domain(hosting("PanToStove", "train")[0], "PanToStove")
    test = lifted_domain(hosting("MugToSink", "test")[0], "MugToSink")
    phi = {
        "pickupPan": {"Pan.isPickedUp", "Pan.distance"},
        "placePan": {"Pan.isPickedUp", "Pan.on.StoveBurner"},
    }
    factored, _ = apply_factoring(train.options(), phi, "projected")
    carried, dropped = carry_bound(factored, bind_options(train, train.options(), test, test.options()))
    assert not dropped
    assert {o.name: o.factored_state_set for o in carried} == {
        "pickupMug": ("Mug.distance", "Mug.isPickedUp"),
        "placeMug": ("Mug.isPickedUp", "Mug.on.Sink"),
    }
    assert all(v in test.variable_names for o in carried for v in o.factored_state_set)
