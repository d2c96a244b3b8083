"""Observation functions of the grid suite, one behaviour each, on top of the latent state.

Every observation is the concatenation, in this order, of

1. the **global named state** (always): ``x, y, direction, has<Colour>Key, <colour>DoorOpen`` for
   the two pairs, groups ``'agent'`` and one per pair colour (:func:`global_state`);
2. optionally the **local egocentric view** of ``k x k`` cells (k = 3, 5, 7), named ``v1 .. v(k*k)``,
   group ``'vision'`` (:func:`local_view`);
   optionally the **egocentric object variables** ``<colour>KeyCell`` and ``<colour>DoorCell`` of each
   pair, in the pair's group: which view cell the object is in (the numbering of ``v1 .. v(k*k)``), 0
   when it is out of view and -1 for a carried key (:func:`egocentric_objects`; the grid analogue of
   the kitchen's ``<Name>.bearing``, for portable options);
3. optionally **N redundant variables** ``wallDist1 .. wallDistN``, group ``'redundant'``: the
   Manhattan distance from the agent to N wall cells chosen once per domain (:func:`wall_distances`);
4. optionally **N noisy variables** ``noise1 .. noiseN``, group ``'noise'``: each a fresh draw from
   Normal(mean 10, std 10) rounded to 2 decimals at every reset and every step
   (:class:`NoiseVariables`).

Parts 1-3 are deterministic functions of the latent state, so they are precomputed as one row per
latent state index (an ``(n_states, d)`` int64 table); part 4 is drawn from a passed-in
``numpy.random.Generator``.

Cell codes of the local view (one table for the whole suite; colour index ``c`` is the position of
the colour in :data:`scenes.grid_layout.COLOURS` = red 0, green 1, blue 2, purple 3, yellow 4, grey 5):

=========  ==========  ==================================================================
code       cell        note
=========  ==========  ==================================================================
0          empty       floor, or the cell of a key already picked up
1          agent       the agent's own cell, always the bottom-centre cell of the view
2          goal
10         wall        also every cell outside the grid (as in Minigrid)
20 + c     key         a key of colour ``c`` still lying on the floor
30 + c     locked door
40 + c     open door
=========  ==========  ==================================================================

The view is egocentric as in Minigrid: the agent sits at the bottom-centre cell facing up, row 0
is the farthest row ahead and cells are numbered row by row from the top-left, so in a 3x3 view the
agent is ``v8`` and the cell in front of it ``v5``. Walls do not hide what is behind them (Minigrid's
``see_through_walls=True``): the view is the full k x k window.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from minigrid_like.core import KeyDoorWorld
from scenes.grid_layout import COLOURS, DIRECTIONS

__all__ = [
    "AGENT",
    "EMPTY",
    "GOAL",
    "KEY",
    "LOCKED_DOOR",
    "OPEN_DOOR",
    "MAX_CELL_CODE",
    "VIEW_SIZES",
    "WALL",
    "NoiseVariables",
    "ObservationPart",
    "OUT_OF_VIEW",
    "CARRIED",
    "cell_code_name",
    "egocentric_objects",
    "global_state",
    "local_view",
    "view_offsets",
    "wall_distances",
]

EMPTY, AGENT, GOAL, WALL = 0, 1, 2, 10
KEY, LOCKED_DOOR, OPEN_DOOR = 20, 30, 40  # + colour index
OUT_OF_VIEW, CARRIED = 0, -1  # egocentric object values that are no view cell
MAX_CELL_CODE = OPEN_DOOR + len(COLOURS) - 1
VIEW_SIZES = (3, 5, 7)


def cell_code_name(code: int) -> str:
    """A readable name for a cell code, e.g. ``'locked red door'`` for 30."""
    fixed = {EMPTY: "empty", AGENT: "agent", GOAL: "goal", WALL: "wall"}
    if code in fixed:
        return fixed[code]
    for base, template in ((KEY, "{} key"), (LOCKED_DOOR, "locked {} door"), (OPEN_DOOR, "open {} door")):
        if base <= code < base + len(COLOURS):
            return template.format(COLOURS[code - base])
    raise ValueError(f"{code!r} is not a cell code")


@dataclass(frozen=True)
class ObservationPart:
    """A block of named observation columns that is a function of the latent state.

    ``table[s]`` holds the block's values in latent state ``s`` (row order of ``KeyDoorWorld.states``);
    ``low`` / ``high`` bound every column (used for the gymnasium Box space).
    """

    names: tuple[str, ...]
    groups: dict[str, str]
    table: np.ndarray
    low: np.ndarray
    high: np.ndarray
    info: dict = field(default_factory=dict)


def global_state(world: KeyDoorWorld) -> ObservationPart:
    """The latent state itself, named by colour: ``x, y, direction, has<C>Key, <c>DoorOpen`` x 2."""
    layout = world.layout
    high = np.array([layout.width - 1, layout.height - 1, 3, 1, 1, 1, 1], dtype=np.int64)
    return ObservationPart(
        names=world.variable_names,
        groups=dict(world.variable_groups),
        table=world.state_array,
        low=np.zeros(7, dtype=np.int64),
        high=high,
    )


def view_offsets(k: int) -> np.ndarray:
    """``(4, k*k, 2)`` world offsets ``(dx, dy)`` of view cell ``i`` for each facing direction.

    View row ``r`` (0 = farthest) is ``k - 1 - r`` cells ahead; column ``c`` is ``c - k // 2`` cells to
    the agent's right. The right of direction ``d`` is direction ``d + 1`` (east -> south, y down).
    """
    if k not in VIEW_SIZES:
        raise ValueError(f"view size must be one of {VIEW_SIZES}, got {k!r}")
    offsets = np.zeros((4, k * k, 2), dtype=np.int64)
    for d in range(4):
        fx, fy = DIRECTIONS[d]
        rx, ry = DIRECTIONS[(d + 1) % 4]
        for r in range(k):
            for c in range(k):
                ahead, right = k - 1 - r, c - k // 2
                offsets[d, r * k + c] = (ahead * fx + right * rx, ahead * fy + right * ry)
    return offsets


def local_view(world: KeyDoorWorld, k: int) -> ObservationPart:
    """The egocentric ``k x k`` view ``v1 .. v(k*k)`` of every latent state (cell codes above)."""
    offsets = view_offsets(k)
    layout = world.layout
    pad = k  # enough padding for any offset; padded cells are walls
    base = np.full((layout.height + 2 * pad, layout.width + 2 * pad), WALL, dtype=np.int64)
    base[pad : pad + layout.height, pad : pad + layout.width] = EMPTY
    for x, y in layout.walls:
        base[y + pad, x + pad] = WALL
    gx, gy = layout.goal
    base[gy + pad, gx + pad] = GOAL
    # One code grid per combination of the four flags present among the states.
    states = world.state_array
    flags = states[:, 3:]
    combos, combo_of_state = np.unique(flags, axis=0, return_inverse=True)
    grids = np.empty((len(combos),) + base.shape, dtype=np.int64)
    for i, (ka, da, kb, db) in enumerate(combos):
        grid = base.copy()
        for pair, held, opened in ((layout.pairs[0], ka, da), (layout.pairs[1], kb, db)):
            c = COLOURS.index(pair.colour)
            if not held:
                grid[pair.key[1] + pad, pair.key[0] + pad] = KEY + c
            grid[pair.door[1] + pad, pair.door[0] + pad] = (OPEN_DOOR if opened else LOCKED_DOOR) + c
        grids[i] = grid
    xs, ys, ds = states[:, 0], states[:, 1], states[:, 2]
    cell_x = xs[:, None] + offsets[ds, :, 0] + pad
    cell_y = ys[:, None] + offsets[ds, :, 1] + pad
    table = grids[combo_of_state.reshape(-1)[:, None], cell_y, cell_x]
    table[:, (k - 1) * k + k // 2] = AGENT
    names = tuple(f"v{i + 1}" for i in range(k * k))
    return ObservationPart(
        names=names,
        groups={name: "vision" for name in names},
        table=np.ascontiguousarray(table),
        low=np.zeros(k * k, dtype=np.int64),
        high=np.full(k * k, MAX_CELL_CODE, dtype=np.int64),
        info={"view_size": k},
    )


def egocentric_objects(world: KeyDoorWorld, k: int) -> ObservationPart:
    """Where each pair's key and door sit in the agent's frame: ``<colour>KeyCell``, ``<colour>DoorCell``.

    The value is the number of the view cell the object occupies (1 .. k*k, row by row from the far
    left as ``v1 .. v(k*k)``, so it is rotated into the agent's heading), :data:`OUT_OF_VIEW` when the
    object lies outside the ``k x k`` window and :data:`CARRIED` for a key the agent holds. Unlike the
    view cells, the value names one object whatever else the window shows, so a policy keyed on it
    recurs in a new layout. Each variable is in its pair's group (Algorithm 2 groups it with the
    object's flag); ``info['objects']`` maps each variable to the flag of its object.
    """
    offsets = view_offsets(k)
    states = world.state_array
    xs, ys, ds = states[:, 0], states[:, 1], states[:, 2]
    columns, names, groups, objects = [], [], {}, {}
    for p, pair in enumerate(world.layout.pairs):
        colour = pair.colour
        for what, (ox, oy), flag in (
            ("Key", pair.key, f"has{colour.capitalize()}Key"),
            ("Door", pair.door, f"{colour}DoorOpen"),
        ):
            hit = (xs[:, None] + offsets[ds, :, 0] == ox) & (ys[:, None] + offsets[ds, :, 1] == oy)
            column = np.where(hit.any(axis=1), hit.argmax(axis=1) + 1, OUT_OF_VIEW)
            if what == "Key":
                column = np.where(states[:, 3 + 2 * p] == 1, CARRIED, column)
            name = f"{colour}{what}Cell"
            columns.append(column)
            names.append(name)
            groups[name] = colour
            objects[name] = flag
    return ObservationPart(
        names=tuple(names),
        groups=groups,
        table=np.ascontiguousarray(np.stack(columns, axis=1).astype(np.int64)),
        low=np.full(len(names), CARRIED, dtype=np.int64),
        high=np.full(len(names), k * k, dtype=np.int64),
        info={"view_size": k, "objects": objects},
    )


def wall_distances(
    world: KeyDoorWorld,
    n: int,
    rng: np.random.Generator | None = None,
    cells: tuple[tuple[int, int], ...] | None = None,
) -> ObservationPart:
    """``n`` redundant variables ``wallDist1 .. wallDistN``: Manhattan distances from the agent to
    ``n`` distinct wall cells.

    The cells are chosen once per domain, uniformly without replacement from the layout's walls
    (sorted, so the choice depends only on ``rng``), or given explicitly as ``cells``. They are
    reported in ``info['wall_cells']``.
    """
    layout = world.layout
    walls = sorted(layout.walls)
    if cells is None:
        if not isinstance(n, int) or n < 0:
            raise ValueError(f"number of redundant variables must be a non-negative integer, got {n!r}")
        if n > len(walls):
            raise ValueError(
                f"{n} redundant variables asked for but the layout has only {len(walls)} wall cells"
            )
        if rng is None:
            raise ValueError("choosing redundant wall cells needs a numpy Generator (rng)")
        picked = rng.choice(len(walls), size=n, replace=False) if n else np.zeros(0, dtype=np.int64)
        cells = tuple(walls[int(i)] for i in picked)
    else:
        cells = tuple((int(x), int(y)) for x, y in cells)
        missing = [c for c in cells if c not in layout.walls]
        if missing:
            raise ValueError(f"redundant cell {missing[0]} is not a wall cell of the layout")
        n = len(cells)
    states = world.state_array
    target = np.array(cells, dtype=np.int64).reshape(n, 2)
    table = np.abs(states[:, None, 0] - target[None, :, 0]) + np.abs(states[:, None, 1] - target[None, :, 1])
    names = tuple(f"wallDist{i + 1}" for i in range(n))
    return ObservationPart(
        names=names,
        groups={name: "redundant" for name in names},
        table=np.ascontiguousarray(table.astype(np.int64).reshape(len(states), n)),
        low=np.zeros(n, dtype=np.int64),
        high=np.full(n, layout.width + layout.height - 2, dtype=np.int64),
        info={"wall_cells": cells},
    )


@dataclass(frozen=True)
class NoiseVariables:
    """``n`` noisy variables ``noise1 .. noiseN``: Normal(``mean``, ``std``) draws rounded to
    ``decimals`` places, independent of the state and redrawn at every reset and step (§4.5).

    Draws are clipped to ``mean +- 10 std`` (:attr:`low`, :attr:`high`) so that the gymnasium Box has
    finite bounds; a normal draw lands outside that range with probability about 1e-23, so the
    clipping never shows in practice.
    """

    n: int
    mean: float = 10.0
    std: float = 10.0
    decimals: int = 2

    def __post_init__(self) -> None:
        if not isinstance(self.n, int) or self.n < 0:
            raise ValueError(f"number of noisy variables must be a non-negative integer, got {self.n!r}")

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f"noise{i + 1}" for i in range(self.n))

    @property
    def groups(self) -> dict[str, str]:
        return {name: "noise" for name in self.names}

    @property
    def low(self) -> float:
        return self.mean - 10 * self.std

    @property
    def high(self) -> float:
        return self.mean + 10 * self.std

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """One fresh draw of the ``n`` values (float64)."""
        return np.round(np.clip(rng.normal(self.mean, self.std, self.n), self.low, self.high), self.decimals)
