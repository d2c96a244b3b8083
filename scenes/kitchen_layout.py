"""Kitchen layouts as data: the 16x16 grid of 0.25 m cells of the dissertation's §4.6 kitchens.

A :class:`KitchenLayout` says *where things are*, nothing about physics or rendering (that is
``kitchen_sim``'s job), so layouts can be sampled, validated and stored without PyBullet.

Coordinates
    Cell ``(x, y)`` covers ``[x*0.25, (x+1)*0.25] x [y*0.25, (y+1)*0.25]`` metres; the room is the
    4 m x 4 m square ``[0, 4]^2`` with walls just outside it. ``x`` grows east, ``y`` grows north.
    A :class:`Rect` ``(x, y, w, h)`` covers cells ``x..x+w-1`` by ``y..y+h-1``.

Rotation / facing index (the agent's rotation and the side an appliance's front faces)
    ``0`` north (+y), ``1`` east (+x), ``2`` south (-y), ``3`` west (-x); ``RotateRight`` adds one,
    so the index times 90 is a clockwise heading in degrees, as AI2-THOR reports ``rotation.y``.

What a layout holds
    - ``counters``: rectangles of counter (each one ``CounterTop`` instance; ``island=True`` for a free
      standing one). They block movement; small objects rest on their cells.
    - ``units``: floor-standing appliances that block movement: ``Fridge`` (tall), ``Stove`` (a counter
      height range with one ``StoveBurner`` per cell, 2 or 4 cells) and ``Sink`` (a cabinet with a basin;
      scenery, as the dissertation's Table 4.2 has no sink object).
    - ``counter_appliances``: ``Microwave`` and ``Toaster`` standing on counter cells.
    - ``objects``: small pickupable objects, one per counter cell, each resting on the counter under it.
    - ``agent``: the layout's own start pose (environments may sample other starts).

Instance names (:func:`instance_names`)
    ``CounterTop`` and ``StoveBurner`` are always numbered from 1 (``CounterTop_1``, ``StoveBurner_2``):
    counters in the order of ``counters``, burners in the order of the stove's cells sorted by ``(y, x)``.
    Every other type is its bare name (``Pan``, ``Fridge``) when the layout has one of it, and is numbered
    ``Apple_1``, ``Apple_2``... in list order when it has several.
"""

from __future__ import annotations

import json
import math
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from scenes import kitchen_parts
from scenes.errors import InvalidLayoutError, UnsolvableLayoutError
from scenes.json_input import JSONInputError, parse, read_capped
from scenes.kitchen_document import FORMAT, FORMAT_VERSION, document_text, read_document
from scenes.kitchen_fields import _check_facing
from scenes.kitchen_grid import CELL_SIZE, DIRECTIONS, GRID_SIZE, Rect
from scenes.kitchen_parts import (
    PICKUPABLE_TYPES,
    AgentStart,
    Counter,
    CounterAppliance,
    FloorUnit,
    SmallObject,
)

__all__ = [  # with the parts' names, re-exported
    "CELL_SIZE",
    "DIRECTIONS",
    "FORMAT",
    "FORMAT_VERSION",
    "GRID_SIZE",
    "NUMBERED_TYPES",
    "KitchenLayout",
    "Rect",
    "check_reachable",
    "instance_names",
    "load_layout_file",
    *kitchen_parts.__all__,
]

# The grid, the parts and the file format live in their own modules (imported above) and are
# re-exported here, so ``from scenes.kitchen_layout import ...`` keeps working for all of them.

#: Types whose instances are always numbered, even when there is only one.
NUMBERED_TYPES = ("CounterTop", "StoveBurner")

_STOVE_SHAPES = ((2, 2), (2, 1), (1, 2))
_APPLIANCE_SHAPES = {"Microwave": ((2, 1), (1, 2)), "Toaster": ((1, 1),)}


@dataclass(frozen=True)
class KitchenLayout:
    """One kitchen: counters, appliances, small objects and the agent start on the 16x16 grid.

    Construct freely; call :meth:`validate` (done by :meth:`from_dict`) to check it is well formed.
    """

    counters: tuple[Counter, ...]
    units: tuple[FloorUnit, ...]
    counter_appliances: tuple[CounterAppliance, ...]
    objects: tuple[SmallObject, ...]
    agent: AgentStart
    name: str = ""
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False, hash=False)

    # ----------------------------------------------------------------------------------- geometry
    @property
    def stove(self) -> FloorUnit:
        """The one stove (validated to exist)."""
        return next(u for u in self.units if u.type == "Stove")

    def blocked_cells(self) -> frozenset[tuple[int, int]]:
        """Cells the agent cannot enter: counters, islands and floor units."""
        if "blocked" not in self._cache:
            cells: set[tuple[int, int]] = set()
            for counter in self.counters:
                cells.update(counter.rect.cells())
            for unit in self.units:
                cells.update(unit.rect.cells())
            self._cache["blocked"] = frozenset(cells)
        return self._cache["blocked"]

    def is_free(self, cell: tuple[int, int]) -> bool:
        """True for a floor cell inside the grid that nothing blocks."""
        x, y = cell
        return 0 <= x < GRID_SIZE and 0 <= y < GRID_SIZE and cell not in self.blocked_cells()

    def reachable_cells(self, start: tuple[int, int] | None = None) -> tuple[tuple[int, int], ...]:
        """Free cells reachable from ``start`` (default: the agent start) by 4-neighbour moves, sorted."""
        origin = (self.agent.x, self.agent.y) if start is None else start
        if not self.is_free(origin):
            return ()
        seen = {origin}
        queue = deque([origin])
        while queue:
            x, y = queue.popleft()
            for dx, dy in DIRECTIONS:
                nxt = (x + dx, y + dy)
                if nxt not in seen and self.is_free(nxt):
                    seen.add(nxt)
                    queue.append(nxt)
        return tuple(sorted(seen, key=lambda c: (c[1], c[0])))

    def counter_slots(self, index: int) -> tuple[tuple[int, int], ...]:
        """Cells of counter ``index`` an object can rest on: its cells minus counter-appliance cells."""
        taken = {c for a in self.counter_appliances for c in a.rect.cells()}
        return tuple(c for c in self.counters[index].rect.cells() if c not in taken)

    def counter_front(self, index: int) -> int:
        """Facing index of counter ``index``'s front: the side with the most free floor cells beside it.

        Objects placed on the counter turn their handles this way; ties go to the lower index.
        """
        rect = self.counters[index].rect
        best, best_count = 0, -1
        for facing, (dx, dy) in enumerate(DIRECTIONS):
            count = sum(
                1
                for (cx, cy) in rect.cells()
                if not rect.contains((cx + dx, cy + dy)) and (self.is_free((cx + dx, cy + dy)))
            )
            if count > best_count:
                best, best_count = facing, count
        return best

    def burner_cells(self) -> tuple[tuple[int, int], ...]:
        """One burner per stove cell, in ``StoveBurner_1, _2, ...`` order."""
        return self.stove.rect.cells()

    def counter_of(self, cell: tuple[int, int]) -> int | None:
        """Index of the counter covering ``cell``, or ``None``."""
        for i, counter in enumerate(self.counters):
            if counter.rect.contains(cell):
                return i
        return None

    # --------------------------------------------------------------------------------- validation
    def validate(self) -> KitchenLayout:
        """Check the layout is well formed; raise :class:`InvalidLayoutError` naming the problem.

        Checked: every rectangle inside the grid; counters and floor units never overlap; exactly one
        stove with 2 or 4 cells; counter appliances on a single counter, not overlapping; small objects of
        a pickupable type, one per cell, on counter cells free of appliances; exactly one Pan; the agent
        start on a free cell; facing and rotation indices in 0..3. Returns ``self`` for chaining.
        """
        floor: dict[tuple[int, int], str] = {}

        def claim(rect: Rect, what: str) -> None:
            if not rect.inside_grid():
                raise InvalidLayoutError(
                    f"{what} {tuple(rect.to_list())} is outside the {GRID_SIZE}x{GRID_SIZE} grid"
                )
            for cell in rect.cells():
                if cell in floor:
                    raise InvalidLayoutError(f"{what} overlaps {floor[cell]} at cell {cell}")
                floor[cell] = what

        for i, counter in enumerate(self.counters):
            claim(counter.rect, f"counters[{i}]")
        for i, unit in enumerate(self.units):
            claim(unit.rect, unit.checked(f"units[{i}]"))
        if not self.counters:
            raise InvalidLayoutError("a kitchen needs at least one counter")
        stoves = [u for u in self.units if u.type == "Stove"]
        if len(stoves) != 1:
            raise InvalidLayoutError(f"a kitchen needs exactly one Stove, found {len(stoves)}")
        if (stoves[0].rect.w, stoves[0].rect.h) not in _STOVE_SHAPES:
            raise InvalidLayoutError(
                "the Stove must be 2x2, 2x1 or 1x2 cells (one burner per cell), "
                f"not {stoves[0].rect.w}x{stoves[0].rect.h}"
            )

        on_counter: dict[tuple[int, int], str] = {}
        for i, app in enumerate(self.counter_appliances):
            what = app.checked(f"counter_appliances[{i}]")
            if (app.rect.w, app.rect.h) not in _APPLIANCE_SHAPES[app.type]:
                raise InvalidLayoutError(
                    f"{what} has size {app.rect.w}x{app.rect.h}, expected one of "
                    f"{', '.join(f'{w}x{h}' for w, h in _APPLIANCE_SHAPES[app.type])}"
                )
            if not app.rect.inside_grid():
                raise InvalidLayoutError(f"{what} {tuple(app.rect.to_list())} is outside the grid")
            homes = {self.counter_of(c) for c in app.rect.cells()}
            if None in homes or len(homes) != 1:
                raise InvalidLayoutError(
                    f"{what} at {tuple(app.rect.to_list())} does not stand on a single counter"
                )
            for cell in app.rect.cells():
                if cell in on_counter:
                    raise InvalidLayoutError(f"{what} overlaps {on_counter[cell]} at cell {cell}")
                on_counter[cell] = what

        pans = 0
        for i, obj in enumerate(self.objects):
            what = f"objects[{i}] ({obj.type})"
            if obj.type not in PICKUPABLE_TYPES:
                raise InvalidLayoutError(
                    f"objects[{i}]: unknown type {obj.type!r} (known: {', '.join(PICKUPABLE_TYPES)})"
                )
            pans += obj.type == "Pan"
            if self.counter_of(obj.cell) is None:
                raise InvalidLayoutError(f"{what} at cell {obj.cell} is not on a counter")
            if obj.cell in on_counter:
                raise InvalidLayoutError(f"{what} at cell {obj.cell} collides with {on_counter[obj.cell]}")
            on_counter[obj.cell] = what
        if pans != 1:
            raise InvalidLayoutError(f"a kitchen needs exactly one Pan, found {pans}")

        _check_facing(self.agent.rotation, "agent rotation")
        start = (self.agent.x, self.agent.y)
        if not (0 <= start[0] < GRID_SIZE and 0 <= start[1] < GRID_SIZE):
            raise InvalidLayoutError(f"agent start {start} is outside the {GRID_SIZE}x{GRID_SIZE} grid")
        if start in floor:
            raise InvalidLayoutError(f"agent start {start} is inside {floor[start]}")
        return self

    # ------------------------------------------------------------------------------ serialisation
    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (the versioned file format)."""
        return {
            "format": FORMAT,
            "version": FORMAT_VERSION,
            "name": self.name,
            "grid_size": GRID_SIZE,
            "cell_size": CELL_SIZE,
            "counters": [{"rect": c.rect.to_list(), "island": c.island} for c in self.counters],
            "units": [u.to_dict() for u in self.units],
            "counter_appliances": [a.to_dict() for a in self.counter_appliances],
            "objects": [{"type": o.type, "cell": list(o.cell)} for o in self.objects],
            "agent": {"x": self.agent.x, "y": self.agent.y, "rotation": self.agent.rotation},
        }

    def to_json(self) -> str:
        """Stable, diff-friendly JSON text (one line per entry, newline at the end)."""
        return document_text(self.to_dict())

    @classmethod
    def from_dict(cls, doc: Any) -> KitchenLayout:
        """Parse and validate a layout document; raise :class:`InvalidLayoutError` naming the problem."""
        return cls(*read_document(doc)).validate()

    @classmethod
    def from_json(cls, text: str) -> KitchenLayout:
        """Parse JSON text; malformed JSON is an :class:`InvalidLayoutError` with line and column."""
        try:
            doc = parse(text)
        except json.JSONDecodeError as exc:
            raise InvalidLayoutError(
                f"not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
            ) from None
        except JSONInputError as exc:
            raise InvalidLayoutError(f"not a usable layout document: {exc}") from None
        return cls.from_dict(doc)


def load_layout_file(path: str | Path) -> KitchenLayout:
    """Read a layout file; every problem becomes one :class:`InvalidLayoutError` line naming the file."""
    path = Path(path)
    try:
        text = read_capped(path)
    except FileNotFoundError:
        raise InvalidLayoutError(f"{path}: no such layout file") from None
    except OSError as exc:
        raise InvalidLayoutError(f"{path}: cannot read layout file ({exc.strerror or exc})") from None
    except (UnicodeDecodeError, JSONInputError) as exc:
        raise InvalidLayoutError(f"{path}: cannot read layout file ({exc})") from None
    try:
        return KitchenLayout.from_json(text)
    except InvalidLayoutError as exc:
        raise InvalidLayoutError(f"{path}: {exc}") from None


def instance_names(layout: KitchenLayout) -> dict[str, list[str]]:
    """Stable instance names per kind, by the rule in the module docstring.

    Returns ``{"CounterTop": [...], "StoveBurner": [...], "units": [...], "counter_appliances": [...],
    "objects": [...]}``, each list aligned with the layout's own lists (``units`` has ``None`` for the
    Stove body, whose burners are the metadata objects; a Sink is named though it is scenery unless a
    task makes it a receptacle).
    """

    def numbered(types: list[str]) -> list[str]:
        totals: dict[str, int] = {}
        for t in types:
            totals[t] = totals.get(t, 0) + 1
        seen: dict[str, int] = {}
        names = []
        for t in types:
            seen[t] = seen.get(t, 0) + 1
            names.append(f"{t}_{seen[t]}" if totals[t] > 1 or t in NUMBERED_TYPES else t)
        return names

    named_units = [u.type for u in layout.units if u.type != "Stove"]
    unit_names = iter(numbered(named_units))
    return {
        "CounterTop": numbered(["CounterTop"] * len(layout.counters)),
        "StoveBurner": numbered(["StoveBurner"] * len(layout.burner_cells())),
        "units": [None if u.type == "Stove" else next(unit_names) for u in layout.units],
        "counter_appliances": numbered([a.type for a in layout.counter_appliances]),
        "objects": numbered([o.type for o in layout.objects]),
    }


def check_reachable(layout: KitchenLayout, reach: float = 1.5) -> None:
    """Cheap necessary condition for the pan task; raise :class:`UnsolvableLayoutError` if it fails.

    The pan's cell and at least one burner cell must each lie within ``reach`` metres (horizontally,
    cell centre to cell centre) of a floor cell reachable from the agent start. The authoritative check,
    which runs the simulator's visibility and put-down rules, is ``kitchen_sim.planning.check_solvable``;
    this one lets a sampler reject hopeless layouts without PyBullet.
    """
    cells = layout.reachable_cells()
    if not cells:
        raise UnsolvableLayoutError(f"agent start ({layout.agent.x}, {layout.agent.y}) is not on a free cell")

    def near(target: tuple[int, int]) -> bool:
        return any(math.dist(c, target) * CELL_SIZE <= reach for c in cells)

    pan = next(o.cell for o in layout.objects if o.type == "Pan")
    if not near(pan):
        raise UnsolvableLayoutError(f"no reachable floor cell within {reach} m of the Pan at {pan}")
    if not any(near(b) for b in layout.burner_cells()):
        raise UnsolvableLayoutError(f"no reachable floor cell within {reach} m of a stove burner")
