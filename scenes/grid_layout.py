"""A grid domain of the key-door suite as data: walls, two key-door pairs, goal, agent start.

A :class:`GridLayout` is a frozen, hashable value. It says *where things are*; what the agent can do
with them (moving, picking up, using), and so whether the goal can be reached, lives in
:mod:`scenes.grid_rules`, layout files checked by both in :mod:`scenes.grid_files`, and the gymnasium
environment built on them in :mod:`minigrid_like`.

Coordinates follow Farama Minigrid: ``(x, y)`` with ``x`` the column (growing to the east) and ``y``
the row (growing to the *south*); directions are ``0`` east, ``1`` south, ``2`` west, ``3`` north.

Pair A (``pairs[0]``) is the first key-door pair the task needs, pair B (``pairs[1]``) the second. The
dissertation's three-room structure (§4.1) is a property of the sampler, not of this class: any layout
whose goal can be reached is a valid domain.

JSON format (``to_json`` / ``from_json``; files: :mod:`scenes.grid_files`), one object with these fields::

    {
      "format": "factored-skills/grid-layout", "version": 1,
      "width": 10, "height": 10,
      "walls": [[0, 0], [1, 0], ...],             # wall cells, door cells excluded
      "pairs": [{"colour": "red", "key": [2, 5], "door": [3, 4]},
                {"colour": "blue", "key": [5, 1], "door": [6, 7]}],
      "goal": [8, 2],
      "agent": {"position": [1, 1], "direction": 0}
    }

Validation errors are :class:`~scenes.errors.InvalidLayoutError` with one line naming the problem,
e.g. ``missing field 'goal'`` or ``key 'red' at (12, 3) outside the 10x10 grid``.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from scenes.errors import InvalidLayoutError
from scenes.json_input import JSONInputError, parse

__all__ = [
    "COLOURS",
    "DEFAULT_PALETTE",
    "DIRECTIONS",
    "DIRECTION_NAMES",
    "FORMAT",
    "VERSION",
    "Cell",
    "GridLayout",
    "KeyDoorPair",
]

Cell = tuple[int, int]

#: Farama Minigrid's six colour names, in Minigrid's index order (``COLOR_TO_IDX``). Colour indices
#: used in cell codes (see :mod:`minigrid_like.observations`) are positions in this tuple.
COLOURS: tuple[str, ...] = ("red", "green", "blue", "purple", "yellow", "grey")

#: The palette of four that the sampler draws pair colours from (without replacement). Green is left out
#: because it is the goal's colour and grey because it is the walls' colour, so every colour in a picture
#: of a domain means one thing.
DEFAULT_PALETTE: tuple[str, ...] = ("red", "blue", "purple", "yellow")

#: Unit steps ``(dx, dy)`` for direction 0 east, 1 south, 2 west, 3 north (Minigrid's ``DIR_TO_VEC``).
DIRECTIONS: tuple[Cell, ...] = ((1, 0), (0, 1), (-1, 0), (0, -1))
DIRECTION_NAMES: tuple[str, ...] = ("east", "south", "west", "north")

FORMAT = "factored-skills/grid-layout"
VERSION = 1
MAX_SIDE = 256
"""Largest width or height accepted: the rules and tables have a row per cell, so an absurd size in a
layout file must be refused as bad input rather than exhaust memory (the suite's grids are 10x10)."""


def _fmt(cell: Cell) -> str:
    return f"({cell[0]}, {cell[1]})"


@dataclass(frozen=True)
class KeyDoorPair:
    """A key and the locked door it opens, both of one colour."""

    colour: str
    key: Cell
    door: Cell


@dataclass(frozen=True)
class GridLayout:
    """One domain of the grid suite: a ``width`` x ``height`` grid and what stands where.

    Construction validates everything that can be checked without searching the dynamics (field
    types, colours, positions inside the grid, no two objects on one cell) and raises
    :class:`~scenes.errors.InvalidLayoutError` naming the first problem. Solvability is checked by
    :func:`scenes.grid_rules.check_solvable`, which :func:`scenes.grid_files.load_layout` calls unless
    told not to.
    """

    width: int
    height: int
    walls: frozenset[Cell]
    pairs: tuple[KeyDoorPair, KeyDoorPair]
    goal: Cell
    agent_start: Cell
    agent_direction: int

    def __post_init__(self) -> None:
        # Accept any iterable of walls / pairs but store hashable, immutable values.
        if not isinstance(self.walls, frozenset):
            object.__setattr__(
                self,
                "walls",
                frozenset(tuple(cell) if isinstance(cell, list) else cell for cell in self.walls),
            )
        if not isinstance(self.pairs, tuple):
            object.__setattr__(self, "pairs", tuple(self.pairs))
        for name in ("width", "height", "agent_direction"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool):
                raise InvalidLayoutError(f"field '{name}' must be an integer, got {value!r}")
        if self.width < 1 or self.height < 1:
            raise InvalidLayoutError(f"grid {self.width}x{self.height} has no cells")
        if self.width > MAX_SIDE or self.height > MAX_SIDE:
            raise InvalidLayoutError(
                f"grid {self.width}x{self.height} is larger than {MAX_SIDE}x{MAX_SIDE} (the rules tabulate every cell)"
            )
        if not 0 <= self.agent_direction < 4:
            raise InvalidLayoutError(
                f"agent direction {self.agent_direction} is not one of 0 east, 1 south, 2 west, 3 north"
            )
        if len(self.pairs) != 2:
            raise InvalidLayoutError(f"a layout has exactly two key-door pairs, got {len(self.pairs)}")
        colours = [pair.colour for pair in self.pairs]
        for colour in colours:
            if colour not in COLOURS:
                raise InvalidLayoutError(f"unknown colour {colour!r} (known: {', '.join(COLOURS)})")
        if colours[0] == colours[1]:
            raise InvalidLayoutError(f"both key-door pairs are {colours[0]!r}; pair colours must differ")
        occupied: dict[Cell, str] = {}

        def place(cell: Any, what: str) -> None:
            if not (
                isinstance(cell, tuple)
                and len(cell) == 2
                and all(isinstance(c, int) and not isinstance(c, bool) for c in cell)
            ):
                raise InvalidLayoutError(f"{what} position {cell!r} is not a pair of integers")
            if not (0 <= cell[0] < self.width and 0 <= cell[1] < self.height):
                raise InvalidLayoutError(
                    f"{what} at {_fmt(cell)} outside the {self.width}x{self.height} grid"
                )
            if cell in occupied:
                raise InvalidLayoutError(f"objects overlap at {_fmt(cell)}: {occupied[cell]} and {what}")
            occupied[cell] = what

        for pair in self.pairs:
            place(pair.key, f"key '{pair.colour}'")
            place(pair.door, f"door '{pair.colour}'")
        place(self.goal, "goal")
        place(self.agent_start, "agent start")
        for wall in sorted(self.walls):
            place(wall, "wall")

    # ------------------------------------------------------------------ views

    @property
    def colours(self) -> tuple[str, str]:
        """The colours of pair A and pair B."""
        return (self.pairs[0].colour, self.pairs[1].colour)

    def describe(self) -> str:
        """A one-line summary, e.g. for a demo's printout."""
        a, b = self.pairs
        return (
            f"{self.width}x{self.height}, agent {_fmt(self.agent_start)} facing "
            f"{DIRECTION_NAMES[self.agent_direction]}, {a.colour} key {_fmt(a.key)} door {_fmt(a.door)}, "
            f"{b.colour} key {_fmt(b.key)} door {_fmt(b.door)}, goal {_fmt(self.goal)}"
        )

    def to_ascii(self) -> str:
        """The grid as text: ``#`` wall, ``.`` floor, ``G`` goal, ``^>v<`` agent, ``a``/``A`` key/door of
        pair A, ``b``/``B`` of pair B. Handy in error messages and tests."""
        rows = [["." for _ in range(self.width)] for _ in range(self.height)]
        for x, y in self.walls:
            rows[y][x] = "#"
        for (kx, ky), (dx, dy), (k, d) in (
            (self.pairs[0].key, self.pairs[0].door, "aA"),
            (self.pairs[1].key, self.pairs[1].door, "bB"),
        ):
            rows[ky][kx] = k
            rows[dy][dx] = d
        rows[self.goal[1]][self.goal[0]] = "G"
        rows[self.agent_start[1]][self.agent_start[0]] = ">v<^"[self.agent_direction]
        return "\n".join("".join(row) for row in rows)

    @classmethod
    def from_ascii(cls, text: str, colours: tuple[str, str] = ("red", "blue")) -> GridLayout:
        """The inverse of :meth:`to_ascii`: build a layout from a text picture (rows of equal length,
        leading/trailing blank lines and indentation ignored). Handy for small hand-made domains.

        Does not check solvability (use :func:`scenes.grid_rules.check_solvable`).
        """
        rows = [line.strip() for line in text.strip("\n").splitlines() if line.strip()]
        if not rows or len({len(row) for row in rows}) != 1:
            raise InvalidLayoutError("an ASCII layout needs at least one row and rows of equal length")
        found: dict[str, Cell] = {}
        walls: set[Cell] = set()
        for y, row in enumerate(rows):
            for x, char in enumerate(row):
                if char == "#":
                    walls.add((x, y))
                elif char in "aAbBG>v<^":
                    key = char if char in "aAbBG" else "agent"
                    if key in found:
                        raise InvalidLayoutError(f"ASCII layout has more than one {char!r}")
                    found[key] = (x, y)
                    if key == "agent":
                        direction = ">v<^".index(char)
                elif char != ".":
                    raise InvalidLayoutError(f"unknown ASCII layout character {char!r} at {_fmt((x, y))}")
        for char, what in (("a", "key A"), ("A", "door A"), ("b", "key B"), ("B", "door B"), ("G", "goal")):
            if char not in found:
                raise InvalidLayoutError(f"ASCII layout has no {what} ({char!r})")
        if "agent" not in found:
            raise InvalidLayoutError("ASCII layout has no agent ('>', 'v', '<' or '^')")
        return cls(
            width=len(rows[0]),
            height=len(rows),
            walls=frozenset(walls),
            pairs=(
                KeyDoorPair(colours[0], found["a"], found["A"]),
                KeyDoorPair(colours[1], found["b"], found["B"]),
            ),
            goal=found["G"],
            agent_start=found["agent"],
            agent_direction=direction,
        )

    # ------------------------------------------------------------------ JSON

    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready document of this layout (walls sorted, so equal layouts give equal text)."""
        return {
            "format": FORMAT,
            "version": VERSION,
            "width": self.width,
            "height": self.height,
            "walls": [list(cell) for cell in sorted(self.walls)],
            "pairs": [
                {"colour": pair.colour, "key": list(pair.key), "door": list(pair.door)} for pair in self.pairs
            ],
            "goal": list(self.goal),
            "agent": {"position": list(self.agent_start), "direction": self.agent_direction},
        }

    def to_json(self, indent: int | None = None) -> str:
        """This layout as JSON text; :meth:`from_json` reads it back to an equal layout."""
        return json.dumps(self.to_dict(), indent=indent)

    @classmethod
    def from_dict(cls, document: Any) -> GridLayout:
        """Build and validate a layout from a parsed JSON document (solvability is not checked here).

        Raises :class:`~scenes.errors.InvalidLayoutError` naming the first problem (missing field, wrong
        type, position outside the grid, overlap).
        """
        if not isinstance(document, Mapping):
            raise InvalidLayoutError(f"a grid layout must be a JSON object, got {type(document).__name__}")
        fmt = document.get("format", FORMAT)
        if fmt != FORMAT:
            raise InvalidLayoutError(f"field 'format' is {fmt!r}, expected {FORMAT!r}")
        version = document.get("version", VERSION)
        if type(version) is not int or version != VERSION:  # true and 1.0 equal 1 but are not versions
            raise InvalidLayoutError(
                f"unsupported grid layout version {version!r} (this reader knows {VERSION})"
            )
        for name in ("width", "height", "walls", "pairs", "goal", "agent"):
            if name not in document:
                raise InvalidLayoutError(f"missing field '{name}'")
        agent = _mapping(document["agent"], "agent")
        for name in ("position", "direction"):
            if name not in agent:
                raise InvalidLayoutError(f"missing field 'agent.{name}'")
        pairs_doc = document["pairs"]
        if not isinstance(pairs_doc, list):
            raise InvalidLayoutError(f"field 'pairs' must be a list, got {type(pairs_doc).__name__}")
        pairs = []
        for i, pair_doc in enumerate(pairs_doc):
            pair_doc = _mapping(pair_doc, f"pairs[{i}]")
            for name in ("colour", "key", "door"):
                if name not in pair_doc:
                    raise InvalidLayoutError(f"missing field 'pairs[{i}].{name}'")
            colour = pair_doc["colour"]
            if not isinstance(colour, str):
                raise InvalidLayoutError(f"field 'pairs[{i}].colour' must be a string, got {colour!r}")
            pairs.append(
                KeyDoorPair(
                    colour=colour,
                    key=_cell(pair_doc["key"], f"pairs[{i}].key"),
                    door=_cell(pair_doc["door"], f"pairs[{i}].door"),
                )
            )
        walls_doc = document["walls"]
        if not isinstance(walls_doc, list):
            raise InvalidLayoutError(f"field 'walls' must be a list, got {type(walls_doc).__name__}")
        walls: set[Cell] = set()
        for i, wall in enumerate(walls_doc):
            cell = _cell(wall, f"walls[{i}]")
            if cell in walls:
                raise InvalidLayoutError(f"wall {_fmt(cell)} listed twice")
            walls.add(cell)
        return cls(
            width=_int(document["width"], "width"),
            height=_int(document["height"], "height"),
            walls=frozenset(walls),
            pairs=tuple(pairs),  # type: ignore[arg-type]
            goal=_cell(document["goal"], "goal"),
            agent_start=_cell(agent["position"], "agent.position"),
            agent_direction=_int(agent["direction"], "agent.direction"),
        )

    @classmethod
    def from_json(cls, text: str) -> GridLayout:
        """Parse JSON text (see the module docstring) into a well-formed layout (see :meth:`from_dict`)."""
        try:
            document = parse(text)
        except json.JSONDecodeError as exc:
            raise InvalidLayoutError(f"grid layout is not valid JSON: {exc}") from None
        except JSONInputError as exc:
            raise InvalidLayoutError(f"grid layout: {exc}") from None
        return cls.from_dict(document)


def _mapping(value: Any, name: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise InvalidLayoutError(f"field '{name}' must be an object, got {type(value).__name__}")
    return value


def _int(value: Any, name: str) -> int:
    if not isinstance(value, int) or isinstance(value, bool):
        raise InvalidLayoutError(f"field '{name}' must be an integer, got {value!r}")
    return value


def _cell(value: Any, name: str) -> Cell:
    if (
        not isinstance(value, (list, tuple))
        or len(value) != 2
        or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)
    ):
        raise InvalidLayoutError(f"field '{name}' must be a position [x, y] of two integers, got {value!r}")
    return (value[0], value[1])
