"""The rules of the key-door grid suite as pure functions on a compact latent state.

These are the dynamics of the grid suite, written once: the gymnasium environment
(:mod:`minigrid_like`) builds its transition table from :meth:`GridRules.step`, and the layout
sampler checks solvability by breadth-first search over the same :meth:`GridRules.step`, so the
"solvable" of a sampled layout is exactly "the env can reach the goal".

Latent state: a tuple of seven ints ``(x, y, direction, hasKeyA, doorAOpen, hasKeyB, doorBOpen)``
(pair A = ``layout.pairs[0]``, pair B = ``layout.pairs[1]``). Everything else in a domain is static.

Actions (Minigrid's semantics, Minigrid's first three numbers):

====  ==========  ============================================================================
0     turn left   ``direction = (direction - 1) % 4``
1     turn right  ``direction = (direction + 1) % 4``
2     forward     move into the front cell if it is floor, the goal, an open door, or the cell of
                  a key already picked up; walls, locked doors and keys lying on the floor block
3     pick up     the front cell holds a key not yet picked up -> the key is held (and gone from
                  the grid); keys are never used up and both may be held; otherwise nothing
4     use         the front cell is a locked door and its key is held -> the door opens for good
                  and becomes passable; otherwise nothing (wrong key, open door, no door)
====  ==========  ============================================================================

Reward: +100 for the step that enters the goal (the episode ends there), -1 for every other step.
A cell outside the grid counts as a wall (Minigrid does the same), so layouts need no outer wall.
"""

from __future__ import annotations

from collections import deque

from scenes.errors import UnsolvableLayoutError
from scenes.grid_layout import DIRECTIONS, GridLayout

__all__ = [
    "ACTION_NAMES",
    "FORWARD",
    "GOAL_REWARD",
    "LatentState",
    "N_ACTIONS",
    "PICK_UP",
    "STEP_REWARD",
    "TURN_LEFT",
    "TURN_RIGHT",
    "USE",
    "GridRules",
    "check_solvable",
    "shortest_plan",
]

LatentState = tuple[int, int, int, int, int, int, int]

TURN_LEFT, TURN_RIGHT, FORWARD, PICK_UP, USE = 0, 1, 2, 3, 4
N_ACTIONS = 5
ACTION_NAMES: tuple[str, ...] = ("turn left", "turn right", "forward", "pick up", "use")
GOAL_REWARD = 100.0
STEP_REWARD = -1.0

# Static cell kinds of a compiled grid (internal; the observation cell codes are a separate table).
_FLOOR, _WALL, _GOAL, _KEY_A, _KEY_B, _DOOR_A, _DOOR_B = range(7)


class GridRules:
    """The dynamics of one layout: ``step(state, action) -> (next_state, reward, terminated)``.

    Pure and deterministic (no RNG, no hidden state): the same state and action always give the
    same result, which is what lets :mod:`minigrid_like` precompute a transition table.
    """

    __slots__ = ("layout", "width", "height", "_kinds")

    def __init__(self, layout: GridLayout) -> None:
        self.layout = layout
        self.width = layout.width
        self.height = layout.height
        # One padded row of walls on each side, so the front cell of any in-grid cell is indexable.
        w2 = self.width + 2
        kinds = [_WALL] * (w2 * (self.height + 2))
        for y in range(self.height):
            for x in range(self.width):
                kinds[(y + 1) * w2 + x + 1] = _FLOOR
        for x, y in layout.walls:
            kinds[(y + 1) * w2 + x + 1] = _WALL
        (ka, da), (kb, db) = ((p.key, p.door) for p in layout.pairs)
        for (x, y), kind in ((ka, _KEY_A), (kb, _KEY_B), (da, _DOOR_A), (db, _DOOR_B), (layout.goal, _GOAL)):
            kinds[(y + 1) * w2 + x + 1] = kind
        self._kinds = kinds

    def initial_state(self) -> LatentState:
        """The start state: agent at its start cell and direction, no key held, both doors locked."""
        (x, y), d = self.layout.agent_start, self.layout.agent_direction
        return (x, y, d, 0, 0, 0, 0)

    def step(self, state: LatentState, action: int) -> tuple[LatentState, float, bool]:
        """Apply one action; return ``(next_state, reward, terminated)``.

        ``terminated`` is true exactly when the agent enters the goal (reward +100). Raises
        ``ValueError`` for an action outside ``0..4``.
        """
        x, y, d, ka, da, kb, db = state
        if action == TURN_LEFT:
            return (x, y, (d - 1) % 4, ka, da, kb, db), STEP_REWARD, False
        if action == TURN_RIGHT:
            return (x, y, (d + 1) % 4, ka, da, kb, db), STEP_REWARD, False
        if not 0 <= action < N_ACTIONS:
            raise ValueError(
                f"action {action!r} is not one of 0..{N_ACTIONS - 1} ({', '.join(ACTION_NAMES)})"
            )
        dx, dy = DIRECTIONS[d]
        fx, fy = x + dx, y + dy
        kind = self._kinds[(fy + 1) * (self.width + 2) + fx + 1]
        if action == FORWARD:
            if (
                kind == _FLOOR
                or (kind == _KEY_A and ka)
                or (kind == _KEY_B and kb)
                or (kind == _DOOR_A and da)
                or (kind == _DOOR_B and db)
            ):
                return (fx, fy, d, ka, da, kb, db), STEP_REWARD, False
            if kind == _GOAL:
                return (fx, fy, d, ka, da, kb, db), GOAL_REWARD, True
            return state, STEP_REWARD, False
        if action == PICK_UP:
            if kind == _KEY_A and not ka:
                return (x, y, d, 1, da, kb, db), STEP_REWARD, False
            if kind == _KEY_B and not kb:
                return (x, y, d, ka, da, 1, db), STEP_REWARD, False
            return state, STEP_REWARD, False
        # USE
        if kind == _DOOR_A and ka and not da:
            return (x, y, d, ka, 1, kb, db), STEP_REWARD, False
        if kind == _DOOR_B and kb and not db:
            return (x, y, d, ka, da, kb, 1), STEP_REWARD, False
        return state, STEP_REWARD, False


def shortest_plan(layout: GridLayout, start: LatentState | None = None) -> list[int] | None:
    """The shortest action sequence from ``start`` (default: the layout's start) to the goal.

    Breadth-first search over latent states with :meth:`GridRules.step`; returns ``None`` when the
    goal cannot be reached. Ties are broken by action number, so the plan is deterministic.
    """
    plan, _ = _search(GridRules(layout), start)
    return plan


def check_solvable(layout: GridLayout) -> int:
    """Return the length of the shortest solution, or raise :class:`UnsolvableLayoutError`.

    The message says how far the task can get, e.g.
    ``layout unsolvable: goal not reachable (key 'red' can never be picked up)``.
    """
    plan, reached = _search(GridRules(layout), None)
    if plan is not None:
        return len(plan)
    (a, b) = layout.pairs
    # The first task stage (in task order) that no reachable state ever achieves.
    stages = (
        (3, f"key '{a.colour}' can never be picked up"),
        (4, f"door '{a.colour}' can never be opened"),
        (5, f"key '{b.colour}' can never be picked up"),
        (6, f"door '{b.colour}' can never be opened"),
    )
    reason = next(
        (text for slot, text in stages if not any(state[slot] for state in reached)),
        "the goal cell cannot be entered",
    )
    raise UnsolvableLayoutError(f"layout unsolvable: goal not reachable ({reason})")


def _search(
    rules: GridRules, start: LatentState | None
) -> tuple[list[int] | None, dict[LatentState, tuple[LatentState, int] | None]]:
    """BFS to the goal. Returns (plan or None, the visited states with their BFS parents)."""
    start = rules.initial_state() if start is None else start
    parent: dict[LatentState, tuple[LatentState, int] | None] = {start: None}
    queue = deque([start])
    step = rules.step
    while queue:
        state = queue.popleft()
        for action in range(N_ACTIONS):
            nxt, _, done = step(state, action)
            if nxt in parent:
                continue
            parent[nxt] = (state, action)
            if done:
                plan = []
                node: LatentState = nxt
                while parent[node] is not None:
                    node, act = parent[node]  # type: ignore[misc]
                    plan.append(act)
                return plan[::-1], parent
            queue.append(nxt)
    return None, parent
