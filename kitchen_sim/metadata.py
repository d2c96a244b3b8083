"""AI2-THOR-like metadata dicts of a kitchen state, in this package's frame or in AI2-THOR's own.

The native frame is the layout's: metres, ``x`` east, ``y`` north, ``z`` up, the agent's ``rotation``
an integer heading in degrees. ``thor=True`` gives AI2-THOR's conventions instead, so code written
against AI2-THOR's ``event.metadata`` reads it unchanged:

==========================  ===========================================  =====================================
key                         native                                       ``thor=True``
==========================  ===========================================  =====================================
object ``position``         ``{x, y, z}``, z up                          ``{x, y, z}``, **y up** (``y`` = our z,
                                                                         ``z`` = our y)
object ``rotation``         absent                                       ``{x: 0, y: heading, z: 0}`` degrees
                                                                         clockwise from north (+z)
``objectId``                ``Type|+x|+y|+z`` (z up)                     ``Type|+x|+y|+z`` (y up)
agent ``position``          camera point (z = 1.5 m)                     floor point under the agent (y = 0)
agent ``rotation``          ``90 * rotation index``                      ``{x: 0, y: 90 * index, z: 0}``
``cameraHorizon``           ``0.0``                                      ``0.0``
``cameraPosition``          absent                                       camera point, y up
==========================  ===========================================  =====================================

Both modes give every object ``objectId``, ``name``, ``objectType``, ``visible``, ``distance`` (camera to
centre, rounded to 0.25 m), ``position``, ``pickupable``, ``isPickedUp``, ``receptacle``,
``parentReceptacles``, ``receptacleObjectIds``, ``openable`` and ``isOpen``, and ``inventoryObjects``.
Objects rest upright, so the THOR rotation carries the heading only.
"""

from __future__ import annotations

import math
from typing import Any

from kitchen_sim.geometry import CAMERA_HEIGHT, cell_centre
from kitchen_sim.state import EMPTY_HAND, KitchenState

__all__ = ["heading_degrees", "metadata", "thor_object_id"]


def heading_degrees(quaternion: tuple[float, float, float, float]) -> float:
    """AI2-THOR's ``rotation.y`` of a body: its yaw as degrees clockwise from north, in [0, 360)."""
    x, y, z, w = quaternion
    ccw_from_east = math.degrees(math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
    return round((90.0 - ccw_from_east) % 360.0, 2) % 360.0


def thor_object_id(object_id: str) -> str:
    """An ``objectId`` of this package (``Type|+x|+y|+z``, z up) written AI2-THOR's way (y up)."""
    kind, x, y, z = object_id.split("|")
    return f"{kind}|{x}|{z}|{y}"


def _position(point: tuple[float, float, float], thor: bool) -> dict[str, float]:
    x, y, z = point
    return {"x": x, "y": z, "z": y} if thor else {"x": x, "y": y, "z": z}


def metadata(dynamics: Any, state: KitchenState, obs: Any, thor: bool = False) -> dict:
    """The metadata dict of ``state`` (module docstring).

    ``dynamics`` is the :class:`kitchen_sim.dynamics.KitchenDynamics` that calls this (it imports this
    module, so it is not imported here) and ``obs`` its ``observe(state)``.
    """
    objects_info = dynamics.world.objects
    ids = dynamics.thor_ids if thor else dynamics.object_ids
    pick_object, rec_object, object_rec = dynamics.pick_object, dynamics.rec_object, dynamics.object_rec
    on_receptacle: dict[int, list[str]] = {}
    parents: list[list[str] | None] = [None] * len(objects_info)
    for k, (rec, _) in enumerate(state.placements):
        if k != state.held:
            on_receptacle.setdefault(rec, []).append(ids[pick_object[k]])
            parents[pick_object[k]] = [ids[rec_object[rec]]]
    open_of = {dynamics.world.index(name): bool(state.opened[k]) for k, name in enumerate(dynamics.openables)}
    objects = []
    held_object = pick_object[state.held] if state.held != EMPTY_HAND else -1
    for i, obj in enumerate(objects_info):
        entry: dict[str, Any] = {
            "objectId": ids[i],
            "name": obj.name,
            "objectType": obj.type,
            "visible": obs.visible_list[i],
            "distance": obs.rounded_list[i],
            "position": _position(obs.positions[i], thor),
            "pickupable": obj.pickupable,
            "isPickedUp": i == held_object,
            "receptacle": obj.receptacle,
            "parentReceptacles": parents[i],
            "receptacleObjectIds": on_receptacle.get(object_rec[i], []) if obj.receptacle else None,
            "openable": obj.openable,
            "isOpen": open_of.get(i, False),
        }
        if thor:
            quaternion = obs.orientations[i]
            heading = 0.0 if quaternion is None else heading_degrees(quaternion)
            entry["rotation"] = {"x": 0.0, "y": heading, "z": 0.0}
        objects.append(entry)
    cx, cy = cell_centre(state.x, state.y)
    held = None if held_object < 0 else objects_info[held_object]
    inventory = [] if held is None else [{"objectId": ids[held_object], "objectType": held.type}]
    if thor:
        agent = {
            "position": {"x": cx, "y": 0.0, "z": cy},
            "rotation": {"x": 0.0, "y": float(90 * state.rotation), "z": 0.0},
            "cameraHorizon": 0.0,
            "isStanding": True,
        }
        return {
            "agent": agent,
            "cameraPosition": {"x": cx, "y": CAMERA_HEIGHT, "z": cy},
            "objects": objects,
            "inventoryObjects": inventory,
        }
    agent = {
        "position": {"x": cx, "y": cy, "z": CAMERA_HEIGHT},
        "gridPosition": {"x": state.x, "y": state.y},
        "rotation": 90 * state.rotation,
        "cameraHorizon": 0.0,
    }
    return {"agent": agent, "objects": objects, "inventoryObjects": inventory}
