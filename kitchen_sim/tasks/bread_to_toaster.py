"""``BreadToToaster``: pick up a loaf of bread and put it in the toaster's slot (on its top).

Hosted by the layouts with both Bread and a Toaster (the Toaster is built as a receptacle).
"""

from __future__ import annotations

from kitchen_sim.tasks.base import KitchenTask, Stage

__all__ = ["BREAD_TO_TOASTER"]

BREAD_TO_TOASTER = KitchenTask(
    name="BreadToToaster",
    stages=(Stage("Bread", "Toaster"),),
    description="pick up a loaf of bread and put it in the toaster",
)
