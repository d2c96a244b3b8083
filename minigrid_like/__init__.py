"""The Minigrid-style grid suite of the dissertation (§3.1.1, §4.1): three rooms, two key-door pairs.

Importing this package registers the gymnasium ids below (variants are registration kwargs; any
kwarg of :class:`minigrid_like.key_door_env.KeyDoorEnv` can be overridden in ``gymnasium.make``). Each
registers ``max_episode_steps`` equal to its cap, so ``gymnasium.make`` adds the usual ``TimeLimit``,
and ``max_steps=None``, so that ``TimeLimit`` is the only cap: ``gymnasium.make(id, max_episode_steps=2000)``.

==========================================  ======================================================
id                                          kwargs
==========================================  ======================================================
``FactoredSkills/KeyDoor-v0``               global named state only; cap 500
``FactoredSkills/KeyDoorLocal3x3-v0``       + 3x3 egocentric view (``view_size=3``)
``FactoredSkills/KeyDoorLocal5x5-v0``       + 5x5 view
``FactoredSkills/KeyDoorLocal7x7-v0``       + 7x7 view
``FactoredSkills/KeyDoorRedundant-v0``      + 5x5 view + 5 wall distances; cap 1000 (§4.5)
``FactoredSkills/KeyDoorNoisy-v0``          + 5x5 view + 5 noisy variables; cap 1000 (§4.5)
``FactoredSkills/KeyDoorRandom-v0``         a new sampled layout at every reset (``resample=True``)
``FactoredSkills/<name>Minigrid-v0``        each of the above behind Farama Minigrid's actions and
                                            observation dict (:mod:`minigrid_like.minigrid_compat`;
                                            image 7x7 unless the id has a view size)
==========================================  ======================================================

Every id except ``KeyDoorRandom`` draws a training domain at each reset (``reset(seed=s)``: domain
``s % 50``; see :class:`~minigrid_like.key_door_env.KeyDoorEnv`); pass ``index=`` or
``layout="test/3"`` to fix one. The cap is ``max_episode_steps`` (``gymnasium.make(id,
max_episode_steps=2000)`` runs 2000 steps: the ids register ``max_steps=None``, no cap of the env's own). The conventions shared
with the kitchen suite (actions, headings, ids, ``info["success"]``) are in ``docs/conventions.md``.

The pieces: :mod:`~minigrid_like.core` (latent states, transition table), :mod:`~minigrid_like.observations`
(global state, local view, redundant and noisy variables, cell codes), :mod:`~minigrid_like.rendering`
(RGB pictures), :mod:`~minigrid_like.key_door_env` (the gymnasium env). Layouts and their sampler live
in :mod:`scenes`.
"""

from __future__ import annotations

import gymnasium as gym

from minigrid_like.core import KeyDoorWorld

__all__ = ["ENV_IDS", "MAX_EPISODE_STEPS", "MINIGRID_IDS", "KeyDoorWorld", "minigrid_id", "register_envs"]

_ENTRY_POINT = "minigrid_like.key_door_env:KeyDoorEnv"
_MINIGRID_ENTRY_POINT = "minigrid_like.minigrid_compat:make_minigrid_env"
DEFAULT_MAX_STEPS = 500  # KeyDoorEnv's cap when made without one

#: Registered id -> its registration kwargs (suite observations).
ENV_IDS: dict[str, dict] = {
    "FactoredSkills/KeyDoor-v0": {},
    "FactoredSkills/KeyDoorLocal3x3-v0": {"view_size": 3},
    "FactoredSkills/KeyDoorLocal5x5-v0": {"view_size": 5},
    "FactoredSkills/KeyDoorLocal7x7-v0": {"view_size": 7},
    "FactoredSkills/KeyDoorRedundant-v0": {"view_size": 5, "n_redundant": 5},
    "FactoredSkills/KeyDoorNoisy-v0": {"view_size": 5, "n_noise": 5},
    "FactoredSkills/KeyDoorRandom-v0": {"resample": True},
}
#: Registered id -> its cap (``max_episode_steps``), which the env's own cap follows.
MAX_EPISODE_STEPS: dict[str, int] = {
    env_id: 1000 if ("Redundant" in env_id or "Noisy" in env_id) else DEFAULT_MAX_STEPS for env_id in ENV_IDS
}


def minigrid_id(env_id: str) -> str:
    """The Minigrid-compatible variant of a grid id: ``FactoredSkills/KeyDoor-v0`` -> ``...KeyDoorMinigrid-v0``."""
    name, _, version = env_id.rpartition("-")
    return f"{name}Minigrid-{version}"


#: Minigrid-compatible id -> the suite id it wraps.
MINIGRID_IDS: dict[str, str] = {minigrid_id(env_id): env_id for env_id in ENV_IDS}


def register_envs() -> None:
    """Register every id of :data:`ENV_IDS` and :data:`MINIGRID_IDS` (ids already registered are left alone)."""
    for env_id, kwargs in ENV_IDS.items():
        for registered, entry_point in ((env_id, _ENTRY_POINT), (minigrid_id(env_id), _MINIGRID_ENTRY_POINT)):
            if registered not in gym.registry:
                gym.register(
                    id=registered,
                    entry_point=entry_point,
                    kwargs={**kwargs, "max_steps": None},  # the cap is max_episode_steps alone
                    max_episode_steps=MAX_EPISODE_STEPS[env_id],
                )


register_envs()
