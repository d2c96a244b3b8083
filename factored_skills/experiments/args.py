"""Experiment arguments: shared blocks that validate themselves and build their objects.

An experiment's arguments are one frozen dataclass (cleanrl style: a docstring under every field) made of
blocks, each a dataclass of its own with its fields, their bounds and choices, and the objects they build:

- :class:`RunArgs` — seeds, the time-to-threshold level, ``--out``;
- :class:`LearnerArgs` — SMDP Q-learning (γ, α, ε, episodes, episode cap) → :meth:`LearnerArgs.config`;
- :class:`GridSuiteArgs` — the grid suite and its domain counts; :class:`ViewArgs` — the local view;
- :class:`GridTreeArgs`, :class:`KitchenTreeArgs` — the per-variable trees → ``factorer(seed)``;
- :class:`GroupArgs` — Algorithm 2's threshold → :meth:`GroupArgs.group_threshold`;
- :class:`TestOptionsArgs` — which options are factored and tested in the test domains.

A setting added after an experiment's results were published is listed in its block's ``RECORDED_WHEN_SET``:
:func:`config_of` records it only when it departs from its default, so a run at the defaults has the
configuration (``summary.json``'s ``args``, the sweep manifest that ``--resume`` checks) it had before the
setting existed.

An experiment inherits the blocks it needs and redeclares a field only to change its default. Checks run
in ``__post_init__``, so a bad value fails when the arguments are built — before any output folder is
touched: every ``BOUNDS`` and ``CHOICES`` entry of every block, finite floats, then each block's
``check``. :mod:`factored_skills.experiments.command_line` turns the dataclass into a command line.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import os
from dataclasses import dataclass
from typing import Any, ClassVar

from factored_skills.experiments.layout_files import COUNT_OR_PATH, file_record, layout_count, overlap
from factoring.grouping import GroupThreshold
from factoring.smdp_config import SMDPConfig

__all__ = [
    "MAX_WORKERS",
    "MEMORY_PRODUCTS",
    "NOT_CONFIG",
    "Arguments",
    "GridSuiteArgs",
    "LAYOUT_FILES",
    "GroupArgs",
    "LearnerArgs",
    "RunArgs",
    "SplitArgs",
    "TestOptionsArgs",
    "ViewArgs",
    "config_of",
    "flag",
    "memory_products",
    "shown",
]

#: Arguments that say where results go, not what they are: left out of the manifest's config.
NOT_CONFIG = ("out",)
#: Arguments left out of the config while they hold their default (``""``: no files of one's own), so
#: that runs on the stored layouts keep the config, and summary, they always had.
OMITTED_WHEN_EMPTY = ("validation_layouts",)
#: The config's record of the layout files given (:meth:`SplitArgs.layout_files`): derived, not a setting.
LAYOUT_FILES = "layout_files"
#: The most primitive steps one learning run may plan for: the learner draws 16 bytes of random numbers
#: per step up front, so this caps that buffer at 400 MB.
MAX_RUN_STEPS = 25_000_000


#: Every product of settings that sizes a run's memory, with its cap: ``(factors, cap, what it sizes)``.
#: A factor ``*episodes`` stands for every setting whose name ends in ``episodes`` (``--episodes``,
#: ``--train-episodes``, any added later), so no episodes-like setting can escape its cap; a product
#: whose factors an experiment does not have is skipped. :meth:`Arguments.__post_init__` checks them all.
MEMORY_PRODUCTS: tuple[tuple[tuple[str, ...], int, int, str], ...] = (
    # factors, cap, bytes per unit of the product, what the product counts (the learner's random numbers)
    (("*episodes", "max_steps"), MAX_RUN_STEPS, 16, "steps per learning run"),
)
#: The most local worker processes (each peaks at about 0.5 GB): the cores of this machine, at least 4.
MAX_WORKERS = min(256, max(4, os.cpu_count() or 1))
#: Bad values are echoed in error messages up to this many characters.
ECHO_LIMIT = 60


def flag(name: str) -> str:
    """The command-line flag of a field: ``--train-domains`` for ``train_domains``."""
    return "--" + name.replace("_", "-")


def shown(value: Any, quote: bool = False) -> str:
    """``value`` as an error message echoes it: at most :data:`ECHO_LIMIT` characters of it."""
    text = repr(value) if quote else str(value)
    if len(text) <= ECHO_LIMIT:
        return text
    return f"{text[:ECHO_LIMIT]}... ({len(text):,} characters)"


def bound_text(value: float) -> str:
    """A bound as a reader expects it: integers as integers (2147483647, not 2.14748e+09)."""
    if isinstance(value, int) or (isinstance(value, float) and value.is_integer() and abs(value) < 1e15):
        return str(int(value))
    return f"{value:g}"


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def memory_products(args: Any) -> list[tuple[tuple[str, ...], int, int, str]]:
    """:data:`MEMORY_PRODUCTS` with ``*episodes`` expanded to the episodes-like fields of ``args`` (an
    instance or a class)."""
    names = [f.name for f in dataclasses.fields(args)]
    expanded = []
    for factors, cap, size, what in MEMORY_PRODUCTS:
        choices = [[n for n in names if n.endswith("episodes")] if f == "*episodes" else [f] for f in factors]
        for combo in itertools.product(*choices):
            if all(n in names for n in combo):
                expanded.append((combo, cap, size, what))
    return expanded


def bounds_of(cls: type) -> dict[str, tuple[float, float]]:
    """Every field's bounds, the most derived block's entry winning."""
    bounds: dict[str, tuple[float, float]] = {}
    for klass in reversed(cls.__mro__):
        bounds.update(klass.__dict__.get("BOUNDS", {}))
    return bounds


def choices_of(cls: type) -> dict[str, tuple[str, ...]]:
    """Every field's allowed values: those that every block's ``CHOICES`` entry allows (each is checked),
    in the order of the most derived block's."""
    choices: dict[str, tuple[str, ...]] = {}
    for klass in cls.__mro__:
        for name, allowed in klass.__dict__.get("CHOICES", {}).items():
            choices[name] = tuple(v for v in choices.get(name, allowed) if v in allowed)
    return choices


@dataclass(frozen=True)
class Arguments:
    """Base of every block: runs the checks of every block in the class's MRO after construction."""

    BOUNDS: ClassVar[dict[str, tuple[float, float]]] = {}
    CHOICES: ClassVar[dict[str, tuple[str, ...]]] = {}
    RECORDED_WHEN_SET: ClassVar[tuple[str, ...]] = ()

    def __post_init__(self) -> None:
        bounds = bounds_of(type(self))
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            if _is_number(f.default) and f.name not in bounds:
                raise TypeError(
                    f"{type(self).__name__}.{f.name}: a numeric setting needs an entry in a BOUNDS"
                )
            if isinstance(value, float) and not math.isfinite(value):
                raise ValueError(f"{flag(f.name)} {value}: settings must be finite numbers")
        for name, (low, high) in bounds.items():
            value = getattr(self, name)
            if name in COUNT_OR_PATH and isinstance(value, str):
                continue  # a path: SplitArgs.check lists its files
            if not _is_number(value):
                raise ValueError(f"{flag(name)} must be a number, got {shown(value, quote=True)}")
            if not low <= value <= high:
                raise ValueError(
                    f"{flag(name)} must be in {bound_text(low)}..{bound_text(high)}, got {shown(value)}"
                )
        for factors, cap, size, what in memory_products(self):
            product = math.prod(getattr(self, n) for n in factors)
            if product > cap:
                named = " x ".join(flag(n) for n in factors)
                raise ValueError(
                    f"{named} = {product:,} {what} needs {size * product / 1e9:.1f} GB per worker; at most {cap:,}"
                )
        for cls in reversed(type(self).__mro__):
            for name, allowed in cls.__dict__.get("CHOICES", {}).items():
                if getattr(self, name) not in allowed:
                    raise ValueError(
                        f"{flag(name)} must be one of {allowed}, got {shown(getattr(self, name), quote=True)}"
                    )
        for cls in reversed(type(self).__mro__):
            check = cls.__dict__.get("check")
            if check is not None:
                check(self)


@dataclass(frozen=True)
class RunArgs(Arguments):
    """How many runs, how the threshold metric is read, where the outputs go."""

    BOUNDS: ClassVar = {"seeds": (1, 1000), "threshold": (-1e9, 1e9)}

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

    BOUNDS: ClassVar = {
        "episodes": (1, 100_000),
        "max_steps": (1, 10_000),
        "gamma": (0.0, 1.0),
        "alpha": (0.0, 1.0),
        "epsilon": (0.0, 1.0),
    }
    #: The fields are SMDPConfig's, defaults and docstrings (``--help``) included; ``episodes`` is named
    #: ``n_episodes`` there. :func:`field_docs` reads the docstrings through this map.
    DOCS_FROM: ClassVar = (SMDPConfig, {"episodes": "n_episodes"})

    episodes: int = SMDPConfig.n_episodes
    max_steps: int = SMDPConfig.max_steps
    gamma: float = SMDPConfig.gamma
    alpha: float = SMDPConfig.alpha
    epsilon: float = SMDPConfig.epsilon

    def check(self) -> None:  # --episodes x --max-steps is capped by MEMORY_PRODUCTS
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
    #: The fields giving the training and the evaluated layouts: each a count or a path
    #: (:mod:`factored_skills.experiments.layout_files`).
    COUNTS: ClassVar[tuple[str, str]] = ("train_domains", "test_domains")

    split: str = "test"
    """evaluate on the 'test' layouts, or on the 'validation' layouts held out of training (to choose settings)"""
    validation_layouts: str = ""
    """your validation layouts (a layout JSON file or a folder of them) that --split validation evaluates on
    instead of the stored ones; empty: the stored ones"""

    def check(self) -> None:
        train, test = self.COUNTS
        if self.split == "validation" and isinstance(getattr(self, test), str):
            raise ValueError(
                f"{flag(test)} {getattr(self, test)}: names test layouts, which --split validation does not "
                "evaluate; give your validation layouts with --validation-layouts PATH"
            )
        files = self.layout_files()  # lists and reads every path: a bad one fails here
        evaluated = files.get(self.evaluated_field(), [])
        shared = overlap(files.get(train, []), evaluated)
        if shared:
            raise ValueError(
                f"{flag(self.evaluated_field())} {shared[0]}: is also a training layout (the same layout, however the file is spelled)"
            )

    def evaluated_field(self) -> str:
        """The field naming the layouts evaluated on: the validation files, or the test count or path."""
        return (
            "validation_layouts" if self.split == "validation" and self.validation_layouts else self.COUNTS[1]
        )

    @property
    def n_train(self) -> int:
        """The number of training layouts (tasks): the count, or the files of the path."""
        return layout_count(getattr(self, self.COUNTS[0]), flag(self.COUNTS[0]))

    @property
    def n_test(self) -> int:
        """The number of layouts evaluated on, per seed."""
        name = self.evaluated_field()
        return layout_count(getattr(self, name), flag(name))

    def layout_files(self) -> dict[str, list[dict[str, str]]]:
        """Per field given a path: its files with their SHA-256 (empty for runs on the stored layouts)."""
        names = (*self.COUNTS, "validation_layouts")
        return {
            name: file_record(getattr(self, name), flag(name))
            for name in names
            if isinstance(getattr(self, name), str) and getattr(self, name)
        }


@dataclass(frozen=True)
class GridSuiteArgs(SplitArgs):
    """The grid suite a seed draws its domains from, and how the domains' optimal options are built."""

    BOUNDS: ClassVar = {"train_domains": (1, 40), "test_domains": (1, 20), "suite_seed": (0, 2**31 - 1)}
    CHOICES: ClassVar = {"policy_scope": ("reachable", "stage")}

    train_domains: int | str = 6
    """training domains solved one after another (the number of tasks): a count drawn per seed from the
    suite, or a layout JSON file or folder of them (all used, in file-name order)"""
    test_domains: int | str = 5
    """test domains the factored options are evaluated on: a count drawn per seed, or a layout file or folder"""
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


#: The φ learner's settings (:mod:`factoring.phi_learners`), on both tree blocks; added after results
#: were published, so recorded only when set.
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
            raise ValueError(f"--grouping {shown(self.grouping, quote=True)}: {exc}") from None


@dataclass(frozen=True)
class TestOptionsArgs(Arguments):
    """Which options learn in the test domains (:mod:`factoring.evaluation`), φ ablations' included."""

    CHOICES: ClassVar = {"test_options": ("own", "transferred")}
    RECORDED_WHEN_SET: ClassVar = ("test_options",)

    test_options: str = "transferred"
    """'transferred': phi applied to the first training domain's options, their policies on the projected
    state (the dissertation's reading of §4.4-4.5); 'own': phi applied to each test domain's own optimal
    options (§4.3's rule)"""


def _recorded_when_set(args: Any) -> set[str]:
    """The ``RECORDED_WHEN_SET`` names of ``args``' classes, less those whose default ``args``' class
    changed from the declaring class's: a changed default is always recorded, so results run before the
    change never read as run with the new default."""
    own = {f.name: f.default for f in dataclasses.fields(args)}
    names = set()
    for cls in type(args).__mro__:
        declared = cls.__dict__.get("RECORDED_WHEN_SET", ())
        base = {f.name: f.default for f in dataclasses.fields(cls)} if dataclasses.is_dataclass(cls) else own
        names.update(name for name in declared if base.get(name, own.get(name)) == own.get(name))
    return names


def config_of(args: Any) -> dict[str, Any]:
    """The settings that decide an experiment's results: everything but :data:`NOT_CONFIG`, empty
    :data:`OMITTED_WHEN_EMPTY` settings, and the ``RECORDED_WHEN_SET`` settings where they keep their default
    (module docstring); under ``layout_files`` the layout files given, with their SHA-256: a resumed run must
    use the same files, contents included."""
    defaults = {f.name: f.default for f in dataclasses.fields(args)}
    later = _recorded_when_set(args)
    config = {
        k: v
        for k, v in dataclasses.asdict(args).items()
        if k not in NOT_CONFIG
        and not (k in OMITTED_WHEN_EMPTY and v == "")
        and not (k in later and v == defaults[k])
    }
    files = args.layout_files() if isinstance(args, SplitArgs) else {}
    if files:
        config[LAYOUT_FILES] = files
    return config
