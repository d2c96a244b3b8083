"""Observation functions: global state, egocentric k x k view, redundant wall distances, noise."""

from __future__ import annotations

import numpy as np
import pytest

from minigrid_like.core import KeyDoorWorld
from minigrid_like.observations import (
    AGENT,
    EMPTY,
    GOAL,
    KEY,
    LOCKED_DOOR,
    MAX_CELL_CODE,
    OPEN_DOOR,
    WALL,
    NoiseVariables,
    cell_code_name,
    global_state,
    local_view,
    view_offsets,
    wall_distances,
)
from scenes.grid_layout import COLOURS, GridLayout
from scenes.grid_sampler import sample_suite

CORRIDOR = """
###########
#>a.A.b.B.G
###########
"""
RED, BLUE = COLOURS.index("red"), COLOURS.index("blue")


@pytest.fixture(scope="module")
def corridor() -> KeyDoorWorld:
    return KeyDoorWorld(GridLayout.from_ascii(CORRIDOR, colours=("red", "blue")))


def view_at(world: KeyDoorWorld, k: int, state) -> np.ndarray:
    return local_view(world, k).table[world.index(state)].reshape(k, k)


def test_global_state_part(corridor) -> None:
    part = global_state(corridor)
    assert part.names == corridor.variable_names
    assert part.groups == corridor.variable_groups
    assert (part.table == corridor.state_array).all()
    assert list(part.high) == [10, 2, 3, 1, 1, 1, 1] and (part.low == 0).all()
    assert ((part.table >= part.low) & (part.table <= part.high)).all()


def test_3x3_view_facing_east_with_the_key_ahead(corridor) -> None:
    view = view_at(corridor, 3, (1, 1, 0, 0, 0, 0, 0))
    assert view.tolist() == [[WALL, EMPTY, WALL], [WALL, KEY + RED, WALL], [WALL, AGENT, WALL]]
    # Once picked up, the key is gone from the view.
    assert view_at(corridor, 3, (1, 1, 0, 1, 0, 0, 0))[1, 1] == EMPTY


def test_view_shows_door_state_and_colour(corridor) -> None:
    assert view_at(corridor, 3, (3, 1, 0, 1, 0, 0, 0))[1, 1] == LOCKED_DOOR + RED
    assert view_at(corridor, 3, (3, 1, 0, 1, 1, 0, 0))[1, 1] == OPEN_DOOR + RED
    assert view_at(corridor, 3, (7, 1, 0, 1, 1, 1, 0))[1, 1] == LOCKED_DOOR + BLUE
    assert view_at(corridor, 3, (9, 1, 0, 1, 1, 1, 1))[1, 1] == GOAL
    # Standing in an open door, the agent's own cell still reads AGENT.
    assert view_at(corridor, 3, (4, 1, 0, 1, 1, 0, 0))[2, 1] == AGENT


def test_5x5_view_and_cells_outside_the_grid(corridor) -> None:
    view = view_at(corridor, 5, (1, 1, 0, 0, 0, 0, 0))
    assert view.tolist() == [
        [WALL, WALL, EMPTY, WALL, WALL],
        [WALL, WALL, LOCKED_DOOR + RED, WALL, WALL],
        [WALL, WALL, EMPTY, WALL, WALL],
        [WALL, WALL, KEY + RED, WALL, WALL],
        [WALL, WALL, AGENT, WALL, WALL],
    ]
    # Facing north the whole view but the agent row is outside the grid or wall; east is to the right.
    north = view_at(corridor, 5, (1, 1, 3, 0, 0, 0, 0))
    assert (north[:4] == WALL).all()
    assert north[4].tolist() == [WALL, WALL, AGENT, KEY + RED, EMPTY]
    # Facing west the key is behind the agent, out of view.
    west = view_at(corridor, 3, (1, 1, 2, 0, 0, 0, 0))
    assert west.tolist() == [[WALL] * 3, [WALL] * 3, [WALL, AGENT, WALL]]


def naive_view(layout: GridLayout, state, k: int) -> np.ndarray:
    """An independent implementation: rotate the whole (padded) grid so the agent faces up."""
    pad = k
    grid = np.full((layout.height + 2 * pad, layout.width + 2 * pad), WALL)
    grid[pad:-pad, pad:-pad] = EMPTY
    for x, y in layout.walls:
        grid[y + pad, x + pad] = WALL
    grid[layout.goal[1] + pad, layout.goal[0] + pad] = GOAL
    x, y, d, *flags = state
    for i, pair in enumerate(layout.pairs):
        c = COLOURS.index(pair.colour)
        if not flags[2 * i]:
            grid[pair.key[1] + pad, pair.key[0] + pad] = KEY + c
        grid[pair.door[1] + pad, pair.door[0] + pad] = (OPEN_DOOR if flags[2 * i + 1] else LOCKED_DOOR) + c
    grid[y + pad, x + pad] = -1  # marker
    # Directions 0 E, 1 S, 2 W, 3 N: counter-clockwise quarter turns that bring the facing to the top.
    rotated = np.rot90(grid, k={3: 0, 0: 1, 1: 2, 2: 3}[d])
    (ay,), (ax,) = np.nonzero(rotated == -1)
    window = rotated[ay - k + 1 : ay + 1, ax - k // 2 : ax + k // 2 + 1].copy()
    window[window == -1] = AGENT
    return window


@pytest.mark.parametrize("k", [3, 5, 7])
def test_view_matches_an_independent_rotation_on_sampled_domains(k) -> None:
    for layout in sample_suite(0).train[:4]:
        world = KeyDoorWorld(layout)
        part = local_view(world, k)
        assert part.names == tuple(f"v{i}" for i in range(1, k * k + 1))
        assert set(part.groups.values()) == {"vision"} and list(part.groups) == list(part.names)
        assert part.table.shape == (world.n_states, k * k)
        assert part.table.min() >= 0 and part.table.max() <= MAX_CELL_CODE
        assert (part.table[:, (k - 1) * k + k // 2] == AGENT).all()
        for s in range(0, world.n_states, 7):
            expected = naive_view(layout, world.states[s], k)
            assert (part.table[s].reshape(k, k) == expected).all(), (world.states[s], k)


def test_view_offsets_rotate_with_the_direction() -> None:
    offsets = view_offsets(5)
    assert offsets.shape == (4, 25, 2)
    assert tuple(offsets[3, 2]) == (0, -4)  # facing north, v3 is 4 cells straight ahead
    assert tuple(offsets[0, 2]) == (4, 0)
    assert tuple(offsets[3, 22]) == (0, 0)  # v23 is the agent
    # Turning right maps (dx, dy) to (-dy, dx) for every cell (y grows south).
    for d in range(4):
        turned = np.stack([-offsets[d, :, 1], offsets[d, :, 0]], axis=1)
        assert (turned == offsets[(d + 1) % 4]).all()
    with pytest.raises(ValueError, match="view size must be one of"):
        view_offsets(4)


def test_wall_distances_are_manhattan_distances_to_wall_cells(corridor) -> None:
    part = wall_distances(corridor, 4, np.random.default_rng(3))
    cells = part.info["wall_cells"]
    assert len(set(cells)) == 4 and set(cells) <= corridor.layout.walls
    assert part.names == ("wallDist1", "wallDist2", "wallDist3", "wallDist4")
    assert set(part.groups.values()) == {"redundant"}
    for s, (x, y, *_rest) in enumerate(corridor.states):
        assert part.table[s].tolist() == [abs(x - wx) + abs(y - wy) for wx, wy in cells]
    assert (part.table <= part.high).all() and (part.table >= part.low).all()
    # The choice is a function of the generator only.
    again = wall_distances(corridor, 4, np.random.default_rng(3))
    assert again.info["wall_cells"] == cells
    assert wall_distances(corridor, 4, np.random.default_rng(4)).info["wall_cells"] != cells
    explicit = wall_distances(corridor, 0, cells=((0, 0), (10, 2)))
    assert explicit.table[0].tolist() == [2, 10]


def test_wall_distances_bad_input(corridor) -> None:
    with pytest.raises(
        ValueError, match="24 redundant variables asked for but the layout has only 23 wall cells"
    ):
        wall_distances(corridor, 24, np.random.default_rng(0))
    with pytest.raises(ValueError, match="needs a numpy Generator"):
        wall_distances(corridor, 2)
    with pytest.raises(ValueError, match=r"redundant cell \(1, 1\) is not a wall cell"):
        wall_distances(corridor, 0, cells=((1, 1),))
    with pytest.raises(ValueError, match="non-negative integer"):
        wall_distances(corridor, -1, np.random.default_rng(0))


def test_noise_variables_are_normal_10_10_with_2_decimals() -> None:
    noise = NoiseVariables(3)
    assert noise.names == ("noise1", "noise2", "noise3")
    assert noise.groups == {"noise1": "noise", "noise2": "noise", "noise3": "noise"}
    rng = np.random.default_rng(11)
    draws = np.stack([noise.sample(rng) for _ in range(20_000)])
    assert draws.dtype == np.float64 and draws.shape == (20_000, 3)
    assert np.allclose(draws * 100, np.round(draws * 100))
    assert abs(draws.mean() - 10) < 0.2 and abs(draws.std() - 10) < 0.2
    assert (draws >= noise.low).all() and (draws <= noise.high).all()
    # Fresh values every draw, independent columns.
    assert (draws[1:] != draws[:-1]).mean() > 0.99
    assert abs(np.corrcoef(draws[:, 0], draws[:, 1])[0, 1]) < 0.05
    with pytest.raises(ValueError, match="non-negative integer"):
        NoiseVariables(-2)


def test_cell_code_names() -> None:
    assert cell_code_name(EMPTY) == "empty" and cell_code_name(WALL) == "wall"
    assert cell_code_name(KEY + BLUE) == "blue key"
    assert cell_code_name(LOCKED_DOOR + COLOURS.index("yellow")) == "locked yellow door"
    assert cell_code_name(OPEN_DOOR + RED) == "open red door"
    assert cell_code_name(MAX_CELL_CODE) == "open grey door"
    with pytest.raises(ValueError):
        cell_code_name(7)


def test_egocentric_objects_locate_each_key_and_door_in_the_view():
    from minigrid_like.observations import CARRIED, OUT_OF_VIEW, egocentric_objects

    world = KeyDoorWorld(sample_suite(0).train[0])
    for k in (3, 5):
        view = local_view(world, k).table
        part = egocentric_objects(world, k)
        assert part.names[0].endswith("KeyCell") and part.names[1].endswith("DoorCell")
        for p, pair in enumerate(world.layout.pairs):
            c = COLOURS.index(pair.colour)
            key, door = part.table[:, 2 * p], part.table[:, 2 * p + 1]
            carried = world.state_array[:, 3 + 2 * p] == 1
            assert (key[carried] == CARRIED).all()
            seen = ~carried & (key != OUT_OF_VIEW)
            # the key's view cell shows that key; a key out of view shows nowhere in the window
            assert (view[seen, key[seen] - 1] == KEY + c).all()
            assert not (view[~carried & (key == OUT_OF_VIEW)] == KEY + c).any()
            door_codes = view[door > 0, door[door > 0] - 1]
            assert np.isin(door_codes, [LOCKED_DOOR + c, OPEN_DOOR + c, AGENT]).all()
            assert part.info["objects"][part.names[2 * p]] == f"has{pair.colour.capitalize()}Key"
            assert part.groups[part.names[2 * p + 1]] == pair.colour
