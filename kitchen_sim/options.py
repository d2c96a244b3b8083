"""A kitchen task's optimal options (``pickupPan``, ``placePan``, ...), from shortest paths.

The dissertation assumes the agent starts with the task's options for the first training kitchen
(§4.6: ``pickupPan`` and ``placePan``). They are built, as the grid's options are, by
:func:`factoring.shortest_paths.shortest_path_option`: a single-target shortest path over the
layout's tabulated states (:mod:`kitchen_sim.tabulation`), with the order of the sub-tasks carried by
the initiation and termination sets of each skill (:class:`kitchen_sim.tasks.base.Skill`). For the pan:

=============  ==========================================================  ===========================
option         initiation set ``I``                                        termination set ``β``
=============  ==========================================================  ===========================
``pickupPan``  hand empty, the pan resting where the layout puts it         the agent holds the pan
``placePan``   the agent holds the pan                                      the pan rests on a burner
=============  ==========================================================  ===========================

Both sets and the policies are written over the layout's full observed state (every variable of
:attr:`KitchenTables.variable_names`); the policy is defined on the initiation set (each of those latent
states has an observation of its own, so the shortest-path action is well defined per observation).
``pickupPan`` walks to a pose from which the pan is the closest visible pickupable object and picks it
up; ``placePan`` walks to a pose from which ``PutObject`` lands the pan on a burner.

:func:`subgoal_outcomes` runs each option from every state of its initiation set with the core's
execution rules and reports where each run ended — the check that the options reach their subgoals.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence

import numpy as np

from factoring.execution import StopReason, compile_options, option_outcomes
from factoring.options import ExecutableOption, Option
from factoring.shortest_paths import shortest_path_option
from kitchen_sim.state import tie_break_order
from kitchen_sim.tabulation import KitchenTables

__all__ = ["subgoal_outcomes", "task_options"]


def task_options(tables: KitchenTables) -> tuple[Option, ...]:
    """The task's options on one tabulated layout, in skill order (shortest paths; module docstring).

    Raises ``ValueError`` if a skill cannot reach its termination set from any state.
    """
    options = []
    order = tie_break_order(tables.table.n_actions)
    for name, (initiation, termination) in tables.skills.items():
        option = shortest_path_option(
            name,
            tables.table,
            tables.observations,
            tables.variable_names,
            initiation,
            termination,
            action_order=order,
        )
        if not option.initiation_set:
            raise ValueError(f"layout {tables.name}: {name} cannot reach its subgoal from any state")
        options.append(option)
    return tuple(options)


def subgoal_outcomes(
    tables: KitchenTables, options: Sequence[ExecutableOption], gamma: float = 0.9
) -> dict[str, dict[str, object]]:
    """Run each option from every latent state where it is available; count how the runs ended.

    Per option name: ``available`` (states it can start from), ``reasons`` (a :class:`StopReason` name ->
    count), ``subgoal`` (runs that ended in the option's own termination set, e.g. the pan held for
    ``pickupPan``, on a burner for ``placePan``) and ``max_length`` (longest run, in primitive steps).
    """
    table = tables.table
    compiled = compile_options(options, tables.variable_names, tables.observations)
    outcomes = option_outcomes(table, compiled, gamma)
    report: dict[str, dict[str, object]] = {}
    for o, name in enumerate(compiled.names):
        starts = np.flatnonzero(compiled.available[o])
        ends = outcomes.end[o, starts]
        subgoal = tables.skills[name][1] if name in tables.skills else np.zeros(table.n_states, dtype=bool)
        reasons = Counter(StopReason(int(r)).name for r in outcomes.reason[o, starts])
        report[name] = {
            "available": int(starts.size),
            "reasons": dict(reasons),
            "subgoal": int(subgoal[ends].sum()),
            "max_length": int(outcomes.length[o, starts].max()) if starts.size else 0,
        }
    return report
