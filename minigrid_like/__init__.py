"""The Minigrid-style grid suite of the dissertation (§3.1.1, §4.1): three rooms, two key-door pairs.

Importing this package registers the gymnasium ids below (variants are registration kwargs; any
kwarg of :class:`minigrid_like.key_door_env.KeyDoorEnv` can be overridden in ``gymnasium.make``). Each
registers ``max_episode_steps`` equal to its cap, so ``gymnasium.make`` adds the usual ``TimeLimit``;
raising the cap past it takes both: ``gymnasium.make(id, max_steps=2000, max_episode_steps=2000)``.

=====================================  ==========================================================
id                                     kwargs
=====================================  ==========================================================
``FactoredSkills/KeyDoor-v0``          global named state only; cap 500
``FactoredSkills/KeyDoorLocal3x3-v0``  + 3x3 egocentric view (``view_size=3``)
``FactoredSkills/KeyDoorLocal5x5-v0``  + 5x5 view
``FactoredSkills/KeyDoorLocal7x7-v0``  + 7x7 view
``FactoredSkills/KeyDoorRedundant-v0`` + 5x5 view + 5 wall distances; cap 1000 (§4.5)
``FactoredSkills/KeyDoorNoisy-v0``     + 5x5 view + 5 noisy variables; cap 1000 (§4.5)
``FactoredSkills/KeyDoorRandom-v0``    a new sampled layout at every reset (``resample=True``)
=====================================  ==========================================================

The pieces: :mod:`~minigrid_like.core` (latent states, transition table), :mod:`~minigrid_like.observations`
(global state, local view, redundant and noisy variables, cell codes), :mod:`~minigrid_like.rendering`
(RGB pictures), :mod:`~minigrid_like.key_door_env` (the gymnasium env). Layouts and their sampler live
in :mod:`scenes`.
"""

from __future__ import annotations

import gymnasium as gym

from minigrid_like.core import KeyDoorWorld

__all__ = ["ENV_IDS", "KeyDoorWorld", "register_envs"]

_ENTRY_POINT = "minigrid_like.key_door_env:KeyDoorEnv"
DEFAULT_MAX_STEPS = 500  # KeyDoorEnv's own default cap

#: Registered id -> its registration kwargs.
ENV_IDS: dict[str, dict] = {
    "FactoredSkills/KeyDoor-v0": {},
    "FactoredSkills/KeyDoorLocal3x3-v0": {"view_size": 3},
    "FactoredSkills/KeyDoorLocal5x5-v0": {"view_size": 5},
    "FactoredSkills/KeyDoorLocal7x7-v0": {"view_size": 7},
    "FactoredSkills/KeyDoorRedundant-v0": {"view_size": 5, "n_redundant": 5, "max_steps": 1000},
    "FactoredSkills/KeyDoorNoisy-v0": {"view_size": 5, "n_noise": 5, "max_steps": 1000},
    "FactoredSkills/KeyDoorRandom-v0": {"resample": True},
}


def register_envs() -> None:
    """Register every id of :data:`ENV_IDS` with gymnasium (ids already registered are left alone)."""
    for env_id, kwargs in ENV_IDS.items():
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point=_ENTRY_POINT,
                kwargs=dict(kwargs),
                max_episode_steps=kwargs.get("max_steps", DEFAULT_MAX_STEPS),
            )


register_envs()
