"""Sample kitchen layouts: counters along walls (optionally an island), appliances, small objects.

The sampler follows robosuite's placement samplers: ``sample(rng)`` draws a candidate from an explicit
``numpy.random.Generator``, rejects it unless every check passes, and after ``max_attempts`` candidates
raises :class:`scenes.errors.SamplingError` naming the last problem.

A candidate is built in this order:

1. a style: counters along one wall (with an island), two adjacent walls (L), two opposite walls
   (galley) or three walls (U); each counter run is two cells (0.5 m) deep, a corner belongs to one run;
2. the floor units inside the runs: a Fridge (2x2, tall), a Stove (2x2 cells = 4 burners, or 1x2 = 2
   burners) and a Sink (2x2); the rest of each run becomes ``CounterTop`` rectangles, long ones split;
3. optionally an island counter in the middle, at least two cells from everything else;
4. a Microwave and a Toaster on the back row of wall counters (each with some probability);
5. one Pan and a few other small objects on free counter cells (the cell the pan's handle points at is
   left empty), then the agent start on a free cell.

A candidate is accepted when it validates, every free floor cell is connected, the front of every floor
unit opens onto free floor, :func:`scenes.kitchen_layout.check_reachable` passes, and the optional
``validator`` (for example ``kitchen_sim.planning.check_solvable``, which runs the simulator) accepts it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from scenes.errors import LayoutError, SamplingError
from scenes.kitchen_layout import (
    DIRECTIONS,
    GRID_SIZE,
    PICKUPABLE_TYPES,
    AgentStart,
    Counter,
    CounterAppliance,
    FloorUnit,
    KitchenLayout,
    Rect,
    SmallObject,
    check_reachable,
)

__all__ = ["STYLES", "KitchenLayoutSampler"]

DEPTH = 2  # counter depth in cells (0.5 m)
STYLES = ("single_island", "L", "galley", "U")
#: Wall sides in the order runs claim corners: 0 south, 1 east, 2 north, 3 west. A run on a side faces
#: the room: south -> north (0), east -> west (3), north -> south (2), west -> east (1).
_SIDE_FACING = (0, 3, 2, 1)
_ISLAND_SHAPES = ((2, 3), (3, 2), (2, 4), (4, 2), (2, 2))
_OTHER_TYPES = tuple(t for t in PICKUPABLE_TYPES if t != "Pan")


@dataclass(frozen=True)
class _Run:
    """Cells ``t0..t1-1`` along wall ``side`` (0 south, 1 east, 2 north, 3 west), two cells deep."""

    side: int
    t0: int
    t1: int

    def rect(self, a: int, b: int) -> Rect:
        """The run's cells ``a..b-1`` along the wall as a rectangle, full depth."""
        far = GRID_SIZE - DEPTH
        if self.side == 0:
            return Rect(a, 0, b - a, DEPTH)
        if self.side == 2:
            return Rect(a, far, b - a, DEPTH)
        if self.side == 3:
            return Rect(0, a, DEPTH, b - a)
        return Rect(far, a, DEPTH, b - a)

    def back_rect(self, a: int, b: int) -> Rect:
        """The wall-side row of cells ``a..b-1`` (where a microwave or toaster stands)."""
        far = GRID_SIZE - 1
        if self.side == 0:
            return Rect(a, 0, b - a, 1)
        if self.side == 2:
            return Rect(a, far, b - a, 1)
        if self.side == 3:
            return Rect(0, a, 1, b - a)
        return Rect(far, a, 1, b - a)


@dataclass(frozen=True)
class KitchenLayoutSampler:
    """Draws valid kitchen layouts; ``sample(rng)`` raises :class:`SamplingError` after ``max_attempts``.

    Args:
        max_attempts: candidates tried before giving up.
        min_objects: fewest small objects (the Pan included).
        max_objects: most small objects.
        island_probability: chance of an island in styles that do not require one.
        appliance_probability: chance of each of Microwave and Toaster.
        validator: extra check called on each candidate; raises a ``LayoutError`` to reject it.
    """

    max_attempts: int = 200
    min_objects: int = 4
    max_objects: int = 8
    island_probability: float = 0.4
    appliance_probability: float = 0.7
    validator: Callable[[KitchenLayout], None] | None = None

    def sample(self, rng: np.random.Generator, name: str = "") -> KitchenLayout:
        """Return the first candidate drawn from ``rng`` that passes every check."""
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, not {type(rng).__name__}")
        if self.max_attempts < 1:
            raise ValueError(f"max_attempts must be >= 1, got {self.max_attempts}")
        if not 1 <= self.min_objects <= self.max_objects:
            raise ValueError(
                f"need 1 <= min_objects <= max_objects, got {self.min_objects}, {self.max_objects}"
            )
        problem = "no attempt made"
        for _ in range(self.max_attempts):
            try:
                layout = self._candidate(rng, name)
                layout.validate()
                _check_structure(layout)
                check_reachable(layout)
                if self.validator is not None:
                    self.validator(layout)
                return layout
            except LayoutError as exc:
                problem = str(exc)
        raise SamplingError(
            f"no valid kitchen layout after {self.max_attempts} attempts (last problem: {problem})"
        )

    # ------------------------------------------------------------------------------ candidate
    def _candidate(self, rng: np.random.Generator, name: str) -> KitchenLayout:
        style = STYLES[int(rng.integers(len(STYLES)))]
        first = int(rng.integers(4))
        sides = {
            "single_island": [first],
            "L": [first, (first + 1) % 4],
            "galley": [first, (first + 2) % 4],
            "U": [first, (first + 1) % 4, (first + 2) % 4],
        }[style]
        runs = self._runs(sorted(sides), rng)

        # Floor units: each takes a 2-cell (or 1-cell stove) stretch of some run, away from corners.
        units: list[tuple[_Run, int, int, str]] = []
        for unit_type in ("Fridge", "Stove", "Sink"):
            length = 2 if unit_type != "Stove" else int(rng.choice([1, 2]))
            placed = self._place_unit(runs, units, length, rng, at_end=unit_type == "Fridge")
            if placed is None:
                raise LayoutError(f"no room for the {unit_type}")
            units.append((*placed, unit_type))

        counters: list[Counter] = []
        counter_runs: list[tuple[_Run, int, int]] = []
        for run in runs:
            taken = sorted((a, b) for r, a, b, _ in units if r is run)
            cursor = run.t0
            for a, b in [*taken, (run.t1, run.t1)]:
                if a > cursor:
                    for lo, hi in self._split(cursor, a, rng):
                        counters.append(Counter(run.rect(lo, hi)))
                        counter_runs.append((run, lo, hi))
                cursor = max(cursor, b)

        floor_units = tuple(FloorUnit(t, r.rect(a, b), _SIDE_FACING[r.side]) for r, a, b, t in units)
        wants_island = style == "single_island" or rng.random() < self.island_probability
        if wants_island:
            island = self._place_island(counters, floor_units, rng)
            if island is None and style == "single_island":
                raise LayoutError("no room for the island")
            if island is not None:
                counters.append(Counter(island, island=True))

        appliances: list[CounterAppliance] = []
        used: set[tuple[int, int]] = set()
        for app_type, length in (("Microwave", 2), ("Toaster", 1)):
            if rng.random() >= self.appliance_probability:
                continue
            options = [(run, lo, t) for run, lo, hi in counter_runs for t in range(lo, hi - length + 1)]
            options = [
                (run, t) for run, lo, t in options if not used & set(run.back_rect(t, t + length).cells())
            ]
            if not options:
                continue
            run, t = options[int(rng.integers(len(options)))]
            rect = run.back_rect(t, t + length)
            used.update(rect.cells())
            appliances.append(CounterAppliance(app_type, rect, _SIDE_FACING[run.side]))

        draft = KitchenLayout(tuple(counters), floor_units, tuple(appliances), (), AgentStart(0, 0, 0), name)
        objects = self._objects(draft, rng)
        free = [(x, y) for y in range(GRID_SIZE) for x in range(GRID_SIZE) if draft.is_free((x, y))]
        if not free:
            raise LayoutError("no free floor cell")
        sx, sy = free[int(rng.integers(len(free)))]
        agent = AgentStart(sx, sy, int(rng.integers(4)))
        return KitchenLayout(tuple(counters), floor_units, tuple(appliances), objects, agent, name)

    def _runs(self, sides: list[int], rng: np.random.Generator) -> list[_Run]:
        """One run per side. A corner shared by two used sides belongs to the lower-numbered side (the
        other run stops two cells short); an end at an unused wall is trimmed by 0-3 cells (a doorway)."""
        runs = []
        for k, side in enumerate(sides):
            ends = []
            # Horizontal runs (south, north) end at the west (3) and east (1) walls; vertical runs
            # (east, west) end at the south (0) and north (2) walls.
            for neighbour in (3, 1) if side in (0, 2) else (0, 2):
                if neighbour in sides:
                    ends.append(DEPTH if sides.index(neighbour) < k else 0)
                else:
                    ends.append(int(rng.integers(0, 4)))
            runs.append(_Run(side, ends[0], GRID_SIZE - ends[1]))
        return runs

    @staticmethod
    def _place_unit(runs, units, length, rng, at_end):
        """A free ``length``-cell stretch of a run outside the corner blocks (where the unit's front
        would face another run); with ``at_end`` only the first or last such stretch of a run."""
        options = []
        for run in runs:
            lo, hi = max(run.t0, DEPTH), min(run.t1, GRID_SIZE - DEPTH)
            for t in range(lo, hi - length + 1):
                if at_end and t not in (lo, hi - length):
                    continue
                if any(r is run and t < b and a < t + length for r, a, b, _ in units):
                    continue
                options.append((run, t, t + length))
        if not options:
            return None
        return options[int(rng.integers(len(options)))]

    @staticmethod
    def _split(lo: int, hi: int, rng: np.random.Generator) -> list[tuple[int, int]]:
        """Cut a counter stretch longer than 7 cells in two, half of the time."""
        if hi - lo > 7 and rng.random() < 0.5:
            cut = int(rng.integers(lo + 3, hi - 2))
            return [(lo, cut), (cut, hi)]
        return [(lo, hi)]

    @staticmethod
    def _place_island(counters, units, rng) -> Rect | None:
        blocked = {c for k in counters for c in k.rect.cells()} | {c for u in units for c in u.rect.cells()}
        w, h = _ISLAND_SHAPES[int(rng.integers(len(_ISLAND_SHAPES)))]
        options = []
        for y in range(GRID_SIZE - h + 1):
            for x in range(GRID_SIZE - w + 1):
                margin = Rect(x - 2, y - 2, w + 4, h + 4)
                if (
                    margin.x < 0
                    or margin.y < 0
                    or margin.x + margin.w > GRID_SIZE
                    or margin.y + margin.h > GRID_SIZE
                ):
                    continue
                if not any(margin.contains(c) for c in blocked):
                    options.append(Rect(x, y, w, h))
        if not options:
            return None
        return options[int(rng.integers(len(options)))]

    def _objects(self, draft: KitchenLayout, rng: np.random.Generator) -> tuple[SmallObject, ...]:
        slots = [(i, c) for i in range(len(draft.counters)) for c in draft.counter_slots(i)]
        count = int(rng.integers(self.min_objects, self.max_objects + 1))
        if len(slots) < count + 1:
            raise LayoutError(f"only {len(slots)} free counter cells for {count} objects")
        pan_counter, pan_cell = slots[int(rng.integers(len(slots)))]
        dx, dy = DIRECTIONS[draft.counter_front(pan_counter)]
        handle_cell = (pan_cell[0] + dx, pan_cell[1] + dy)
        rest = [c for _, c in slots if c not in (pan_cell, handle_cell)]
        picks = rng.choice(len(rest), size=count - 1, replace=False) if count > 1 else []
        types = rng.choice(len(_OTHER_TYPES), size=count - 1, replace=True) if count > 1 else []
        placed = [SmallObject("Pan", pan_cell)]
        placed += [SmallObject(_OTHER_TYPES[int(t)], rest[int(k)]) for k, t in zip(picks, types, strict=True)]
        return tuple(sorted(placed, key=lambda o: (o.type, o.cell[1], o.cell[0])))


def _check_structure(layout: KitchenLayout) -> None:
    """Sampler-only rules: every free cell connected, every floor unit's front opens onto free floor."""
    free = {(x, y) for y in range(GRID_SIZE) for x in range(GRID_SIZE) if layout.is_free((x, y))}
    if len(layout.reachable_cells()) != len(free):
        raise LayoutError("the free floor is not connected")
    for unit in layout.units:
        dx, dy = DIRECTIONS[unit.facing]
        front = {(cx + dx, cy + dy) for cx, cy in unit.rect.cells()} - set(unit.rect.cells())
        if not all(layout.is_free(c) for c in front):
            raise LayoutError(f"the {unit.type}'s front is blocked")
