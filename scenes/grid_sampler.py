"""The three-room key-door distribution of dissertation §4.1, and the seeded 50 + 20 domain suite.

A sampled domain (default 10x10, so an 8x8 interior inside the outer walls):

- two inner vertical walls at sampled columns ``c1 < c2`` split the interior into three rooms in a
  row, each room at least one column wide;
- each inner wall has one door at a sampled row: door A in wall ``c1`` (room 1 -> room 2), door B in
  wall ``c2`` (room 2 -> room 3);
- the two pair colours are drawn without replacement from a palette of four
  (:data:`scenes.grid_layout.DEFAULT_PALETTE`);
- key A and the agent start are two distinct cells of room 1, the agent's direction is uniform;
  key B lies in room 2 (so it cannot be reached before door A opens) and the goal in room 3.

All choices are uniform. Every sampled layout is checked by breadth-first search over the dynamics
(:func:`scenes.grid_rules.check_solvable`) and resampled if unsolvable or excluded; after
``max_attempts`` tries the sampler raises :class:`~scenes.errors.SamplingError`.

Randomness comes only from the ``numpy.random.Generator`` passed to :meth:`ThreeRoomSampler.sample`.
"""

from __future__ import annotations

import functools
from collections.abc import Container
from dataclasses import dataclass

import numpy as np

from scenes.errors import LayoutError, SamplingError
from scenes.grid_layout import COLOURS, DEFAULT_PALETTE, Cell, GridLayout, KeyDoorPair
from scenes.grid_rules import check_solvable

__all__ = [
    "GridSuite",
    "ThreeRoomSampler",
    "sample_suite",
    "suite_layout",
    "N_TRAIN",
    "N_TEST",
    "N_VALIDATION",
]

N_TRAIN = 50
N_TEST = 20
N_VALIDATION = 10
"""The last ``N_VALIDATION`` training layouts are held out: settings are chosen on them, never on test."""


@dataclass(frozen=True)
class ThreeRoomSampler:
    """Samples solvable three-room key-door layouts (dissertation §4.1).

    ``width`` and ``height`` include the outer walls. ``palette`` holds the colours pairs are drawn
    from (at least two distinct Minigrid colour names). ``max_attempts`` bounds the rejection loop.
    """

    width: int = 10
    height: int = 10
    palette: tuple[str, ...] = DEFAULT_PALETTE
    max_attempts: int = 100

    def __post_init__(self) -> None:
        for name in ("width", "height", "max_attempts"):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool):
                raise ValueError(f"{name} must be an integer, got {value!r}")
            object.__setattr__(self, name, int(value))  # numpy integers become ints the layout accepts
        if self.width < 7:
            raise ValueError(
                f"a three-room grid needs width >= 7 (3 rooms, 2 inner walls, 2 outer), got {self.width}"
            )
        if self.height < 3:
            raise ValueError(f"a three-room grid needs height >= 3, got {self.height}")
        if len(set(self.palette)) < 2 or len(set(self.palette)) != len(self.palette):
            raise ValueError(f"palette needs at least two distinct colours, got {self.palette!r}")
        unknown = [c for c in self.palette if c not in COLOURS]
        if unknown:
            raise ValueError(f"unknown palette colour {unknown[0]!r} (known: {', '.join(COLOURS)})")
        if self.max_attempts < 1:
            raise ValueError(f"max_attempts must be >= 1, got {self.max_attempts}")
        if not self.wall_columns():
            raise ValueError(f"a {self.width}x{self.height} grid has no room for three rooms")

    def wall_columns(self) -> list[tuple[int, int]]:
        """Every admissible ``(c1, c2)``: three rooms of >= 1 column, room 1 with >= 2 cells."""
        rows = self.height - 2
        last = self.width - 2  # last interior column
        return [(c1, c2) for c1 in range(2, last) for c2 in range(c1 + 2, last) if (c1 - 1) * rows >= 2]

    def sample(self, rng: np.random.Generator, exclude: Container[GridLayout] = ()) -> GridLayout:
        """Draw one solvable layout not in ``exclude``; raise :class:`SamplingError` after
        ``max_attempts`` rejected draws."""
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        last_problem = "none"
        for _ in range(self.max_attempts):
            layout = self._draw(rng)
            if layout in exclude:
                last_problem = "layout already taken"
                continue
            try:
                check_solvable(layout)
            except LayoutError as exc:
                last_problem = str(exc)
                continue
            return layout
        raise SamplingError(
            f"no valid {self.width}x{self.height} three-room layout in {self.max_attempts} attempts "
            f"(last problem: {last_problem})"
        )

    def _draw(self, rng: np.random.Generator) -> GridLayout:
        w, h = self.width, self.height
        columns = self.wall_columns()
        c1, c2 = columns[int(rng.integers(len(columns)))]
        door_a = (c1, int(rng.integers(1, h - 1)))
        door_b = (c2, int(rng.integers(1, h - 1)))
        picked = rng.choice(len(self.palette), size=2, replace=False)
        colour_a, colour_b = (self.palette[int(i)] for i in picked)

        def room(first: int, last: int) -> list[Cell]:
            return [(x, y) for y in range(1, h - 1) for x in range(first, last + 1)]

        room1, room2, room3 = room(1, c1 - 1), room(c1 + 1, c2 - 1), room(c2 + 1, w - 2)
        i_key, i_agent = rng.choice(len(room1), size=2, replace=False)
        key_a, start = room1[int(i_key)], room1[int(i_agent)]
        key_b = room2[int(rng.integers(len(room2)))]
        goal = room3[int(rng.integers(len(room3)))]
        direction = int(rng.integers(4))
        walls = {(x, y) for x in range(w) for y in (0, h - 1)}
        walls |= {(x, y) for x in (0, w - 1) for y in range(h)}
        walls |= {(c, y) for c in (c1, c2) for y in range(1, h - 1)}
        walls -= {door_a, door_b}
        return GridLayout(
            width=w,
            height=h,
            walls=frozenset(walls),
            pairs=(KeyDoorPair(colour_a, key_a, door_a), KeyDoorPair(colour_b, key_b, door_b)),
            goal=goal,
            agent_start=start,
            agent_direction=direction,
        )


@dataclass(frozen=True)
class GridSuite:
    """The domains of one suite seed: ``train`` (50 by default) and ``test`` (20), all distinct."""

    seed: int
    train: tuple[GridLayout, ...]
    test: tuple[GridLayout, ...]

    @property
    def fit_indices(self) -> tuple[int, ...]:
        """Indices into :attr:`train` of the layouts learning may use: all but the validation ones."""
        return tuple(range(max(0, len(self.train) - N_VALIDATION)))

    @property
    def validation_indices(self) -> tuple[int, ...]:
        """Indices into :attr:`train` of the validation layouts (the last :data:`N_VALIDATION`)."""
        return tuple(range(max(0, len(self.train) - N_VALIDATION), len(self.train)))

    def split(self, name: str) -> tuple[GridLayout, ...]:
        """``'train'`` (all 50, validation included), ``'fit'``, ``'validation'`` or ``'test'``."""
        if name == "train":
            return self.train
        if name == "test":
            return self.test
        if name in ("fit", "validation"):
            indices = self.fit_indices if name == "fit" else self.validation_indices
            return tuple(self.train[i] for i in indices)
        raise ValueError(f"unknown split {name!r} (known: 'train', 'fit', 'validation', 'test')")


def sample_suite(
    seed: int, n_train: int = N_TRAIN, n_test: int = N_TEST, sampler: ThreeRoomSampler | None = None
) -> GridSuite:
    """The training and test domains of one suite seed; the same seed always gives the same suite.

    Training and test layouts come from two independent child streams of ``SeedSequence(seed)``, so
    changing ``n_test`` never changes the training domains; test layouts are drawn excluding the
    training ones, so the held-out domains are truly unseen. Results for the default sampler are
    cached (layouts are immutable).
    """
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise ValueError(f"suite seed must be a non-negative integer, got {seed!r}")
    if n_train < 0 or n_test < 0:
        raise ValueError(f"domain counts must be >= 0, got n_train={n_train}, n_test={n_test}")
    if sampler is None or sampler == ThreeRoomSampler():
        return _default_suite(int(seed), n_train, n_test)
    return _sample_suite(int(seed), n_train, n_test, sampler)


@functools.lru_cache(maxsize=16)
def _default_suite(seed: int, n_train: int, n_test: int) -> GridSuite:
    return _sample_suite(seed, n_train, n_test, ThreeRoomSampler())


def _sample_suite(seed: int, n_train: int, n_test: int, sampler: ThreeRoomSampler) -> GridSuite:
    train_seq, test_seq = np.random.SeedSequence(seed).spawn(2)
    taken: set[GridLayout] = set()
    splits = []
    for seq, count in ((train_seq, n_train), (test_seq, n_test)):
        rng = np.random.default_rng(seq)
        layouts = []
        for _ in range(count):
            layout = sampler.sample(rng, exclude=taken)
            taken.add(layout)
            layouts.append(layout)
        splits.append(tuple(layouts))
    return GridSuite(seed=seed, train=splits[0], test=splits[1])


def suite_layout(seed: int, split: str, index: int) -> GridLayout:
    """Domain ``index`` of ``split`` in suite ``seed`` (a bad split or index raises ``ValueError``)."""
    layouts = sample_suite(seed).split(split)
    if not isinstance(index, (int, np.integer)) or not 0 <= index < len(layouts):
        raise ValueError(f"domain index {index!r} out of range for split {split!r} (0..{len(layouts) - 1})")
    return layouts[int(index)]
