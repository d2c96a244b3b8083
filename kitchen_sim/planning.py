"""Shortest plans of a kitchen task by breadth-first search, and the simulator's solvability check.

The search runs over :class:`kitchen_sim.state.KitchenState` s with the task's own transitions
(:meth:`kitchen_sim.tasks.model.TaskModel.step`: real visibility, closest-object pickup, physics
put-down, only the current stage's object moving, only put-downs that complete a stage). Restricting
keeps the search small and loses nothing that matters: moving other objects never makes these tasks
shorter in these layouts, and the plan is shortest among such plans.

:func:`check_solvable` is the authoritative validity check of a kitchen layout (the sampler's
``validator``): the pan can be reached and picked up, and a burner reached and put on.
:func:`kitchen_sim.tasks.hosting.hosting_problem` applies the same search to every task.
"""

from __future__ import annotations

from collections import deque

from kitchen_sim.dynamics import KitchenDynamics
from kitchen_sim.state import Action, KitchenState, tie_break_order
from kitchen_sim.tasks import PAN_TO_STOVE
from kitchen_sim.tasks.model import TaskModel
from scenes.errors import UnsolvableLayoutError
from scenes.kitchen_layout import KitchenLayout

__all__ = ["check_solvable", "plan_pan_to_stove", "search", "shortest_plan"]


def search(model: TaskModel, start: KitchenState) -> tuple[list[Action] | None, int]:
    """BFS to the task's goal; returns (plan or None, the most stages any reached state had done)."""
    parents: dict[KitchenState, tuple[KitchenState, int] | None] = {start: None}
    queue = deque([start])
    goal = start if model.success(start) else None
    progress = model.current_stage(start)
    order = tie_break_order(len(model.actions))  # the plans of before the renumbering
    while queue and goal is None:
        state = queue.popleft()
        for action in order:
            nxt, _, done = model.step(state, action)
            if nxt in parents:
                continue
            parents[nxt] = (state, action)
            if done:
                goal = nxt
                break
            progress = max(progress, _progress(model, nxt))
            queue.append(nxt)
    if goal is None:
        return None, progress
    plan: list[Action] = []
    node = goal
    while parents[node] is not None:
        node, action = parents[node]
        plan.append(model.actions[action])
    return plan[::-1], len(model.task.stages)


def _progress(model: TaskModel, state: KitchenState) -> int:
    """Stages done, counting half a stage as 'its object is held' (for error messages: 2 per stage)."""
    stage = model.current_stage(state)
    holding = (
        state.held >= 0
        and stage < len(model.task.stages)
        and model.pick_types[state.held] == (model.task.stages[stage].obj)
    )
    return 2 * stage + int(holding)


def shortest_plan(model: TaskModel, start: KitchenState | None = None) -> list[Action] | None:
    """A shortest action list from ``start`` (default: the layout start) to the task's goal, or ``None``."""
    start = model.initial_state() if start is None else start
    model.dynamics.check_state(start)
    plan, _ = search(model, start)
    return plan


def plan_pan_to_stove(dynamics: KitchenDynamics, start: KitchenState | None = None) -> list[Action] | None:
    """A shortest action list taking ``start`` (default: the layout start) to the pan on a burner.

    ``None`` when there is none. ``dynamics`` must be built for the pan task (no extra receptacles).
    """
    return shortest_plan(TaskModel(PAN_TO_STOVE, dynamics, bearing=False), start)


def check_solvable(layout: KitchenLayout) -> None:
    """Raise :class:`UnsolvableLayoutError` unless the pan task can be done from the layout start."""
    model = TaskModel.from_layout(PAN_TO_STOVE, layout, bearing=False)
    try:
        start = model.initial_state()
        if model.success(start):
            raise UnsolvableLayoutError("the Pan already starts on a burner")
        plan, progress = search(model, start)
    finally:
        model.close()
    if plan is None:
        if progress < 1:
            raise UnsolvableLayoutError("the Pan cannot be picked up from any reachable pose")
        raise UnsolvableLayoutError("the Pan can be picked up but put on no stove burner")
