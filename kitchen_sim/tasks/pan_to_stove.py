"""``PanToStove``: the dissertation's §4.6 task — pick up the pan, put it on a stove burner.

Every stored layout hosts it (the layout sampler's validator is this task's plan). With
``put_anywhere=True`` (:data:`PAN_TO_STOVE_ANYWHERE`) the pan may also go back onto a counter, which
multiplies the reachable states and aliases many of them; the experiments use :data:`PAN_TO_STOVE`.
"""

from __future__ import annotations

import dataclasses

from kitchen_sim.tasks.base import KitchenTask, Stage

__all__ = ["PAN_TO_STOVE", "PAN_TO_STOVE_ANYWHERE"]

PAN_TO_STOVE = KitchenTask(
    name="PanToStove",
    stages=(Stage("Pan", "StoveBurner"),),
    description="pick up the pan and put it on a stove burner",
)
PAN_TO_STOVE_ANYWHERE = dataclasses.replace(PAN_TO_STOVE, put_anywhere=True)
