"""Optimal options from shortest paths (dissertation §3.1).

The dissertation assumes the initial options are given and builds them, for its deterministic domains,
from a NetworkX graph of the domain with the single-target shortest path algorithm: a policy for every
state that can reach the option's terminal states. This module does that for any tabular domain, so the
grid suite and the kitchen share it; *which* states an option starts from and ends in (the task order of
§3.1.1) is the environment's business and arrives as two boolean masks over the latent states.

The graph has an edge ``s → next[s, a]`` for every state ``s`` of the initiation mask and every action
whose next state differs from ``s`` and does not end the episode outside the termination mask, plus an
edge from every termination state to one virtual target. ``nx.single_target_shortest_path_length`` gives
each state's distance ``d(s)`` to the target; the policy takes, in ``s``, the lowest-numbered action whose
next state is one step closer (deterministic tie-breaking; ``action_order`` gives another order of
preference, which a domain uses to keep its policies when it renumbers its actions).

The option's initiation set is the initiation states that can reach the target (their observations), its
termination set the observations of all termination states, and its policy is keyed by observation; the
policy may cover more states than the initiation set (``policy_states``).
"""

from __future__ import annotations

from collections.abc import Sequence

import networkx as nx
import numpy as np

from factoring.domain import TransitionTable
from factoring.options import Option, state_tuple

__all__ = ["shortest_path_actions", "shortest_path_option"]

_TARGET = "target"


def shortest_path_actions(
    table: TransitionTable,
    initiation: np.ndarray,
    termination: np.ndarray,
    action_order: Sequence[int] | None = None,
) -> dict[int, int]:
    """Per latent state of the mask ``initiation`` that can reach ``termination``: the shortest-path action.

    Paths move only through states of ``initiation`` (plus the final step into ``termination``). Of the
    actions one step closer, the first in ``action_order`` (default: lowest index first) is taken.
    """
    order = _order(action_order, table.n_actions)
    initiation = np.asarray(initiation, dtype=bool)
    termination = np.asarray(termination, dtype=bool)
    if initiation.shape != (table.n_states,) or termination.shape != (table.n_states,):
        raise ValueError(f"masks must have shape ({table.n_states},)")
    graph = nx.DiGraph()
    graph.add_node(_TARGET)
    for s in np.flatnonzero(termination):
        graph.add_edge(int(s), _TARGET)
    for s in np.flatnonzero(initiation):
        s = int(s)
        for a in range(table.n_actions):
            successor = int(table.next_state[s, a])
            if successor == s:
                continue
            if table.done[s, a] and not termination[successor]:
                continue
            graph.add_edge(s, successor)
    distance = nx.single_target_shortest_path_length(graph, _TARGET)
    distance = dict(distance)
    actions: dict[int, int] = {}
    for s in np.flatnonzero(initiation):
        s = int(s)
        if s not in distance or termination[s]:
            continue
        for a in order:
            successor = int(table.next_state[s, a])
            if successor != s and distance.get(successor) == distance[s] - 1:
                if table.done[s, a] and not termination[successor]:
                    continue
                actions[s] = a
                break
    return actions


def shortest_path_option(
    name: str,
    table: TransitionTable,
    observations: np.ndarray,
    variable_names: Sequence[str],
    initiation: np.ndarray,
    termination: np.ndarray,
    policy_states: np.ndarray | None = None,
    action_order: Sequence[int] | None = None,
) -> Option:
    """An optimal option that drives a state to the nearest termination state by a shortest path.

    ``policy_states`` (default: the initiation mask) is where the policy is defined: all of those states
    from which a termination state can be reached through them. It may be wider than the initiation set —
    §3.1 builds "a policy for all reachable states that lead to the relevant terminal locations" — which
    matters once φ widens the initiation set of the factored option (:mod:`factoring.options`).
    """
    initiation = np.asarray(initiation, dtype=bool)
    scope = initiation if policy_states is None else np.asarray(policy_states, dtype=bool) | initiation
    actions = shortest_path_actions(table, scope, termination, action_order)
    rows = [state_tuple(row) for row in np.asarray(observations)]
    policy: dict[tuple, int] = {}
    for s, a in actions.items():
        previous = policy.setdefault(rows[s], a)
        if previous != a:
            raise ValueError(
                f"option {name!r}: two latent states share observation {rows[s]} but differ in action"
            )
    return Option(
        name=name,
        variables=tuple(variable_names),
        initiation_set=frozenset(rows[s] for s in actions if initiation[s]),
        policy=policy,
        termination_set=frozenset(rows[s] for s in np.flatnonzero(termination)),
    )


def _order(action_order: Sequence[int] | None, n_actions: int) -> tuple[int, ...]:
    """``action_order`` checked to be a permutation of ``0 .. n_actions-1`` (default: index order)."""
    if action_order is None:
        return tuple(range(n_actions))
    order = tuple(int(a) for a in action_order)
    if sorted(order) != list(range(n_actions)):
        raise ValueError(f"action_order must be a permutation of 0..{n_actions - 1}, got {order}")
    return order
