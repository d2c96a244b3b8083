"""A learned agent's greedy policy, rolled out step by step in one domain.

After SMDP Q-learning the agent's policy is greedy in its Q-values: in each state it takes the best of
the primitive actions and the options available there, ties going to the lowest index (primitives first,
then options in order); a state the learner never saw has all values 0. An option then runs under the
learner's rules — :func:`factoring.stops.first_stop` after every step, the episode's step cap included —
so the rollout ends where the learner's episode would have.

The learner's compiled loop keeps no per-step trace, so :func:`greedy_rollout` replays the execution in
plain Python, recording every primitive step and the choice that took it: what a film of the agent
(``factored_skills``) or a step-by-step check needs. :func:`shortest_steps` gives the yardstick.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from factoring.domain import Domain, observation_matrix
from factoring.execution import compile_options
from factoring.options import ExecutableOption
from factoring.stops import CONTINUE, StopReason, first_stop

__all__ = ["Rollout", "greedy_rollout", "shortest_steps"]


@dataclass(frozen=True)
class Rollout:
    """A greedy episode: visited latent states (start first), actions and the choice behind each."""

    states: list[int]
    actions: list[int]
    choices: list[str]
    """Per primitive step: the name of the option that took it, or of the primitive chosen directly."""
    reward: float
    reached_goal: bool
    primitive_choices: int
    """How many steps were primitives chosen directly (the other steps ran inside options)."""
    option_stops: list[tuple[str, str]] = field(default_factory=list)
    """``(option, StopReason name)`` of every option execution, in order."""

    def summary(self) -> dict[str, object]:
        """JSON-ready description (counts, not the step list)."""
        stops: dict[str, dict[str, int]] = {}
        for option, reason in self.option_stops:
            stops.setdefault(option, {}).setdefault(reason, 0)
            stops[option][reason] += 1
        return {
            "steps": len(self.actions),
            "reward": self.reward,
            "reached_goal": self.reached_goal,
            "primitive_choices": self.primitive_choices,
            "option_stops": stops,
        }


def greedy_rollout(
    domain: Domain,
    options: Sequence[ExecutableOption],
    q_values: Mapping[tuple, np.ndarray],
    max_steps: int = 500,
    action_names: Sequence[str] | None = None,
) -> Rollout:
    """Follow the greedy policy of ``q_values`` from the domain's start for at most ``max_steps`` steps.

    ``q_values`` maps an observation tuple to its values (primitives first, then ``options``), as in
    :attr:`factoring.smdp.LearningResult.q_values`; ``action_names`` label the primitives (default: their
    numbers). Needs observations that are a function of the latent state.
    """
    if max_steps < 1:
        raise ValueError(f"max_steps must be >= 1, got {max_steps}")
    table = domain.transition_table()
    observations = observation_matrix(domain)
    compiled = compile_options(options, domain.variable_names, observations)
    n_actions = table.n_actions
    primitives = [str(a) for a in range(n_actions)] if action_names is None else list(action_names)
    if len(primitives) != n_actions:
        raise ValueError(f"{len(primitives)} action names for {n_actions} actions")
    names = primitives + list(compiled.names)
    state = table.initial_state
    states, actions, choices, stops = [state], [], [], []
    total, done, direct = 0.0, False, 0

    def primitive(s: int, action: int, label: str) -> tuple[int, bool]:
        nonlocal total
        nxt, reward, ended = table.step(s, action)
        total += reward
        states.append(nxt)
        actions.append(action)
        choices.append(label)
        return nxt, ended

    while len(actions) < max_steps and not done:
        values = q_values.get(tuple(observations[state].tolist()))
        values = np.zeros(n_actions + compiled.n_options) if values is None else np.asarray(values)
        allowed = list(range(n_actions)) + [
            n_actions + o for o in range(compiled.n_options) if compiled.available[o, state]
        ]
        choice = max(allowed, key=lambda c: (values[c], -c))
        if choice < n_actions:
            state, done = primitive(state, choice, names[choice])
            direct += 1
            continue
        o = choice - n_actions
        visited = {state}
        while True:
            state, done = primitive(state, int(compiled.action[o, state]), names[choice])
            reason = first_stop(
                done,
                compiled.terminates[o, state],
                len(actions) >= max_steps,
                compiled.action[o, state] >= 0,
                state in visited,
            )
            if reason != CONTINUE:
                break
            visited.add(state)
        stops.append((names[choice], StopReason(reason).name))
    return Rollout(states, actions, choices, total, bool(done), direct, stops)


def shortest_steps(domain: Domain) -> int:
    """Primitive steps of a shortest solution from the domain's start (breadth-first over its table)."""
    table = domain.transition_table()
    depth = {table.initial_state: 0}
    frontier = [table.initial_state]
    while frontier:
        following = []
        for s in frontier:
            for a in range(table.n_actions):
                if table.done[s, a]:
                    return depth[s] + 1
                nxt = int(table.next_state[s, a])
                if nxt not in depth:
                    depth[nxt] = depth[s] + 1
                    following.append(nxt)
        frontier = following
    raise ValueError("the goal cannot be reached from the start")
