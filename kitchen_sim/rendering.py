"""Offscreen frames of a :class:`kitchen_sim.world.KitchenWorld`, and the choice of renderer.

Two renderers draw the same bodies: PyBullet's CPU TinyRenderer (headless, no GPU, deterministic: the
default) and hardware OpenGL through PyBullet's EGL plugin. The EGL plugin converts visual shapes on
its own and reads meshes only from files: every mesh built from vertex arrays — the small objects, the
burners, the agent marker — comes out empty, with one ``b3Warning ... issue extracting mesh`` line on
the C-level stdout per mesh, and frames then lack the pan, the burners and every small object.

So a world asked for ``"egl"`` or ``"auto"`` builds its scene with the plugin loaded while capturing
the process's stdout (file descriptor 1, for the length of the build), and counts those lines
(:func:`missing_meshes`). ``"auto"`` keeps EGL only when every mesh loaded; otherwise it rebuilds in a
fresh TinyRenderer client and warns once. ``"egl"`` keeps EGL and warns how many meshes are missing.
"""

from __future__ import annotations

import math
import pkgutil

import numpy as np

from kitchen_sim.bullet import p
from kitchen_sim.geometry import FIELD_OF_VIEW, ROOM_SIZE, cell_centre, yaw, yaw_quaternion

__all__ = ["MESH_WARNING", "RENDERERS", "agent_view", "load_egl", "missing_meshes", "topdown_view"]

RENDERERS = ("tiny", "egl", "auto")
#: What PyBullet's EGL plugin prints for each mesh it cannot draw.
MESH_WARNING = "issue extracting mesh"
NEAR, FAR = 0.05, 12.0
_TOP_EYE_HEIGHT = 40.0


def missing_meshes(output: str) -> int:
    """Meshes the EGL plugin said it could not draw, counted in captured output."""
    return output.count(MESH_WARNING)


def load_egl(client: int) -> int:
    """Load PyBullet's EGL renderer plugin into ``client``; its id, or -1 if it is not available."""
    loader = pkgutil.get_loader("eglRenderer")
    if loader is None:
        return -1
    return p.loadPlugin(loader.get_filename(), "_eglRendererPlugin", physicsClientId=client)


def _image(world, size: int, view: list[float], projection: list[float]) -> np.ndarray:
    renderer = p.ER_BULLET_HARDWARE_OPENGL if world.renderer == "egl" else p.ER_TINY_RENDERER
    _, _, rgba, _, _ = p.getCameraImage(
        size,
        size,
        view,
        projection,
        renderer=renderer,
        shadow=0,
        lightDirection=[1.0, -1.4, 2.5],
        lightColor=[1.0, 1.0, 1.0],
        lightAmbientCoeff=0.62,
        lightDiffuseCoeff=0.42,
        lightSpecularCoeff=0.02,
        flags=p.ER_NO_SEGMENTATION_MASK,
        physicsClientId=world.client,
    )
    return np.ascontiguousarray(np.reshape(rgba, (size, size, 4))[:, :, :3], dtype=np.uint8)


def agent_view(world, size: int) -> np.ndarray:
    """(size, size, 3) uint8 RGB frame from the agent's camera."""
    cam = world.camera_position()
    forward, _ = world.camera_axes()
    view = p.computeViewMatrix(
        cam.tolist(), (cam + forward).tolist(), [0, 0, 1], physicsClientId=world.client
    )
    projection = p.computeProjectionMatrixFOV(FIELD_OF_VIEW, 1.0, NEAR, FAR, physicsClientId=world.client)
    return _image(world, size, view, projection)


def topdown_view(world, size: int) -> np.ndarray:
    """(size, size, 3) uint8 RGB view from straight above (north up), the agent shown as a red ring."""
    cid = world.client
    scene = world.scene
    x, y, rotation = world.agent
    cx, cy = cell_centre(x, y)
    forward, _ = world.camera_axes()
    p.resetBasePositionAndOrientation(scene.agent_marker, (cx, cy, 0.01), (0, 0, 0, 1), physicsClientId=cid)
    p.resetBasePositionAndOrientation(
        scene.agent_pointer,
        (cx + forward[0] * 0.13, cy + forward[1] * 0.13, 0.01),
        yaw_quaternion(yaw(rotation)),
        physicsClientId=cid,
    )
    ceiling_pose = p.getBasePositionAndOrientation(scene.ceiling, physicsClientId=cid)
    p.resetBasePositionAndOrientation(scene.ceiling, (0, 0, -50), (0, 0, 0, 1), physicsClientId=cid)
    centre = ROOM_SIZE / 2
    eye = [centre, centre, _TOP_EYE_HEIGHT]
    view = p.computeViewMatrix(eye, [centre, centre, 0.0], [0, 1, 0], physicsClientId=cid)
    fov = math.degrees(2 * math.atan((centre + 0.15) / _TOP_EYE_HEIGHT))
    projection = p.computeProjectionMatrixFOV(
        fov, 1.0, _TOP_EYE_HEIGHT - 3.0, _TOP_EYE_HEIGHT + 1.0, physicsClientId=cid
    )
    try:
        return _image(world, size, view, projection)
    finally:
        p.resetBasePositionAndOrientation(scene.ceiling, *ceiling_pose, physicsClientId=cid)
        p.resetBasePositionAndOrientation(scene.agent_marker, (0, 0, -20), (0, 0, 0, 1), physicsClientId=cid)
        p.resetBasePositionAndOrientation(scene.agent_pointer, (0, 0, -20), (0, 0, 0, 1), physicsClientId=cid)
