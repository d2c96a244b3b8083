"""The learned agent in a held-out kitchen: its greedy policy rolled out step by step, then filmed.

After SMDP Q-learning in a test kitchen (with the transferred factored options), the agent's policy is
greedy in its Q-values: in each state it takes the best of the primitive actions and the options
available there (ties to the lowest index: primitives first, then options in order). An option then runs
under the same rules the learner used (:mod:`factoring.execution`): it stops when the episode ends, when
its termination set holds, when its policy has no action for the projected state (``UNKNOWN_STATE``) or
when it revisits a latent state (``LOOP``: it is stuck, e.g. walking into a counter).

:func:`greedy_rollout` records every primitive step and which choice made it (an option's name or the
primitive's); :func:`film_rollout` renders the agent view and the top-down view of every visited state
with PyBullet (offscreen), writes them as PNG frames and as one MP4 with both views side by side and a
caption naming the choice. The learner's numba kernel keeps no per-step trace, so the rollout replays
the execution rules here in plain Python.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from factoring.execution import StopReason, compile_options
from factoring.options import ExecutableOption
from kitchen_sim.domain import KitchenDomain
from kitchen_sim.state import Action
from scenes.kitchen_layout import KitchenLayout

__all__ = ["Rollout", "film_rollout", "greedy_rollout", "shortest_steps"]

_CAPTION_HEIGHT = 28


@dataclass(frozen=True)
class Rollout:
    """A greedy episode: visited latent states (start first), actions and the choice behind each."""

    states: list[int]
    actions: list[int]
    choices: list[str]
    """Per primitive step: the option that chose the action, or the primitive's name."""
    reward: float
    reached_goal: bool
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
            "primitive_choices": sum(choice in Action.__members__ for choice in self.choices),
            "option_stops": stops,
        }


def greedy_rollout(
    domain: KitchenDomain,
    options: Sequence[ExecutableOption],
    q_values: Mapping[tuple, np.ndarray],
    max_steps: int = 500,
) -> Rollout:
    """Follow the greedy policy of ``q_values`` from the domain's start for at most ``max_steps`` steps."""
    table = domain.transition_table()
    observations = domain.observation_table()
    compiled = compile_options(options, domain.variable_names, observations)
    n_actions = table.n_actions
    names = list(domain.tables.actions) + list(compiled.names)
    state = table.initial_state
    states, actions, choices, stops = [state], [], [], []
    total, done = 0.0, False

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
            continue
        o = choice - n_actions
        visited = {state}
        while True:
            state, done = primitive(state, int(compiled.action[o, state]), names[choice])
            if done:
                reason = StopReason.EPISODE_END
            elif compiled.terminates[o, state]:
                reason = StopReason.TERMINATED
            elif len(actions) >= max_steps:
                reason = StopReason.TRUNCATED
            elif compiled.action[o, state] < 0:
                reason = StopReason.UNKNOWN_STATE
            elif state in visited:
                reason = StopReason.LOOP
            else:
                visited.add(state)
                continue
            break
        stops.append((names[choice], reason.name))
    return Rollout(states, actions, choices, total, bool(done), stops)


def shortest_steps(domain: KitchenDomain) -> int:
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
    raise ValueError(f"{domain.name}: the goal cannot be reached from the start")


def _caption(frame: np.ndarray, text: str) -> np.ndarray:
    strip = np.full((_CAPTION_HEIGHT, frame.shape[1], 3), 255, dtype=np.uint8)
    cv2.putText(strip, text, (6, 19), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (20, 20, 20), 1, cv2.LINE_AA)
    return np.concatenate([frame, strip], axis=0)


def film_rollout(
    layout: KitchenLayout,
    domain: KitchenDomain,
    rollout: Rollout,
    out_dir: str | Path,
    size: int = 256,
    fps: float = 4.0,
) -> dict[str, object]:
    """Write ``agent_NNN.png``, ``topdown_NNN.png`` per visited state and ``rollout.mp4`` into ``out_dir``.

    Returns the paths written (first and last PNG of each view, the MP4) and the frame count.
    """
    from kitchen_sim.dynamics import KitchenDynamics
    from kitchen_sim.video import side_by_side, write_mp4, write_png

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    dynamics = KitchenDynamics.from_layout(layout)
    frames, agent_paths, top_paths = [], [], []
    try:
        for step, latent in enumerate(rollout.states):
            dynamics.configure(domain.states[latent])
            agent = dynamics.world.render_agent_view(size)
            top = dynamics.world.render_topdown(size)
            agent_paths.append(write_png(out / f"agent_{step:03d}.png", agent))
            top_paths.append(write_png(out / f"topdown_{step:03d}.png", top))
            if step == 0:
                text = f"{domain.name}: start"
            else:
                text = f"t={step} {rollout.choices[step - 1]}: {Action(rollout.actions[step - 1]).name}"
            frames.append(_caption(side_by_side(agent, top), text))
    finally:
        dynamics.close()
    video = write_mp4(out / "rollout.mp4", frames, fps=fps)
    return {
        "frames": len(frames),
        "agent_view": [str(agent_paths[0]), str(agent_paths[-1])],
        "top_down": [str(top_paths[0]), str(top_paths[-1])],
        "mp4": str(video),
    }
