"""The kitchen's tasks: one module per task, and the registry mapping a task name to its task.

=================  ======================================================  ====================
name               goal                                                    skills (options)
=================  ======================================================  ====================
``PanToStove``     the pan on a stove burner (dissertation §4.6)           pickupPan, placePan
``MugToSink``      a mug in the sink                                       pickupMug, placeMug
``BreadToToaster`` a loaf of bread in the toaster                          pickupBread,
                                                                           placeBread
``AppleInFridge``  an apple on the fridge's shelf (``OpenObject`` first)   openFridge,
                                                                           pickupApple,
                                                                           placeApple
=================  ======================================================  ====================

Each is registered with gymnasium as ``FactoredSkills/Kitchen<name>-v0`` (:mod:`kitchen_sim`; the former
``KitchenSim-<name>-v0`` still works, with a ``DeprecationWarning``); which stored
layouts host each task is data (:func:`scenes.kitchen_dataset.kitchen_task_split`), checked by
planning in :mod:`kitchen_sim.tasks.hosting`. A new task is one module here and one line in
:data:`TASKS`. See :mod:`kitchen_sim.tasks.base` for what a task is.
"""

from __future__ import annotations

from kitchen_sim.tasks.apple_in_fridge import APPLE_IN_FRIDGE
from kitchen_sim.tasks.base import KitchenTask, Skill, Stage
from kitchen_sim.tasks.bread_to_toaster import BREAD_TO_TOASTER
from kitchen_sim.tasks.mug_to_sink import MUG_TO_SINK
from kitchen_sim.tasks.pan_to_stove import PAN_TO_STOVE, PAN_TO_STOVE_ANYWHERE

__all__ = [
    "APPLE_IN_FRIDGE",
    "BREAD_TO_TOASTER",
    "MUG_TO_SINK",
    "PAN_TO_STOVE",
    "PAN_TO_STOVE_ANYWHERE",
    "TASKS",
    "KitchenTask",
    "Skill",
    "Stage",
    "get_task",
]

#: Task name -> task, in the order of the table above.
TASKS: dict[str, KitchenTask] = {
    task.name: task for task in (PAN_TO_STOVE, MUG_TO_SINK, BREAD_TO_TOASTER, APPLE_IN_FRIDGE)
}


def get_task(task: str | KitchenTask) -> KitchenTask:
    """The task named ``task`` (a :class:`KitchenTask` is returned as is); ``ValueError`` naming the known ones."""
    if isinstance(task, KitchenTask):
        return task
    try:
        return TASKS[task]
    except (KeyError, TypeError):
        raise ValueError(f"unknown kitchen task {task!r} (tasks: {', '.join(TASKS)})") from None
