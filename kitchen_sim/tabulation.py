"""Tabulate one kitchen task on one layout: every reachable state, its transitions and observations.

:func:`tabulate_kitchen` enumerates, breadth first from the layout's start, the states a
:class:`kitchen_sim.tasks.model.TaskModel` can reach, and records the transition table, the named
observation of every state and the skills' initiation and termination masks. The result,
:class:`KitchenTables`, is plain arrays: the factoring core's fast learner runs on it, and PyBullet is
needed only while tabulating.

Why the state space is small
    :meth:`KitchenDynamics.transition` lets the agent pick up and put down *every* small object, so the
    states reachable from a start would number agent poses x every arrangement of every object: far too
    many to tabulate. A task lets only the current stage's object move and accepts only put-downs that
    complete a stage (:mod:`kitchen_sim.tasks.base`), so the states are agent poses x a few arrangements
    (for the pan: where the layout puts it, held, on a burner), and each has an observation of its own.
    ``put_pan_on="any"`` lets the object go back onto any counter: many times more states, many of
    them sharing an observation (an object on two counter slots at the same rounded distance, out of
    view, looks the same), so a Q-table keyed by observation would face an aliased problem.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from factoring.domain import TransitionTable, tabulate
from factoring.lifted import ObjectClasses, lift
from kitchen_sim.geometry import VISIBILITY_DISTANCE
from kitchen_sim.state import KitchenState
from kitchen_sim.tasks import KitchenTask, get_task
from kitchen_sim.tasks.model import RECEPTACLE_CODINGS, TaskModel
from scenes.kitchen_layout import KitchenLayout

__all__ = ["PUT_PAN_ON", "RECEPTACLE_CODINGS", "VARIABLES", "KitchenTables", "tabulate_kitchen"]

PUT_PAN_ON = ("burner", "any")
VARIABLES = ("lifted", "instance")
"""How the observation names objects: by class (:mod:`factoring.lifted`) or per instance (``Mug_2``)."""


@dataclass(frozen=True, eq=False)
class KitchenTables:
    """Everything a layout's tabulation produced (shared by all start views of one layout)."""

    name: str
    """Layout reference, e.g. ``'train/3'``."""
    task: str
    """The task's name, e.g. ``'PanToStove'``."""
    states: tuple[KitchenState, ...]
    """Latent state ``i`` (breadth-first order from the layout's start)."""
    table: TransitionTable
    """Dynamics over the latent states; its initial state is the layout's own start."""
    observations: np.ndarray
    """``obs[latent, variable]`` (float64, read-only)."""
    variable_names: tuple[str, ...]
    variable_groups: dict[str, str]
    actions: tuple[str, ...]
    """AI2-THOR name of each action index."""
    start_indices: np.ndarray
    """Latent indices of the start states (reachable cell x rotation, objects where the layout puts them)."""
    skills: dict[str, tuple[np.ndarray, np.ndarray]]
    """Skill (option) name -> (initiation mask, termination mask) over the latent states, in task order."""
    success: np.ndarray
    """Bool mask: the task is done (terminal, absorbing)."""
    seconds: float
    """Wall time of the tabulation (PyBullet queries included)."""
    referents: dict[str, dict[float, tuple[str, ...]]] = dataclasses.field(default_factory=dict)
    """Per ``parentReceptacle`` variable, per value: the receptacles it names
    (:meth:`TaskModel.value_referents`); lifted: per relation ``C.on.R``, value 1 names the class ``R``."""
    classes: dict[str, str] = dataclasses.field(default_factory=dict)
    """Every object of the layout -> its class (``Mug_2`` -> ``Mug``)."""
    bound: dict[str, np.ndarray] = dataclasses.field(default_factory=dict)
    """Lifted only: per class, the instance (index into ``instances[class]``) its egocentric variables read
    in each latent state (:attr:`factoring.lifted.LiftedTable.bound`)."""
    instances: dict[str, tuple[str, ...]] = dataclasses.field(default_factory=dict)
    """Per class: its objects in this layout, sorted."""
    variables: str = "instance"
    """``'lifted'`` or ``'instance'`` (:data:`VARIABLES`)."""


def tabulate_kitchen(
    layout: KitchenLayout,
    name: str | None = None,
    put_pan_on: str = "burner",
    receptacle_code: str = "type",
    visibility_distance: float = VISIBILITY_DISTANCE,
    max_states: int = 100_000,
    bearing: bool = True,
    task: str | KitchenTask = "PanToStove",
    variables: str = "instance",
) -> KitchenTables:
    """Enumerate ``task``'s states on ``layout`` (module docstring) and tabulate them.

    ``put_pan_on="any"`` lets the task's object go down on any receptacle (any task, despite the name).
    ``variables="lifted"`` reads the observation through object-class variables (:mod:`factoring.lifted`:
    ``Mug.distance`` of the nearest mug, ``Mug.isPickedUp`` when some mug is held, ``Mug.on.Sink``);
    ``"instance"`` names every object (``Mug_2.distance``). Raises ValueError for an unknown option value, a layout that cannot host the task, or more than
    ``max_states`` reachable states.
    """
    if put_pan_on not in PUT_PAN_ON:
        raise ValueError(f"put_pan_on must be one of {PUT_PAN_ON}, got {put_pan_on!r}")
    if receptacle_code not in RECEPTACLE_CODINGS:
        raise ValueError(f"receptacle_code must be one of {RECEPTACLE_CODINGS}, got {receptacle_code!r}")
    if variables not in VARIABLES:
        raise ValueError(f"variables must be one of {VARIABLES}, got {variables!r}")
    if variables == "lifted" and receptacle_code != "type":
        raise ValueError("lifted variables read receptacle type codes: use receptacle_code='type'")
    task = get_task(task)
    if put_pan_on == "any":
        task = dataclasses.replace(task, put_anywhere=True)
    label = name or layout.name
    started = time.perf_counter()
    model = TaskModel.from_layout(
        task,
        layout,
        visibility_distance=visibility_distance,
        receptacle_code=receptacle_code,
        bearing=bearing,
    )
    try:
        states, table = tabulate(model.initial_state(), model.step, len(model.actions), max_states=max_states)
        index = {state: i for i, state in enumerate(states)}
        starts = model.start_states()
        unreached = [s[:3] for s in starts if s not in index]
        if unreached:
            raise ValueError(f"layout {label}: start poses not reachable: {unreached[:5]}")
        observations = np.array([model.observation(s) for s in states], dtype=np.float64)
        observations.setflags(write=False)
        skills = model.skill_masks(states)
        success = np.array([model.success(s) for s in states])
        success.setflags(write=False)
        names, groups = model.variable_names, dict(model.variable_groups)
        referents = model.value_referents()
        classes = dict(model.object_types)
    finally:
        model.close()
    bound: dict[str, np.ndarray] = {}
    instances: dict[str, tuple[str, ...]] = {}
    if variables == "lifted":
        egocentric = ("distance", "visible", "bearing") if bearing else ("distance", "visible")
        lifted = lift(names, groups, observations, ObjectClasses(classes, egocentric, referents))
        names, groups, observations = lifted.variable_names, lifted.variable_groups, lifted.observations
        referents, bound, instances = lifted.referents, lifted.bound, lifted.instances
    start_indices = np.array([index[s] for s in starts], dtype=np.int64)
    start_indices.setflags(write=False)
    return KitchenTables(
        name=label,
        task=task.name,
        states=tuple(states),
        table=table,
        observations=observations,
        variable_names=names,
        variable_groups=groups,
        actions=tuple(a.name for a in task.actions),
        start_indices=start_indices,
        skills=skills,
        success=success,
        seconds=time.perf_counter() - started,
        referents=referents,
        classes=classes,
        bound=bound,
        instances=instances,
        variables=variables,
    )
