"""The three-room sampler of §4.1 and the seeded 50 + 20 suite."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from scenes.errors import SamplingError
from scenes.grid_layout import DEFAULT_PALETTE, GridLayout
from scenes.grid_rules import check_solvable
from scenes.grid_sampler import N_TEST, N_TRAIN, ThreeRoomSampler, sample_suite, suite_layout


def structure(layout: GridLayout) -> tuple[int, int]:
    """Check the three-room structure of a sampled layout; return the inner wall columns."""
    w, h = layout.width, layout.height
    border = {(x, y) for x in range(w) for y in (0, h - 1)} | {(x, y) for x in (0, w - 1) for y in range(h)}
    assert border <= layout.walls
    inner = layout.walls - border
    columns = sorted({x for x, _ in inner})
    assert len(columns) == 2
    c1, c2 = columns
    door_a, door_b = layout.pairs[0].door, layout.pairs[1].door
    # Each inner wall is a full column with exactly one gap: its door.
    assert {(c1, y) for y in range(1, h - 1)} - inner == {door_a}
    assert {(c2, y) for y in range(1, h - 1)} - inner == {door_b}
    assert 1 <= c1 - 1 and c1 + 1 <= c2 - 1 and c2 + 1 <= w - 2  # three non-empty rooms
    assert 1 <= layout.agent_start[0] < c1 and 1 <= layout.pairs[0].key[0] < c1  # room 1
    assert c1 < layout.pairs[1].key[0] < c2  # room 2
    assert c2 < layout.goal[0] <= w - 2  # room 3
    return c1, c2


def test_one_thousand_sampled_layouts_are_all_solvable_three_room_domains() -> None:
    sampler = ThreeRoomSampler()
    rng = np.random.default_rng(2022)
    layouts = [sampler.sample(rng) for _ in range(1000)]
    lengths = [check_solvable(layout) for layout in layouts]  # raises if any is unsolvable
    assert min(lengths) >= 8  # at least: two pick-ups, two uses, four moves
    walls_seen, colours_seen, directions = Counter(), Counter(), Counter()
    for layout in layouts:
        assert (layout.width, layout.height) == (10, 10)
        walls_seen[structure(layout)] += 1
        colours_seen[layout.colours] += 1
        directions[layout.agent_direction] += 1
        assert set(layout.colours) <= set(DEFAULT_PALETTE)
    # The sampled quantities cover their ranges: all 10 wall placements, all 12 ordered colour pairs,
    # all four directions.
    assert set(walls_seen) == set(sampler.wall_columns()) and len(walls_seen) == 10
    assert len(colours_seen) == 12
    assert set(directions) == {0, 1, 2, 3}
    assert len(set(layouts)) > 990


def test_sampling_is_deterministic_in_the_generator() -> None:
    sampler = ThreeRoomSampler()
    a = [sampler.sample(np.random.default_rng(7)) for _ in range(3)]
    assert a[0] == a[1] == a[2]
    assert sampler.sample(np.random.default_rng(8)) != a[0]


def test_a_sampler_out_of_attempts_raises_a_named_error() -> None:
    # An 8x3 grid has exactly 96 distinct three-room layouts; once all are excluded none is left.
    sampler = ThreeRoomSampler(width=8, height=3, max_attempts=50)
    rng = np.random.default_rng(0)
    every = {sampler.sample(rng) for _ in range(3000)}
    assert len(every) == 96
    with pytest.raises(SamplingError) as info:
        sampler.sample(rng, exclude=every)
    assert str(info.value) == (
        "no valid 8x3 three-room layout in 50 attempts (last problem: layout already taken)"
    )


def test_an_unsolvable_draw_is_rejected_and_counted(monkeypatch) -> None:
    from scenes import grid_sampler
    from scenes.errors import UnsolvableLayoutError

    calls = []

    def never(layout):
        calls.append(layout)
        raise UnsolvableLayoutError("layout unsolvable: goal not reachable (test)")

    monkeypatch.setattr(grid_sampler, "check_solvable", never)
    with pytest.raises(SamplingError, match=r"in 7 attempts \(last problem: layout unsolvable"):
        ThreeRoomSampler(max_attempts=7).sample(np.random.default_rng(0))
    assert len(calls) == 7


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"width": 6}, "width >= 7"),
        ({"height": 2}, "height >= 3"),
        ({"width": 7, "height": 3}, "no room for three rooms"),
        ({"palette": ("red",)}, "at least two distinct colours"),
        ({"palette": ("red", "pink")}, "unknown palette colour 'pink'"),
        ({"max_attempts": 0}, "max_attempts must be >= 1"),
    ],
)
def test_bad_sampler_settings(kwargs, message) -> None:
    with pytest.raises(ValueError, match=message):
        ThreeRoomSampler(**kwargs)


def test_the_generator_must_be_passed_in() -> None:
    with pytest.raises(TypeError, match="numpy.random.Generator"):
        ThreeRoomSampler().sample(0)  # type: ignore[arg-type]


def test_suite_has_50_train_and_20_test_distinct_layouts() -> None:
    suite = sample_suite(0)
    assert len(suite.train) == N_TRAIN == 50 and len(suite.test) == N_TEST == 20
    assert len(set(suite.train) | set(suite.test)) == 70
    assert suite.split("train") is suite.train and suite.split("test") is suite.test
    with pytest.raises(ValueError, match="unknown split 'val'"):
        suite.split("val")
    for layout in suite.train + suite.test:
        structure(layout)


def test_suite_is_deterministic_per_seed() -> None:
    fresh = sample_suite(3, sampler=ThreeRoomSampler(max_attempts=99))  # uncached path
    assert fresh.train == sample_suite(3).train and fresh.test == sample_suite(3).test
    assert sample_suite(4).train != sample_suite(3).train
    # The training stream is independent of the number of test domains.
    assert sample_suite(3, n_test=5).train == sample_suite(3).train


def test_suite_layout_lookup() -> None:
    assert suite_layout(0, "test", 19) == sample_suite(0).test[19]
    with pytest.raises(ValueError, match="domain index 50 out of range for split 'train'"):
        suite_layout(0, "train", 50)
    with pytest.raises(ValueError, match="suite seed must be a non-negative integer"):
        sample_suite(-1)


@pytest.mark.parametrize("settings", [{"width": 9.0}, {"max_attempts": 2.5}, {"height": True}])
def test_sampler_settings_must_be_integers(settings):
    with pytest.raises(ValueError, match="must be an integer"):
        ThreeRoomSampler(**settings)


def test_numpy_integer_settings_are_accepted():
    layout = ThreeRoomSampler(width=np.int64(10)).sample(np.random.default_rng(0))
    assert type(layout.width) is int and layout.width == 10
