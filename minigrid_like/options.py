"""The optimal options of a grid layout, with task-ordered initiation and termination (§3.1.1).

Every grid domain poses the same four tasks in a fixed order — get key A, open door A, get key B, open
door B — before the walk to the goal. The options are named by colour like the variables:
``get<Colour>Key`` and ``open<Colour>Door``.

Following §3.1.1, each option is learned at the point of the task sequence where it is needed, so its
initiation and termination sets carry that order: with the latent flags ``(hasKeyA, doorAOpen, hasKeyB,
doorBOpen)``, the option of task ``i`` (0-3) is initiable in the reachable states whose flags are exactly
"the first ``i`` tasks done" and terminates in those with the first ``i + 1`` done. For example
``getBlueKey`` (blue = pair B) has the initiation set ``(x*, y*, d*, 1, 1, 0, 0)`` and the termination set
``(x*, y*, d*, 1, 1, 1, 0)``: it is only initiable after the first pair is done.

The policies are shortest paths to the termination states on a NetworkX graph of the layout's latent
transition graph (:func:`factoring.shortest_paths.shortest_path_option`); the goal task has no option, as
in the dissertation (the agent walks to the goal with primitives). Where the policy is defined is the
``policy_scope``:

- ``"reachable"`` (default): every reachable state that leads to the option's terminal states — §3.1's
  "a policy for all reachable states that lead to the relevant terminal locations". For task ``i`` that is
  every state with fewer than ``i + 1`` tasks done, so e.g. ``getBlueKey`` (pair B) run from the start
  fetches key A and opens door A on its way. The initiation set still carries the task order; the wider
  policy matters once a factored option's initiation set ``I*`` is wider than ``I``.
- ``"stage"``: only the initiation set (the option cannot run outside its own task).

When door options become initiable is the ``door_initiation``:

- ``"key_held"`` (default): as above, ``open<C>Door`` of task ``i`` is initiable once the first ``i``
  tasks are done (its key held);
- ``"key_stage"``: one stage earlier as well — also while its key is still to be fetched (dissertation
  p. 20, the ``(0, 0)`` row), so that executions start both with and without the key and the trees can
  learn ``has<C>Key`` as the door's precondition. The policy is then defined there too (the shortest
  path fetches the key on its way), whatever the ``policy_scope`` (a policy always covers its initiation set).

Options are keyed by the domain's observed state (global state plus any local view or redundant
variables), so they can be projected onto any φ of those names.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from factoring.domain import TransitionTable
from factoring.options import Option
from factoring.shortest_paths import shortest_path_option
from minigrid_like.core import KeyDoorWorld

__all__ = ["DOOR_INITIATIONS", "TASK_COUNT", "optimal_options", "task_names", "task_stage"]

TASK_COUNT = 4
"""Tasks before the goal: get key A, open door A, get key B, open door B."""
DOOR_INITIATIONS = ("key_held", "key_stage")
"""When door options are initiable (module docstring)."""


def task_names(colour_a: str, colour_b: str) -> tuple[str, str, str, str]:
    """Option names in task order, e.g. ``('getRedKey', 'openRedDoor', 'getBlueKey', 'openBlueDoor')``."""
    a, b = colour_a.capitalize(), colour_b.capitalize()
    return (f"get{a}Key", f"open{a}Door", f"get{b}Key", f"open{b}Door")


def task_stage(world: KeyDoorWorld) -> np.ndarray:
    """Per latent state, how many tasks are done (0-4), or -1 for flags out of task order.

    The layouts force the order (key B lies behind door A, door B needs key B), so -1 does not occur in a
    sampled layout; it is kept so an unusual layout cannot put a state into the wrong option.
    """
    flags = world.state_array[:, 3:7]
    stage = np.full(world.n_states, -1, dtype=np.int64)
    for done in range(TASK_COUNT + 1):
        pattern = np.array([1] * done + [0] * (TASK_COUNT - done))
        stage[(flags == pattern).all(axis=1)] = done
    return stage


def optimal_options(
    world: KeyDoorWorld,
    table: TransitionTable,
    observations: np.ndarray,
    variable_names: Sequence[str],
    policy_scope: str = "reachable",
    door_initiation: str = "key_held",
) -> tuple[Option, ...]:
    """The four task-ordered shortest-path options of ``world`` over the observed ``variable_names``."""
    if policy_scope not in ("reachable", "stage"):
        raise ValueError(f"policy_scope must be 'reachable' or 'stage', got {policy_scope!r}")
    if door_initiation not in DOOR_INITIATIONS:
        raise ValueError(f"door_initiation must be one of {DOOR_INITIATIONS}, got {door_initiation!r}")
    stage = task_stage(world)
    names = task_names(*world.layout.colours)
    options = []
    for i in range(TASK_COUNT):
        initiation = stage == i
        if door_initiation == "key_stage" and i % 2 == 1:  # open-door tasks: also from the key's stage
            initiation = initiation | (stage == i - 1)
        scope = (stage >= 0) & (stage <= i) if policy_scope == "reachable" else None
        options.append(
            shortest_path_option(
                names[i], table, observations, variable_names, initiation, stage == i + 1, scope
            )
        )
    return tuple(options)
