"""``AppleInFridge``: open the fridge, pick up an apple, put it on the fridge's shelf.

The Fridge is built hollow, with a shelf and a door (:mod:`kitchen_sim.furniture`); the task adds
AI2-THOR's ``OpenObject`` and ``CloseObject`` actions, and the skill ``openFridge`` before
``pickupApple`` and ``placeApple``. A closed fridge takes nothing; the apple may be picked up before
or after the door is opened. Hosted by the layouts with an Apple.
"""

from __future__ import annotations

from kitchen_sim.tasks.base import KitchenTask, Stage

__all__ = ["APPLE_IN_FRIDGE"]

APPLE_IN_FRIDGE = KitchenTask(
    name="AppleInFridge",
    stages=(Stage("Apple", "Fridge"),),
    description="open the fridge, pick up an apple and put it in the fridge",
)
