"""The physics world: building, named queries (visibility, distance, resting), lifecycle."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from kitchen_sim.geometry import CAMERA_HEIGHT, HAND_FORWARD, HAND_HEIGHT
from kitchen_sim.world import KitchenWorld
from scenes.kitchen_dataset import load_kitchen_split
from tests.kitchen_sim.conftest import north_counter_kitchen


def test_all_thirty_layouts_build_with_every_object_resting_on_its_counter():
    for layout in load_kitchen_split("train") + load_kitchen_split("test"):
        with KitchenWorld(layout) as world:
            assert len(world.pickupables) == len(layout.objects) and "Pan" in world.pickupables
            assert any(name.startswith("StoveBurner_") for name in world.receptacles)
            for name in world.pickupables:
                rec, _ = world.placement(name)
                assert world.resting_on(name) == world.receptacles[rec]  # by PyBullet contact points
                position, orientation = p.getBasePositionAndOrientation(
                    world.objects[world.index(name)].body, physicsClientId=world.client
                )
                up = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)[2, 2]
                assert 0.9 < position[2] < 1.0 and up > np.cos(np.radians(8))  # upright (a spoon tilts a bit)


def test_an_object_behind_an_appliance_is_not_visible():
    # Agent 1.25 m south of an Apple, facing it; a Microwave stands between them in one layout only.
    with KitchenWorld(north_counter_kitchen(microwave=False)) as open_world:
        assert open_world.is_visible("Apple") and open_world.distance("Apple") < 1.5
    with KitchenWorld(north_counter_kitchen(microwave=True)) as blocked:
        assert blocked.agent == (7, 10, 0)
        assert blocked.is_visible("Microwave")
        assert not blocked.is_visible("Apple")


def test_visibility_distance_and_frustum():
    with KitchenWorld(north_counter_kitchen(microwave=False)) as world:
        world.place_agent(7, 8, 0)  # 1.75 m south: in view, unobstructed, but too far
        assert not world.is_visible("Apple")
        world.place_agent(7, 10, 2)  # near enough, but behind the camera
        assert not world.is_visible("Apple")
    with KitchenWorld(north_counter_kitchen(microwave=False), visibility_distance=3.0) as far_sighted:
        far_sighted.place_agent(7, 8, 0)
        assert far_sighted.is_visible("Apple")


def test_distance_is_camera_to_centre():
    with KitchenWorld(north_counter_kitchen(microwave=False)) as world:
        centre = world.centres()[world.index("Apple")]
        camera = np.array([7.5 * 0.25, 10.5 * 0.25, CAMERA_HEIGHT])
        assert world.distance("Apple") == pytest.approx(float(np.linalg.norm(centre - camera)))


def test_held_object_follows_the_agent_and_rests_on_nothing(stored_world):
    world = stored_world
    x, y, rotation = world.agent
    name = world.pickupables[0]
    before = world.placement(name)
    world.hold(name)
    try:
        assert world.held_object() == name and world.resting_on(name) is None and world.is_visible(name)
        centre = world.centres()[world.index(name)]
        camera = world.camera_position()
        forward, _ = world.camera_axes()
        assert np.allclose(centre, [*(camera[:2] + forward[:2] * HAND_FORWARD), HAND_HEIGHT])
        with pytest.raises(ValueError, match="already holding"):
            world.hold(world.pickupables[1])
    finally:
        world.place_object(name, *before)
    assert world.held_object() is None and world.resting_on(name) == world.receptacles[before[0]]
    assert world.agent == (x, y, rotation)


def test_settling_is_cached_and_independent_of_history(stored_world):
    layout = stored_world.layout
    name = "Pan"
    target = (stored_world.receptacles.index("StoveBurner_1"), 0)
    with KitchenWorld(layout) as fresh:
        expected = fresh.settled_pose(name, *target)
    # Move things around in the shared world first, then ask for the same put-down.
    for other in stored_world.pickupables[:2]:
        here = stored_world.placement(other)
        stored_world.hold(other)
        stored_world.place_object(other, *here)
    assert stored_world.settled_pose(name, *target) == expected  # bit for bit
    assert stored_world.placement(name) != target  # asking does not move the pan


def test_configuration_errors(stored_world):
    with pytest.raises(ValueError, match="is not free floor"):
        stored_world.place_agent(0, 15, 0)
    with pytest.raises(KeyError, match="no object 'Toaster_9'"):
        stored_world.index("Toaster_9")
    with pytest.raises(ValueError, match="renderer must be one of"):
        KitchenWorld(stored_world.layout, renderer="vulkan")
    with pytest.raises(ValueError, match="visibility_distance must be positive"):
        KitchenWorld(stored_world.layout, visibility_distance=0)


def test_a_thousand_create_close_cycles_leak_no_connection(stored_world):
    layout = stored_world.layout
    ids = set()
    for _ in range(1000):
        world = KitchenWorld(layout)
        ids.add(world.client)
        world.close()
        assert world.closed and not p.isConnected(physicsClientId=world.client)
        world.close()  # idempotent
    # Closed ids are reused: a leak would use a new id per cycle (and run out of PyBullet's slots).
    assert len(ids) <= 2


def test_garbage_collection_disconnects(stored_world):
    world = KitchenWorld(stored_world.layout)
    client = world.client
    del world
    import gc

    gc.collect()
    assert not p.isConnected(physicsClientId=client)


def test_frames(stored_world):
    agent = stored_world.render_agent_view(64)
    top = stored_world.render_topdown(96)
    assert agent.shape == (64, 64, 3) and top.shape == (96, 96, 3) and agent.dtype == np.uint8
    assert len(np.unique(agent.reshape(-1, 3), axis=0)) > 5  # not a blank image
    # The top-down frame shows the red agent marker; the agent view never does.
    red = (top[:, :, 0] > 200) & (top[:, :, 1] < 60) & (top[:, :, 2] < 60)
    assert red.sum() > 5
    assert np.array_equal(stored_world.render_agent_view(64), agent)  # deterministic
