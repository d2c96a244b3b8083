"""Experiment arguments: shared blocks that validate themselves and build their objects.

An experiment's arguments are one frozen dataclass (cleanrl style: a docstring under every field) made of
blocks, each a dataclass of its own with its fields, their bounds and choices, and the objects they build:

- :class:`RunArgs` — seeds, the time-to-threshold level, ``--out``;
- :class:`LearnerArgs` — SMDP Q-learning (γ, α, ε, episodes, episode cap) → :meth:`LearnerArgs.config`;
- :class:`GridSuiteArgs` — the grid suite and its domain counts; :class:`ViewArgs` — the local view;
- :class:`GridTreeArgs`, :class:`KitchenTreeArgs` — the per-variable trees → ``factorer(seed)``;
- :class:`GroupArgs` — Algorithm 2's threshold → :meth:`GroupArgs.group_threshold`;
- :class:`PortableArgs` — which options the local-view experiments transfer (§4.4's factored options or
  portable ones, :mod:`factoring.portable`) → :meth:`PortableArgs.portable_setting`.

An experiment inherits the blocks it needs and redeclares a field only to change its default. Checks run
in ``__post_init__``, so a bad value fails when the arguments are built — before any output folder is
touched: every ``BOUNDS`` and ``CHOICES`` entry of every block, finite floats, then each block's
``check``. :mod:`factored_skills.experiments.command_line` turns the dataclass into a command line.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, ClassVar

from factoring.factorer import OptionFactorer
from factoring.grouping import GroupThreshold
from factoring.learning import Exploration
from factoring.portable import INITIATIONS, MAPPINGS, PortableSetting
from factoring.smdp import SMDPConfig

__all__ = [
    "NOT_CONFIG",
    "Arguments",
    "GridSuiteArgs",
    "GridTreeArgs",
    "GroupArgs",
    "KitchenTreeArgs",
    "LearnerArgs",
    "PortableArgs",
    "RunArgs",
    "SplitArgs",
    "ViewArgs",
    "config_of",
    "flag",
]

#: Arguments that say where results go, not what they are: left out of the manifest's config.
NOT_CONFIG = ("out",)
#: The most primitive steps one learning run may plan for: the learner draws 16 bytes of random numbers
#: per step up front, so this caps that buffer at 400 MB.
MAX_RUN_STEPS = 25_000_000


def flag(name: str) -> str:
    """The command-line flag of a field: ``--train-domains`` for ``train_domains``."""
    return "--" + name.replace("_", "-")


@dataclass(frozen=True)
class Arguments:
    """Base of every block: runs the checks of every block in the class's MRO after construction."""

    BOUNDS: ClassVar[dict[str, tuple[float, float]]] = {}
    CHOICES: ClassVar[dict[str, tuple[str, ...]]] = {}
    #: Settings added after the dissertation, left out of the recorded config (:func:`config_of`) while
    #: they hold their default, so earlier runs' records stay as they were.
    SILENT_AT_DEFAULT: ClassVar[tuple[str, ...]] = ()

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            if isinstance(value, float) and not math.isfinite(value):
                raise ValueError(f"{flag(f.name)} {value}: settings must be finite numbers")
        for cls in reversed(type(self).__mro__):
            for name, (low, high) in cls.__dict__.get("BOUNDS", {}).items():
                if not low <= getattr(self, name) <= high:
                    raise ValueError(f"{flag(name)} must be in {low:g}..{high:g}, got {getattr(self, name)}")
            for name, allowed in cls.__dict__.get("CHOICES", {}).items():
                if getattr(self, name) not in allowed:
                    raise ValueError(f"{flag(name)} must be one of {allowed}, got {getattr(self, name)!r}")
        for cls in reversed(type(self).__mro__):
            check = cls.__dict__.get("check")
            if check is not None:
                check(self)


@dataclass(frozen=True)
class RunArgs(Arguments):
    """How many runs, how the threshold metric is read, where the outputs go."""

    BOUNDS: ClassVar = {"seeds": (1, 1000)}

    seeds: int = 20
    """number of seeds (runs); seed i samples its own training and test domains"""
    threshold: float = 0.0
    """reward level of the time-to-threshold metric (rolling mean, window 10)"""
    out: str = "results"
    """output directory"""

    def check(self) -> None:
        if not self.out.strip():
            raise ValueError("--out is empty; name a folder (--out . for the current one)")


@dataclass(frozen=True)
class LearnerArgs(Arguments):
    """SMDP Q-learning (dissertation §4.3 defaults)."""

    BOUNDS: ClassVar = {"episodes": (1, 100_000), "max_steps": (1, 10_000)}
    #: The fields are SMDPConfig's, defaults and docstrings (``--help``) included; ``episodes`` is named
    #: ``n_episodes`` there. :func:`field_docs` reads the docstrings through this map.
    DOCS_FROM: ClassVar = (SMDPConfig, {"episodes": "n_episodes"})

    episodes: int = SMDPConfig.n_episodes
    max_steps: int = SMDPConfig.max_steps
    gamma: float = SMDPConfig.gamma
    alpha: float = SMDPConfig.alpha
    epsilon: float = SMDPConfig.epsilon

    def check(self) -> None:
        steps = self.episodes * self.max_steps
        if steps > MAX_RUN_STEPS:
            raise ValueError(
                f"--episodes x --max-steps = {steps:,} steps per learning run needs {16 * steps / 1e9:.1f} GB "
                f"of random numbers per worker; at most {MAX_RUN_STEPS:,}"
            )
        self.config()

    def config(self, episodes: int | None = None) -> SMDPConfig:
        """The SMDP Q-learning settings (``episodes`` overrides the number of episodes)."""
        n = self.episodes if episodes is None else episodes
        return SMDPConfig(self.gamma, self.alpha, self.epsilon, n, self.max_steps)


@dataclass(frozen=True)
class SplitArgs(Arguments):
    """Where the learned options are evaluated: the held-out test layouts, or the validation layouts.

    Training layouts never include the validation ones (grid: the last 10 of the 50 training layouts;
    kitchen: train/16..19), so a setting chosen on ``validation`` was never tuned on ``test``.
    """

    CHOICES: ClassVar = {"split": ("test", "validation")}

    split: str = "test"
    """evaluate on the 'test' layouts, or on the 'validation' layouts held out of training (to choose settings)"""


@dataclass(frozen=True)
class GridSuiteArgs(SplitArgs):
    """The grid suite a seed draws its domains from, and how the domains' optimal options are built."""

    BOUNDS: ClassVar = {"train_domains": (1, 40), "test_domains": (1, 20), "suite_seed": (0, 2**31 - 1)}
    CHOICES: ClassVar = {"policy_scope": ("reachable", "stage")}

    train_domains: int = 6
    """training domains solved one after another (the number of tasks)"""
    test_domains: int = 5
    """test domains the factored options are evaluated on"""
    suite_seed: int = 0
    """seed of the 50 + 20 layout suite the domains are drawn from"""
    policy_scope: str = "reachable"
    """where optimal options' policies are defined: 'reachable' states leading to the subgoal, or their 'stage'"""


@dataclass(frozen=True)
class ViewArgs(Arguments):
    """The egocentric local view appended to the grid state (§4.4)."""

    BOUNDS: ClassVar = {"view_size": (3, 7)}

    view_size: int = 5
    """side of the egocentric local view (3, 5 or 7)"""

    def check(self) -> None:
        if self.view_size % 2 == 0:
            raise ValueError(f"--view-size must be 3, 5 or 7, got {self.view_size}")


@dataclass(frozen=True)
class GridTreeArgs(Arguments):
    """The per-variable CART trees of the grid experiments and Algorithm 1's reading of them."""

    BOUNDS: ClassVar = {"min_impurity_decrease": (0.0, 1.0)}
    CHOICES: ClassVar = {"branch": ("any", "executed")}

    min_impurity_decrease: float = 0.0
    """CART pruning of every variable's tree (0 = fully grown, the dissertation's default)"""
    branch: str = "any"
    """Algorithm 1 reading: 'any' option column on a path to a 'changed' leaf, or the 'executed' side only"""

    def factorer(self, seed: int) -> OptionFactorer:
        return OptionFactorer(
            random_state=seed, branch=self.branch, min_impurity_decrease=self.min_impurity_decrease  # type: ignore[arg-type]
        )


@dataclass(frozen=True)
class KitchenTreeArgs(Arguments):
    """The kitchen's per-variable trees: a depth limit, single-leaf and branch readings of Algorithm 1."""

    BOUNDS: ClassVar = {"max_depth": (0, 100)}
    CHOICES: ClassVar = {"single_leaf": ("all", "none"), "branch": ("any", "executed")}

    max_depth: int = 1
    """depth limit of the per-variable trees; 0 grows them fully (the dissertation's CART)"""
    single_leaf: str = "all"
    """a variable whose tree is one 'changed' leaf joins 'all' options' phi, or 'none' (dissertation)"""
    branch: str = "any"
    """Algorithm 1 credits an option split on along a path on 'any' side (the dissertation's reading), or on
    its 'executed' side only"""

    def factorer(self, seed: int) -> OptionFactorer:
        return OptionFactorer(
            random_state=seed,
            branch=self.branch,  # type: ignore[arg-type]
            single_leaf=self.single_leaf,  # type: ignore[arg-type]
            max_depth=self.max_depth or None,
        )


@dataclass(frozen=True)
class GroupArgs(Arguments):
    """Algorithm 2 (§3.3): a group joins φ when φ holds at least the threshold of its variables."""

    grouping: str = "half"
    """Algorithm 2 threshold: 'half' (t = 50 % of a group), 'one' (t = 1 variable), a fraction, or 'none'"""

    def check(self) -> None:
        self.group_threshold()

    def group_threshold(self) -> GroupThreshold | None:
        if self.grouping.strip().lower() == "none":
            return None
        try:
            return GroupThreshold.parse(self.grouping)
        except ValueError as exc:
            raise ValueError(f"--grouping {self.grouping!r}: {exc}") from None


@dataclass(frozen=True)
class PortableArgs(Arguments):
    """Which options the local-view experiments carry to new domains (issue 13; default: §4.4's).

    ``factored``: the first domain's options with φ applied, policies on the projected state (§4.4).
    ``portable``: the state gains egocentric object variables (where each key and door sits in the
    agent's frame) and the options read φ's portable part only (:mod:`factoring.portable`). These
    settings are left out of the recorded config while at their defaults
    (:data:`Arguments.SILENT_AT_DEFAULT`), so runs of §4.4's reading are recorded as before.
    """

    CHOICES: ClassVar = {
        "options": ("factored", "portable"),
        "egocentric": ("off", "on"),
        "initiation": INITIATIONS,
        "mapping": MAPPINGS,
        "explore": ("transferred", "own"),
    }
    SILENT_AT_DEFAULT: ClassVar = ("options", "egocentric", "initiation", "mapping", "explore")

    options: str = "factored"
    """options carried to new domains: §4.4's 'factored' options, or 'portable' ones (egocentric variables)"""
    egocentric: str = "off"
    """'on' appends the egocentric object variables <colour>KeyCell/<colour>DoorCell to the state (always on
    with --options portable)"""
    initiation: str = "gate"
    """portable options' I*: the 'projected' I, that projection gated on the target being in view ('gate'), or
    the projected states a CART classifier of the first domain's executions predicts to succeed ('classifier')"""
    mapping: str = "name"
    """portable options apply to a domain by variable 'name' (§4.4), or by 'role' (key of the first / second pair)"""
    explore: str = "transferred"
    """options exploring training domains after the first: the first domain's 'transferred' ones (§4.4) or each
    domain's 'own' optimal options"""

    def egocentric_state(self) -> bool:
        """Whether the domains' state carries the egocentric object variables."""
        return self.options == "portable" or self.egocentric == "on"

    def exploration(self) -> Exploration:
        return self.explore  # type: ignore[return-value]

    def portable_setting(self) -> PortableSetting | None:
        """The portable options' setting, or None for §4.4's factored options."""
        if self.options != "portable":
            return None
        return PortableSetting(self.initiation, self.mapping)  # type: ignore[arg-type]


def config_of(args: Any) -> dict[str, Any]:
    """The settings that decide an experiment's results (everything but :data:`NOT_CONFIG`, and the
    fields a block lists in ``SILENT_AT_DEFAULT`` while they hold their default)."""
    listed = {name for cls in type(args).__mro__ for name in cls.__dict__.get("SILENT_AT_DEFAULT", ())}
    fields = dataclasses.fields(args)
    silent = {f.name for f in fields if f.name in listed and getattr(args, f.name) == f.default}
    return {k: v for k, v in dataclasses.asdict(args).items() if k not in NOT_CONFIG and k not in silent}
