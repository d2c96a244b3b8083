"""The layout documents the property tests of both layout kinds break, and how each kind reads them.

A :class:`LayoutKind` is what those tests need of the grid or the kitchen layouts: sampled documents to
edit, what reading a layout file does, and the layout's own JSON reader. The tests that ask the same of
both kinds run over :data:`KINDS` (``test_layout_file_properties.py``); the ones particular to a kind
stay in its own property test module.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from hypothesis import strategies as st

from scenes.errors import InvalidLayoutError, LayoutError
from scenes.grid_layout import GridLayout
from scenes.grid_rules import check_solvable
from scenes.grid_sampler import ThreeRoomSampler
from scenes.kitchen_layout import KitchenLayout
from scenes.kitchen_sampler import KitchenLayoutSampler
from tests.scenes.json_edits import Path


def assert_one_line_layout_error(exc: BaseException, kind: type[LayoutError] = InvalidLayoutError) -> str:
    """``exc`` is a ``kind`` with a one-line message; returns the message."""
    assert isinstance(exc, kind), f"{type(exc).__name__}: {exc}"
    message = str(exc)
    assert message and "\n" not in message
    return message


def parse_grid(doc: Any) -> GridLayout:
    """What reading a grid layout file does: validate the document, then search for the goal."""
    layout = GridLayout.from_json(json.dumps(doc))
    check_solvable(layout)
    return layout


def parse_kitchen(doc: Any) -> KitchenLayout:
    """What reading a kitchen layout file does (the simulator's solvability check is kitchen_sim's)."""
    return KitchenLayout.from_json(json.dumps(doc))


@dataclass(frozen=True)
class LayoutKind:
    """One kind of layout as the layout-file property tests see it."""

    documents: st.SearchStrategy
    """Documents of sampled layouts."""
    parse: Callable[[Any], Any]
    """A document -> its layout, or a :class:`LayoutError`."""
    from_dict: Callable[[Any], Any]
    """The layout class's document reader (its layouts write their JSON text with ``to_json``)."""
    from_json: Callable[[str], Any]
    """The layout class's JSON reader."""
    defaults: frozenset[Path] = frozenset()
    """Fields whose absence reads as the value a written layout has: dropping one changes nothing."""
    optional_keys: frozenset[str] = frozenset()
    """Keys (at any depth) whose removal leaves another valid layout."""
    equality_checked: frozenset[Path] = frozenset()
    """Fields compared with ``==`` (``true`` and ``1.0`` read as 1): a wrong value equal to the right one
    is not drawn, and a wrong one may be refused as an unsupported value rather than by name."""


#: Sampler seeds: a document per seed.
SEEDS = st.integers(0, 2**32 - 1)
GRID = LayoutKind(
    SEEDS.map(lambda seed: ThreeRoomSampler().sample(np.random.default_rng(seed)).to_dict()),
    parse_grid,
    GridLayout.from_dict,
    GridLayout.from_json,
    defaults=frozenset({("format",), ("version",)}),
    equality_checked=frozenset({("version",)}),
)
#: Kitchen documents always have a counter appliance, so every kind of entry is there to break.
ALL_APPLIANCES = KitchenLayoutSampler(appliance_probability=1.0)
KITCHEN = LayoutKind(
    SEEDS.map(lambda seed: ALL_APPLIANCES.sample(np.random.default_rng(seed)).to_dict()),
    parse_kitchen,
    KitchenLayout.from_dict,
    KitchenLayout.from_json,
    optional_keys=frozenset({"name", "counter_appliances", "island"}),
    equality_checked=frozenset({("version",), ("grid_size",), ("cell_size",)}),
)
KINDS = {"grid": GRID, "kitchen": KITCHEN}

#: Any JSON value: small numbers (the range of positions and sizes), huge ones, NaN, strings, nesting.
json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-3, 30)
    | st.integers()
    | st.floats(-3, 30)
    | st.floats()
    | st.text(max_size=5),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=3), inner, max_size=3),
    max_leaves=6,
)
#: Edits for :func:`tests.scenes.json_edits.apply_edits`: ``(node pick, remove?, replacement)``.
document_edits = st.lists(
    st.tuples(st.integers(0, 10**6), st.booleans(), json_values), min_size=1, max_size=3
)


def wrong_type(value: Any) -> st.SearchStrategy:
    """JSON values of another type than ``value`` (booleans and floats count as non-integers)."""
    others = {
        "bool": st.one_of(st.none(), st.integers(0, 1), st.text(max_size=3), st.just([])),
        "int": st.one_of(st.none(), st.booleans(), st.floats(0.5, 9.5), st.text(max_size=3), st.just([])),
        "float": st.one_of(st.none(), st.booleans(), st.text(max_size=3), st.just([0.25]), st.just({})),
        "str": st.one_of(st.none(), st.booleans(), st.integers(-3, 9), st.just(["Pan"]), st.just({})),
        "list": st.one_of(st.none(), st.integers(-3, 9), st.text(max_size=3), st.just({"x": 1})),
        "dict": st.one_of(st.none(), st.integers(-3, 9), st.text(max_size=3), st.just([1, 2])),
    }
    return others[type(value).__name__]
