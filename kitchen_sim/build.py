"""Build a :class:`scenes.kitchen_layout.KitchenLayout` as PyBullet bodies in one physics client.

What gets built (heights in :mod:`kitchen_sim.geometry`; furniture in :mod:`kitchen_sim.furniture`):

- the room: floor, four walls with a tiled backsplash band, a ceiling (hidden for the top-down view);
- every counter as a 0.9 m cabinet with a stone top (``CounterTop_k``); islands in another colour;
- the Stove: a steel range with a black cooktop, one ``StoveBurner_k`` disc (with a red coil) per cell,
  knobs and an oven window on its front; the Sink: a cabinet with a steel basin and a faucet; the
  Fridge: a 1.8 m box with a handle and a freezer line; Microwave and Toaster boxes on counters;
- every small object from :func:`kitchen_sim.meshes.object_mesh` with its collision shape and mass.

Only bodies that matter to queries have collision shapes (furniture, appliances, burners, small
objects); decoration (cabinet fronts, coils, knobs, handles) is visual only, so it never blocks a
visibility ray or a put-down. Each metadata object is described by a
:class:`kitchen_sim.bodies.SceneObject`: its body, its visibility sample points, and, for receptacles,
its slots. ``receptacles`` names the appliances that are receptacles besides CounterTop and StoveBurner
(a task's choice; see :mod:`kitchen_sim.furniture`).
"""

from __future__ import annotations

from collections.abc import Collection

from kitchen_sim.appearance import colour
from kitchen_sim.bodies import Builder, Scene, SceneObject, Visuals, object_id, sample_points
from kitchen_sim.bullet import p
from kitchen_sim.furniture import (
    build_counter_appliances,
    build_counters,
    build_floor_units,
    build_room,
)
from kitchen_sim.geometry import COUNTER_HEIGHT, cell_centre
from kitchen_sim.meshes import object_mesh
from kitchen_sim.state import APPLIANCE_RECEPTACLES
from scenes.kitchen_layout import KitchenLayout, instance_names

__all__ = ["build_scene", "sort_key"]


def build_scene(client: int, layout: KitchenLayout, receptacles: Collection[str] = ()) -> Scene:
    """Create every body of ``layout`` in ``client`` and describe its metadata objects.

    ``receptacles``: appliances of :data:`APPLIANCE_RECEPTACLES` to build as receptacles.
    """
    unknown = set(receptacles) - set(APPLIANCE_RECEPTACLES)
    if unknown:
        raise ValueError(
            f"unknown receptacles {sorted(unknown)} (choose from {', '.join(APPLIANCE_RECEPTACLES)})"
        )
    b = Builder(client)
    names = instance_names(layout)
    zero = (0.0, 0.0, 0.0)
    ceiling = build_room(b)
    objects: list[SceneObject] = build_counters(b, layout, names)
    objects += build_floor_units(b, layout, names, receptacles)
    objects += build_counter_appliances(b, layout, names, receptacles)

    # Small objects: one batched call per type; they start parked below the floor (the world settles them).
    counter_names = names["CounterTop"]
    receptacle_order = sorted([o for o in objects if o.receptacle], key=lambda o: sort_key(o.name))
    receptacle_index = {o.name: k for k, o in enumerate(receptacle_order)}
    by_type: dict[str, list[int]] = {}
    for i, obj in enumerate(layout.objects):
        by_type.setdefault(obj.type, []).append(i)
    bodies: dict[int, int] = {}
    for kind, members in by_type.items():
        mesh = object_mesh(kind)
        parked = [(0.0, 0.0, -5.0 - i) for i in members]
        created = b.mesh_body(
            ("object", kind),
            colour(kind),
            None,
            b.object_collision(kind, mesh),
            mesh.mass,
            batch=parked,
        )
        for i, body in zip(members, created, strict=True):
            bodies[i] = body
            p.changeDynamics(
                body,
                -1,
                lateralFriction=0.9,
                rollingFriction=0.002,
                spinningFriction=0.002,
                restitution=0.0,
                linearDamping=0.4,
                angularDamping=0.4,
                physicsClientId=client,
            )
    for i, obj in enumerate(layout.objects):
        mesh = object_mesh(obj.type)
        counter = layout.counter_of(obj.cell)
        x, y = cell_centre(*obj.cell)
        objects.append(
            SceneObject(
                names["objects"][i],
                obj.type,
                bodies[i],
                True,
                False,
                object_id(obj.type, (x, y, COUNTER_HEIGHT + mesh.bottom)),
                sample_points(mesh.half_extents * 0.9, spacing=0.2),
                None,
                (),
                mesh,
                (receptacle_index[counter_names[counter]], layout.counter_slots(counter).index(obj.cell)),
            )
        )

    # The agent marker: a red ring with a pointer, seen from above (the agent view never sees it).
    marker = b.mesh_body(("ring", 0.1, 0.018), colour("Agent"), (0.0, 0.0, -20.0))[0]
    pointer = b.body((0.0, 0.0, -20.0), Visuals().box((0.05, 0.018, 0.008), zero, "Agent"))[0]
    ordered = tuple(sorted(objects, key=lambda o: sort_key(o.name)))
    return Scene(ordered, ceiling, marker, pointer)


def sort_key(name: str) -> tuple[str, int]:
    """Order names by type, then by instance number (CounterTop_2 before CounterTop_10)."""
    kind, _, number = name.partition("_")
    return (kind, int(number) if number.isdigit() else 0)
