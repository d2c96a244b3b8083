"""Renderer choice: ``auto`` keeps EGL only if it draws every mesh, and the two renderers' frames agree."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from kitchen_sim.rendering import MESH_WARNING, missing_meshes
from kitchen_sim.world import KitchenWorld
from scenes.kitchen_dataset import load_kitchen_layout


def _egl_world(layout) -> KitchenWorld:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            world = KitchenWorld(layout, renderer="egl")
        except RuntimeError as error:
            pytest.skip(f"no EGL here: {error}")
    if world.missing_meshes:
        assert [str(w.message) for w in caught if "EGL renderer cannot draw" in str(w.message)]
    return world


def test_missing_meshes_counts_the_plugin_warnings():
    line = f"b3Warning[eglRendererVisualShapeConverter.cpp,855]:\n{MESH_WARNING} from COLLADA/STL file \n"
    assert missing_meshes("EGL device choice: 0\n" + 3 * line) == 3 and missing_meshes("") == 0


def test_auto_is_egl_only_when_egl_draws_like_tiny():
    """One frame of one layout from both renderers: where EGL loses meshes, auto falls back with one
    warning and draws exactly TinyRenderer's frame; where EGL draws every mesh, its frame is close to it."""
    layout = load_kitchen_layout("test/0")
    with KitchenWorld(layout) as tiny:
        reference = tiny.render_agent_view(64)
    egl = _egl_world(layout)
    try:
        egl_frame = egl.render_agent_view(64)
        missing = egl.missing_meshes
    finally:
        egl.close()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        auto = KitchenWorld(layout, renderer="auto")
    try:
        fallbacks = [w for w in caught if "renderer='auto'" in str(w.message)]
        frame = auto.render_agent_view(64)
        if missing:
            assert auto.renderer == "tiny" and len(fallbacks) == 1
            assert np.array_equal(frame, reference)
            assert np.abs(egl_frame.astype(int) - reference).mean() > 1.0  # the frame EGL drew is wrong
        else:
            assert auto.renderer == "egl" and not fallbacks
            assert np.abs(frame.astype(int) - reference).mean() < 12.0
    finally:
        auto.close()
