"""``FactoredSkills/Kitchen<Task>-v0``: the kitchen tasks (dissertation §4.6 and its family) as gymnasium envs.

Description
    The agent walks a 16x16 grid of 0.25 m cells in a kitchen (one of the 30 stored layouts, or any
    layout file) and does a task of :mod:`kitchen_sim.tasks`: ``PanToStove`` (pick up the pan, put it on
    a stove burner: the dissertation's), ``MugToSink``, ``BreadToToaster`` or ``AppleInFridge``. Physics,
    visibility and put-down live in :class:`kitchen_sim.world.KitchenWorld`, the discrete state machine
    in :class:`kitchen_sim.dynamics.KitchenDynamics`, the task (which objects may move, reward, success,
    starts) in :class:`kitchen_sim.tasks.model.TaskModel` — the same object the tabulated
    :class:`kitchen_sim.domain.KitchenDomain` steps through, so this env is exactly the task the
    experiments learn on (a test checks transitions, observations and rewards against the domain).

Action Space
    ``Discrete(5)`` (``Discrete(7)`` for ``AppleInFridge``); :meth:`KitchenEnv.get_action_meanings`
    names them. ``step`` also takes AI2-THOR's action strings (``env.step("MoveAhead")``) and
    :class:`kitchen_sim.state.Action` members. An action that cannot apply changes nothing.

    =====  ================  =================================================================
    index  action            effect
    =====  ================  =================================================================
    0      ``RotateLeft``    turn 90 degrees counter-clockwise
    1      ``RotateRight``   turn 90 degrees clockwise
    2      ``MoveAhead``     one cell ahead; blocked by counters and appliances
    3      ``PickupObject``  the closest visible pickupable object — only the task's current
                             object; anything else changes nothing
    4      ``PutObject``     the held object onto the closest visible receptacle with a free slot
                             in view — only if that completes the task's current stage
    5      ``OpenObject``    (AppleInFridge) open the closest visible openable object
    6      ``CloseObject``   (AppleInFridge) close it
    =====  ================  =================================================================

Observation Space
    ``observation="slots"`` (default): ``Box(float32, (411,))``, the same shape in every kitchen and
    task: ``agent.x``, ``agent.y``, ``agent.rotation`` (the kitchen's own frame, AI2-THOR's: y north,
    0 north, 1 east, 2 south, 3 west; :attr:`KitchenEnv.agent_pose` gives the pose in the frame shared with
    the grid suite, ``docs/conventions.md``), then one slot
    per possible object instance by type, each of 8 features with a presence mask (table in
    :mod:`kitchen_sim.slots`; ``env.unwrapped.slot_names`` names the columns):

    ======================================================  =============  ===========================
    types (slots each)                                      features       notes
    ======================================================  =============  ===========================
    Apple, Bowl, Bread, Cup, Egg, Fork, Mug, Plate, Pot,    present,       instances in name order;
    Spoon (3); Pan (1)                                      visible,       empty slots read 0
    CounterTop (12), StoveBurner (4)                        distance,
    Fridge, Microwave, Sink, Toaster (1)                    bearing,
                                                            isPickedUp,
                                                            parentReceptacle,
                                                            receptacle, isOpen
    ======================================================  =============  ===========================

    ``observation="named"``: the variable-length named vector the factoring reads
    (``env.unwrapped.variable_names``, grouped by ``variable_groups``; :mod:`kitchen_sim.tasks.model`):
    per object ``visible``, ``distance``, ``isPickedUp`` and ``parentReceptacle`` (pickupable; receptacle
    *type* code), ``receptacle``, ``isOpen`` (openable), then every object's ``bearing``. Either way
    :meth:`KitchenEnv.named_observation` returns the named vector of the current state.

Rewards
    +100 on the step that completes the task, -1 on every other step (the dissertation's §4.6).

Episode End
    Terminated when the task is done; ``info["success"]`` is then True. Truncated by the
    registration's ``max_episode_steps`` (500, the dissertation's cap) when made with ``gymnasium.make``.
    A ``step`` after termination changes nothing and returns reward 0 with ``terminated=True`` (the
    done state is absorbing, as in the tabulated domain); call ``reset``.

Arguments
    ``task`` (a name of :data:`kitchen_sim.tasks.TASKS`; fixed by each registered id). ``split``
    (``"train"``/``"test"``) and ``index`` choose a stored layout (``ValueError`` for one that does not
    host the task, see :func:`scenes.kitchen_dataset.kitchen_task_split`); ``layout_path`` a layout file
    instead; ``layout`` a :class:`scenes.kitchen_layout.KitchenLayout` or a stored reference like
    ``"test/3"``. With none of the three (the default) every reset draws a layout of the split that
    hosts the task, as the grid ids do: ``reset(seed=s)`` takes hosting layout ``s % n``, so different
    seeds give different kitchens (and the sub-envs of ``gymnasium.make_vec`` different ones); an
    env's first reset without a seed takes the process's next layout in turn (so unseeded sub-envs differ),
    later unseeded resets draw one from ``np_random``; before the first reset the env holds the first hosting
    layout. Drawing needs the fixed-shape ``slots`` observation.
    ``random_start`` (default True): ``reset`` draws the start cell and rotation uniformly from the
    reachable ones with the env's ``np_random``; ``reset(options={"start": (x, y, rotation)})`` fixes
    it, ``{"start": "layout"}`` uses the layout's own. ``render_mode="rgb_array"`` renders the agent
    view, ``frame_size`` pixels square; :meth:`render_topdown` the top-down view. ``metadata_format``:
    ``"native"`` or ``"thor"`` (AI2-THOR's y-up positions and degree rotations; :mod:`kitchen_sim.metadata`).
    ``visibility_distance`` (1.5 m), ``renderer`` (``"tiny"``, ``"egl"``, ``"auto"``) and ``cache``
    go to the world and dynamics.

Info
    ``metadata`` (AI2-THOR-like dict), ``state`` (the discrete :class:`kitchen_sim.state.KitchenState`),
    ``lastAction``, ``lastActionSuccess`` and ``success``.

Copies
    ``copy.deepcopy`` and ``pickle`` give an env with its own PyBullet client, in the same state and with
    the same random generator (a world itself cannot be copied).

Example
    >>> import gymnasium as gym, kitchen_sim
    >>> env = gym.make("FactoredSkills/KitchenPanToStove-v0", split="test", index=0)
    >>> obs, info = env.reset(seed=0)
    >>> obs.shape, env.unwrapped.get_action_meanings()[2]
    ((411,), 'MoveAhead')
    >>> env.close()
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from kitchen_sim.dynamics import KitchenDynamics
from kitchen_sim.env_arguments import OBSERVATIONS, check_arguments, chosen_layout, draw_index, whole
from kitchen_sim.geometry import VISIBILITY_DISTANCE
from kitchen_sim.slots import SlotEncoder
from kitchen_sim.state import KitchenState, parse_action
from kitchen_sim.tasks import KitchenTask, get_task
from kitchen_sim.tasks.model import TaskModel
from kitchen_sim.world import KitchenWorld
from scenes.kitchen_dataset import kitchen_task_split, load_kitchen_layout
from scenes.kitchen_layout import GRID_SIZE, KitchenLayout

__all__ = ["OBSERVATIONS", "KitchenEnv", "PanToStoveEnv"]


KEPT_KITCHENS = 4
"""Kitchens a drawing env keeps built (:meth:`KitchenEnv._draw_layout`)."""


@dataclass(frozen=True)
class _Kitchen:
    """One layout as the env reads it: the layout, its name, the task's model, slot encoder and starts."""

    layout: KitchenLayout
    name: str | None
    model: TaskModel
    slots: SlotEncoder
    starts: tuple[KitchenState, ...]


class KitchenEnv(gym.Env):
    """A kitchen task on one layout (see the module docstring)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}  # noqa: RUF012 (gymnasium convention)

    def __init__(
        self,
        task: str | KitchenTask = "PanToStove",
        split: str = "train",
        index: int | None = None,
        layout_path: str | Path | None = None,
        layout: KitchenLayout | str | None = None,
        render_mode: str | None = None,
        frame_size: int = 128,
        random_start: bool = True,
        visibility_distance: float = VISIBILITY_DISTANCE,
        renderer: str = "tiny",
        cache: bool = True,
        observation: str = "slots",
        metadata_format: str = "native",
    ):
        self._init_kwargs = {k: v for k, v in locals().items() if k not in ("self", "__class__")}
        self.task = get_task(task)
        self.split = split
        self._draw = index is None and layout is None and layout_path is None
        self._hosts: list[int] | None = None
        check_arguments(
            render_mode=render_mode,
            frame_size=frame_size,
            observation=observation,
            metadata_format=metadata_format,
            random_start=random_start,
            visibility_distance=visibility_distance,
            drawing=self._draw,
        )
        self.render_mode = render_mode
        self.frame_size = frame_size
        self.random_start = bool(random_start)
        self._closed = False
        self.observation_mode = observation
        self._thor = metadata_format == "thor"
        self._world_kwargs = {
            "visibility_distance": visibility_distance,
            "renderer": renderer,
            "cache": cache,
        }
        self.action_space = gym.spaces.Discrete(len(self.task.actions))
        self.slot_names = SlotEncoder.names()
        self._kitchens: dict[str | None, _Kitchen] = {}
        self._use(self._build(*chosen_layout(self.task, split, index, layout_path, layout)))
        if observation == "slots":
            self.observation_space = gym.spaces.Box(*SlotEncoder.bounds(), dtype=np.float32)
        else:
            self.observation_space = gym.spaces.Box(self.model.low, self.model.high, dtype=np.float32)
        self.state: KitchenState | None = None
        self._done = False

    def _build(self, layout: KitchenLayout, name: str | None) -> _Kitchen:
        """The task's model of ``layout`` and what the env reads from it, kept under its name."""
        model = TaskModel.from_layout(self.task, layout, **self._world_kwargs)
        try:
            types = {obj.name: obj.type for obj in model.dynamics.world.objects}
            kitchen = _Kitchen(
                layout, name, model, SlotEncoder(model.variable_names, types), model.start_states()
            )
        except BaseException:
            model.close()
            raise
        self._kitchens[name] = kitchen
        while len(self._kitchens) > KEPT_KITCHENS:  # the least recently used other than this one
            self._kitchens.pop(next(iter(self._kitchens))).model.close()
        return kitchen

    def _use(self, kitchen: _Kitchen) -> None:
        self.layout, self._layout_name, self.model = kitchen.layout, kitchen.name, kitchen.model
        self.variable_names = kitchen.model.variable_names
        self.variable_groups = kitchen.model.variable_groups
        self.slots, self._starts = kitchen.slots, kitchen.starts

    def _draw_layout(self, seed: int | None, unseeded_first: bool) -> None:
        """Switch to a hosting layout of the split for this reset (``index=None``; module docstring).

        The :data:`KEPT_KITCHENS` most recently used kitchens are kept (about 30 MB each), so drawing one
        of them again costs no rebuild (about 60 ms)."""
        if self._hosts is None:  # read once: tasks.json is not read again at every reset
            self._hosts = kitchen_task_split(self.task.name)[self.split]
        index = draw_index(self._hosts, seed, unseeded_first, self.np_random)
        name = f"{self.split}/{index}"
        if name != self._layout_name:
            kitchen = self._kitchens.pop(name, None)
            if kitchen is None:
                kitchen = self._build(load_kitchen_layout(name), name)
            else:
                self._kitchens[name] = kitchen  # now the most recently used
            self._use(kitchen)

    @property
    def dynamics(self) -> KitchenDynamics:
        return self.model.dynamics

    @property
    def world(self) -> KitchenWorld:
        return self.model.dynamics.world

    @property
    def layout_name(self) -> str | None:
        """``"<split>/<index>"`` of a stored layout (the form both suites use), a file's path, or ``None``."""
        return self._layout_name

    @property
    def agent_pose(self) -> tuple[int, int, int]:
        """``(x, y, direction)`` in the frame shared with the grid suite (``docs/conventions.md``): Minigrid's,
        x east, y south (row ``GRID_SIZE - 1 - y`` of the kitchen's y-north grid), direction 0 east,
        1 south, 2 west, 3 north (the kitchen's rotation 1, 2, 3, 0)."""
        self._require_state()
        state = self.state
        return (int(state.x), GRID_SIZE - 1 - int(state.y), (int(state.rotation) + 3) % 4)

    # ------------------------------------------------------------------------------ gymnasium
    def get_action_meanings(self) -> list[str]:
        """AI2-THOR name of each action index (also accepted by :meth:`step`)."""
        return [action.name for action in self.task.actions]

    def named_observation(self) -> np.ndarray:
        """The named vector of the current state (float32, a fresh array; see the module docstring)."""
        self._require_state()
        return self.model.observation(self.state).astype(np.float32)

    def _observation(self) -> np.ndarray:
        named = self.model.observation(self.state)
        if self.observation_mode == "slots":
            return self.slots.encode(named)
        return named.astype(np.float32)

    def _info(self, action: int | None, changed: bool) -> dict[str, Any]:
        return {
            "metadata": self.model.dynamics.metadata(self.state, thor=self._thor),
            "state": self.state,
            "lastAction": None if action is None else self.task.actions[action].name,
            "lastActionSuccess": changed,
            "success": self._done,
        }

    def _require_open(self) -> None:
        if getattr(self, "_closed", False):
            raise RuntimeError("this environment was closed; make a new one (gymnasium.make) to go on")

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        self._require_open()
        unseeded_first = seed is None and self._np_random is None
        super().reset(seed=seed)
        if self._draw:
            self._draw_layout(seed, unseeded_first)
        start = (options or {}).get("start")
        model = self.model
        if start is None:
            if self.random_start:
                state = self._starts[int(self.np_random.integers(len(self._starts)))]
            else:
                state = model.initial_state()
        elif isinstance(start, str) and start == "layout":
            state = model.initial_state()
        elif isinstance(start, KitchenState):
            model.dynamics.check_state(start)
            state = start
        else:
            try:
                x, y, rotation = (whole(v) for v in start)
            except (TypeError, ValueError, OverflowError):
                raise ValueError(
                    f"options['start'] must be (x, y, rotation) of whole numbers, 'layout' or a KitchenState, "
                    f"not {str(start)[:80]}"
                ) from None
            state = model.initial_state(x, y, rotation)
        self.state = state
        self._done = model.success(state)
        return self._observation(), self._info(None, True)

    def step(self, action):
        self._require_open()
        if self.state is None:
            raise RuntimeError("call reset() before step()")
        index = parse_action(action, self.task.actions)
        previous = self.state
        self.state, reward, terminated = self.model.step(previous, index)
        self._done = bool(terminated)
        return (
            self._observation(),
            float(reward),
            self._done,
            False,
            self._info(index, self.state != previous),
        )

    def render(self) -> np.ndarray | None:
        """The agent-view frame when ``render_mode='rgb_array'`` (else ``None``, as gymnasium expects)."""
        if self.render_mode != "rgb_array":
            return None
        return self.render_agent_view(self.frame_size)

    def render_agent_view(self, size: int | None = None) -> np.ndarray:
        """(size, size, 3) uint8 frame from the agent's camera in the current state."""
        self._require_state()
        self.model.dynamics.configure(self.state)
        return self.world.render_agent_view(size or self.frame_size)

    def render_topdown(self, size: int = 256) -> np.ndarray:
        """(size, size, 3) uint8 top-down frame (the dissertation's Figure 4.11, right)."""
        self._require_state()
        self.model.dynamics.configure(self.state)
        return self.world.render_topdown(size)

    def _require_state(self) -> None:
        if self.state is None:
            raise RuntimeError("call reset() before rendering")

    def close(self) -> None:
        for kitchen in self._kitchens.values():
            kitchen.model.close()
        self._closed = True
        super().close()

    # -------------------------------------------------------------------------- copy / pickle
    def __getstate__(self) -> dict[str, Any]:
        """What a copy needs to rebuild itself: the constructor's arguments, the state, the generator."""
        return {
            "init": self._init_kwargs,
            "layout_name": self._layout_name,
            "state": self.state,
            "done": self._done,
            "np_random": self._np_random,
            "np_random_seed": self._np_random_seed,
        }

    def __setstate__(self, saved: dict[str, Any]) -> None:
        KitchenEnv.__init__(self, **saved["init"])  # a fresh PyBullet client of its own
        name = saved.get("layout_name")
        if self._draw and name != self._layout_name:
            self._use(self._build(load_kitchen_layout(name), name))
        self.state = saved["state"]
        self._done = saved["done"]
        self._np_random = saved["np_random"]
        self._np_random_seed = saved["np_random_seed"]


class PanToStoveEnv(KitchenEnv):
    """:class:`KitchenEnv` with ``task="PanToStove"`` (the dissertation's task)."""

    def __init__(self, **kwargs: Any):
        super().__init__(task="PanToStove", **kwargs)
