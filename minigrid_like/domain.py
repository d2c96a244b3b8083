"""The grid suite's implementation of the factoring domain protocol (:class:`factoring.domain.Domain`).

A :class:`GridDomain` is one layout seen through one observation variant: the global named state, plus
optionally the ``k x k`` local view (§4.4) and the egocentric object variables (where each key and door
sits in the agent's frame, for portable options), ``N`` redundant wall distances and ``M`` noisy variables
(§4.5)
— the same columns, names and groups as :class:`minigrid_like.key_door_env.KeyDoorEnv`. The dynamics are
the layout's latent transition table (:class:`minigrid_like.core.KeyDoorWorld`).

Without noise the observation is a function of the latent state and :meth:`GridDomain.observation_table`
returns it, so the fast learner runs on it. With noise the table is None and :meth:`GridDomain.observe`
appends fresh draws; the options are then written over the noise-free variables (a policy cannot be keyed
by values that never repeat), which every observation still contains by name.

Everything is built once per domain and cached: the world, the observation table and the optimal options.

>>> from scenes.grid_sampler import suite_layout
>>> domain = GridDomain(suite_layout(0, "train", 0), view_size=5)
>>> len(domain.variable_names), domain.variable_groups["v13"]
(32, 'vision')
>>> [o.name.startswith(("get", "open")) for o in domain.options()]
[True, True, True, True]
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import cached_property

import numpy as np

from factoring.domain import TransitionTable
from factoring.options import Option
from factoring.portable import PortableFrame
from minigrid_like.core import KeyDoorWorld
from minigrid_like.observations import (
    CARRIED,
    OUT_OF_VIEW,
    NoiseVariables,
    ObservationPart,
    egocentric_objects,
    global_state,
    local_view,
    wall_distances,
)
from minigrid_like.options import optimal_options, task_names
from scenes.grid_layout import GridLayout

__all__ = ["GridDomain"]


class GridDomain:
    """One grid layout as a factoring :class:`~factoring.domain.Domain`.

    Parameters
    ----------
    layout : GridLayout
        The layout.
    view_size : None, 3, 5 or 7
        Append the egocentric ``k x k`` view ``v1..v(k*k)`` (group ``'vision'``).
    n_redundant : int
        Append ``wallDist1..N`` (group ``'redundant'``), distances to wall cells drawn with ``redundant_rng``.
    redundant_rng : numpy Generator or None
        Chooses the redundant wall cells (required when ``n_redundant > 0``).
    n_noise : int
        Append ``noise1..M`` (group ``'noise'``), redrawn at every observation from the ``rng`` passed to
        :meth:`observe`.
    policy_scope : "reachable" or "stage"
        Where the optimal options' policies are defined (:func:`minigrid_like.options.optimal_options`).
    door_initiation : "key_held" or "key_stage"
        When the door options are initiable (:func:`minigrid_like.options.optimal_options`).
    egocentric : bool
        Append the egocentric object variables ``<colour>KeyCell``, ``<colour>DoorCell`` after the view
        (:func:`minigrid_like.observations.egocentric_objects`; needs ``view_size``).
    """

    def __init__(
        self,
        layout: GridLayout,
        view_size: int | None = None,
        n_redundant: int = 0,
        redundant_rng: np.random.Generator | None = None,
        n_noise: int = 0,
        policy_scope: str = "reachable",
        door_initiation: str = "key_held",
        egocentric: bool = False,
    ) -> None:
        if egocentric and view_size is None:
            raise ValueError("egocentric object variables locate objects in the local view: give view_size")
        self.layout = layout
        self.policy_scope = policy_scope
        self.door_initiation = door_initiation
        self.world = KeyDoorWorld(layout)
        parts: list[ObservationPart] = [global_state(self.world)]
        if view_size is not None:
            parts.append(local_view(self.world, view_size))
        self.objects: dict[str, str] = {}
        if egocentric:
            part = egocentric_objects(self.world, view_size)  # type: ignore[arg-type]
            self.objects = dict(part.info["objects"])
            parts.append(part)
        if n_redundant:
            parts.append(wall_distances(self.world, n_redundant, redundant_rng))
        self.view_size = view_size
        self.noise = NoiseVariables(n_noise)
        self.deterministic_names: tuple[str, ...] = tuple(n for p in parts for n in p.names)
        self._table = np.ascontiguousarray(np.hstack([p.table for p in parts]), dtype=np.int64)
        self._table.setflags(write=False)
        groups: dict[str, str] = {}
        for part in parts:
            groups.update(part.groups)
        groups.update(self.noise.groups)
        self._groups = groups
        self._names = self.deterministic_names + self.noise.names
        self._transitions = TransitionTable(self.world.next_index, self.world.reward, self.world.done, 0)

    # -- the Domain protocol ---------------------------------------------------------------------------

    @property
    def variable_names(self) -> tuple[str, ...]:
        return self._names

    @property
    def variable_groups(self) -> Mapping[str, str]:
        return self._groups

    @property
    def n_actions(self) -> int:
        return self.world.n_actions

    def transition_table(self) -> TransitionTable:
        return self._transitions

    def observation_table(self) -> np.ndarray | None:
        return None if self.noise.n else self._table

    def observe(self, state: int, rng: np.random.Generator) -> np.ndarray:
        if not self.noise.n:
            return self._table[state]
        return np.concatenate([self._table[state].astype(np.float64), self.noise.sample(rng)])

    def options(self) -> Sequence[Option]:
        """The options an agent starts with here: the layout's optimal options."""
        return self._optimal

    def optimal_options(self) -> Sequence[Option]:
        return self._optimal

    # -- extras ----------------------------------------------------------------------------------------

    @property
    def deterministic_table(self) -> np.ndarray:
        """``obs[latent, variable]`` of the noise-free variables (the whole observation without noise)."""
        return self._table

    @cached_property
    def _optimal(self) -> tuple[Option, ...]:
        return optimal_options(
            self.world,
            self._transitions,
            self._table,
            self.deterministic_names,
            self.policy_scope,
            self.door_initiation,
        )

    def portable_frame(self) -> PortableFrame:
        """The variables that mean the same in every layout (the four flags and the egocentric object
        variables), which flag each egocentric variable locates, and the roles by pair: pair A's names
        map to ``hasKeyA``, ``doorAOpen``, ``keyACell``, ``doorACell``, ``getKeyA``, ``openDoorA``."""
        roles: dict[str, str] = {}
        for pair, colour in zip("AB", self.colours, strict=True):
            c = colour.capitalize()
            roles.update(
                {
                    f"has{c}Key": f"hasKey{pair}",
                    f"{colour}DoorOpen": f"door{pair}Open",
                    f"{colour}KeyCell": f"key{pair}Cell",
                    f"{colour}DoorCell": f"door{pair}Cell",
                }
            )
        own = task_names(*self.colours)
        roles.update(zip(own, ("getKeyA", "openDoorA", "getKeyB", "openDoorB"), strict=True))
        flags = self.world.variable_names[3:]
        return PortableFrame(
            portable=frozenset((*flags, *self.objects)),
            egocentric=dict(self.objects),
            unseen=frozenset({OUT_OF_VIEW, CARRIED}),
            roles=roles,
        )

    @property
    def colours(self) -> tuple[str, str]:
        """Colours of key-door pair A and pair B."""
        return self.layout.colours

    def __repr__(self) -> str:
        return f"GridDomain({self.layout.describe()}, view={self.view_size}, variables={len(self._names)})"
