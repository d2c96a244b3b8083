"""The pure dynamics core of the grid suite: latent states, their names, and a transition table.

:class:`KeyDoorWorld` wraps the rules of :mod:`scenes.grid_rules` for one layout and enumerates every
latent state reachable from the start, giving each a dense integer index, so that learners and the
gymnasium env can run on integers:

- ``next_index[s, a]`` (int64), ``reward[s, a]`` (float64), ``done[s, a]`` (bool) for the
  ``n_states x 5`` state-action pairs;
- ``states[s]`` the latent tuple of index ``s`` and ``index_of[state]`` back;
- ``steps_to_goal[s]`` the optimal number of steps from ``s`` (``0`` at the goal).

The latent state is ``(x, y, direction, hasKeyA, doorAOpen, hasKeyB, doorBOpen)``; its variables
are named by colour, e.g. ``('x', 'y', 'direction', 'hasYellowKey',
'yellowDoorOpen', 'hasBlueKey', 'blueDoorOpen')``, and grouped as ``'agent'`` (x, y, direction) and
one group per key-door pair named by its colour (``'yellow'``, ``'blue'``).

Terminal states (the agent on the goal) are absorbing in the table: every action leaves them
unchanged with reward 0 and ``done`` true, so a table-driven learner needs no special case.

>>> from scenes.grid_sampler import suite_layout
>>> world = KeyDoorWorld(suite_layout(0, "train", 0))
>>> world.variable_names[:3]
('x', 'y', 'direction')
>>> int(world.steps_to_goal[world.initial_index]) == len(world.shortest_plan())
True
"""

from __future__ import annotations

from collections import deque

import numpy as np

from scenes.grid_layout import GridLayout
from scenes.grid_rules import N_ACTIONS, GridRules, LatentState

__all__ = ["KeyDoorWorld", "LatentState", "latent_variable_names", "latent_variable_groups"]


def latent_variable_names(colour_a: str, colour_b: str) -> tuple[str, ...]:
    """Names of the seven latent variables for pair colours ``colour_a`` and ``colour_b``."""
    names = ["x", "y", "direction"]
    for colour in (colour_a, colour_b):
        names += [f"has{colour.capitalize()}Key", f"{colour}DoorOpen"]
    return tuple(names)


def latent_variable_groups(colour_a: str, colour_b: str) -> dict[str, str]:
    """Group label of each latent variable: ``'agent'`` or the colour of its key-door pair."""
    names = latent_variable_names(colour_a, colour_b)
    return dict(zip(names, ("agent",) * 3 + (colour_a,) * 2 + (colour_b,) * 2, strict=True))


class KeyDoorWorld:
    """One grid domain as a finite deterministic MDP over reachable latent states.

    Building enumerates the states reachable from the start by breadth-first search (index 0 is
    the initial state) and fills the transition table, once per layout, so that a step is a look-up.
    """

    n_actions: int = N_ACTIONS

    def __init__(self, layout: GridLayout) -> None:
        if not isinstance(layout, GridLayout):
            raise TypeError(f"layout must be a scenes.grid_layout.GridLayout, got {type(layout).__name__}")
        self.layout = layout
        self.rules = GridRules(layout)
        self.variable_names: tuple[str, ...] = latent_variable_names(*layout.colours)
        self.variable_groups: dict[str, str] = latent_variable_groups(*layout.colours)

        step = self.rules.step
        start = self.rules.initial_state()
        index_of: dict[LatentState, int] = {start: 0}
        states: list[LatentState] = [start]
        rows: list[list[int]] = []
        rewards: list[list[float]] = []
        dones: list[list[bool]] = []
        terminal: list[bool] = []
        i = 0
        while i < len(states):
            state = states[i]
            is_goal = self._is_goal(state)
            if is_goal:
                rows.append([i] * N_ACTIONS)
                rewards.append([0.0] * N_ACTIONS)
                dones.append([True] * N_ACTIONS)
            else:
                row, rew, don = [], [], []
                for action in range(N_ACTIONS):
                    nxt, r, d = step(state, action)
                    j = index_of.get(nxt)
                    if j is None:
                        j = index_of[nxt] = len(states)
                        states.append(nxt)
                    row.append(j)
                    rew.append(r)
                    don.append(d)
                rows.append(row)
                rewards.append(rew)
                dones.append(don)
            terminal.append(is_goal)
            i += 1

        self.states: tuple[LatentState, ...] = tuple(states)
        self.index_of: dict[LatentState, int] = index_of
        self.initial_index: int = 0
        self.next_index = np.array(rows, dtype=np.int64)
        self.reward = np.array(rewards, dtype=np.float64)
        self.done = np.array(dones, dtype=bool)
        self.terminal = np.array(terminal, dtype=bool)
        #: ``states`` as an ``(n_states, 7)`` int64 array: the global observation of every state.
        self.state_array = np.array(states, dtype=np.int64).reshape(len(states), 7)
        self.steps_to_goal = self._steps_to_goal(rows, terminal)
        for array in (
            self.next_index,
            self.reward,
            self.done,
            self.terminal,
            self.state_array,
            self.steps_to_goal,
        ):
            array.setflags(write=False)

    def _is_goal(self, state: LatentState) -> bool:
        return (state[0], state[1]) == self.layout.goal

    @staticmethod
    def _steps_to_goal(rows: list[list[int]], terminal: list[bool]) -> np.ndarray:
        """Backward BFS from the terminal states over the reversed transition graph (-1: unreachable)."""
        n = len(rows)
        predecessors: list[list[int]] = [[] for _ in range(n)]
        for s, row in enumerate(rows):
            if not terminal[s]:
                for j in set(row):
                    predecessors[j].append(s)
        distance = [-1] * n
        queue = deque(s for s in range(n) if terminal[s])
        for s in queue:
            distance[s] = 0
        while queue:
            s = queue.popleft()
            for p in predecessors[s]:
                if distance[p] < 0:
                    distance[p] = distance[s] + 1
                    queue.append(p)
        return np.array(distance, dtype=np.int64)

    # ------------------------------------------------------------------ the pure API

    @property
    def n_states(self) -> int:
        """Number of reachable latent states (terminal ones included)."""
        return len(self.states)

    def initial_state(self) -> LatentState:
        """The start state: agent at its start cell and direction, no key, both doors locked."""
        return self.states[0]

    def step(self, state: LatentState, action: int) -> tuple[LatentState, float, bool]:
        """``(next_state, reward, terminated)`` of one action; pure, no RNG (see :mod:`scenes.grid_rules`)."""
        return self.rules.step(tuple(int(v) for v in state), int(action))  # type: ignore[arg-type]

    def is_terminal(self, state: LatentState) -> bool:
        """True when the agent stands on the goal."""
        return self._is_goal(state)

    def shortest_plan(self, state: LatentState | None = None) -> list[int]:
        """An optimal action sequence from ``state`` (default: the start) to the goal, read off the
        table: at each step the lowest-numbered action that decreases ``steps_to_goal``."""
        s = 0 if state is None else self.index(state)
        if self.steps_to_goal[s] < 0:
            raise ValueError(f"the goal cannot be reached from state {self.states[s]}")
        plan: list[int] = []
        while not self.terminal[s]:
            target = self.steps_to_goal[s] - 1
            action = next(a for a in range(N_ACTIONS) if self.steps_to_goal[self.next_index[s, a]] == target)
            plan.append(action)
            s = int(self.next_index[s, action])
        return plan

    def index(self, state: LatentState) -> int:
        """The dense index of a latent state; ``ValueError`` if it is not reachable from the start."""
        key = tuple(int(v) for v in state)
        try:
            return self.index_of[key]  # type: ignore[index]
        except KeyError:
            raise ValueError(f"state {key} is not reachable from the start of this layout") from None

    def named_state(self, state: LatentState) -> dict[str, int]:
        """The latent state as ``{variable name: value}``."""
        return dict(zip(self.variable_names, (int(v) for v in state), strict=True))

    def __repr__(self) -> str:
        return f"KeyDoorWorld({self.layout.describe()}; {self.n_states} states)"
