"""``MugToSink``: pick up a mug and put it in the sink (the Sink is built as a receptacle).

Hosted by the layouts with a Mug (every layout has a Sink); with two mugs, either one will do.
"""

from __future__ import annotations

from kitchen_sim.tasks.base import KitchenTask, Stage

__all__ = ["MUG_TO_SINK"]

MUG_TO_SINK = KitchenTask(
    name="MugToSink",
    stages=(Stage("Mug", "Sink"),),
    description="pick up a mug and put it in the sink",
)
