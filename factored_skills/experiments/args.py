"""Experiment arguments: shared blocks that validate themselves and build their objects, and the CLI.

An experiment's arguments are one frozen dataclass (cleanrl style: a docstring under every field) made of
blocks, each a dataclass of its own with its fields, their bounds and choices, and the objects they build:

- :class:`RunArgs` — seeds, the time-to-threshold level, ``--out``;
- :class:`LearnerArgs` — SMDP Q-learning (γ, α, ε, episodes, episode cap) → :meth:`LearnerArgs.config`;
- :class:`GridSuiteArgs` — the grid suite and its domain counts; :class:`ViewArgs` — the local view;
- :class:`GridTreeArgs`, :class:`KitchenTreeArgs` — the per-variable trees → ``factorer(seed)``;
- :class:`GroupArgs` — Algorithm 2's threshold → :meth:`GroupArgs.group_threshold`.

An experiment inherits the blocks it needs and redeclares a field only to change its default. Checks run
in ``__post_init__``, so a bad value fails when the arguments are built — before any output folder is
touched: every ``BOUNDS`` and ``CHOICES`` entry of every block, finite floats, then each block's
``check``. :func:`parse_args` turns the dataclass into a command line (``--flag`` per field, help from the
docstring), applies ``--preset``, then ``--config FILE``, then explicit flags, and adds the execution
flags (``--workers``, ``--ray``, ``--resume``, ``--quiet``) that never change results.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import inspect
import json
import math
import textwrap
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, TypeVar

from factored_skills.parsing import Parser
from factoring.factorer import OptionFactorer
from factoring.grouping import GroupThreshold
from factoring.smdp import SMDPConfig
from factoring.sweep.executors import default_workers
from scenes.json_input import JSONInputError, read_capped
from scenes.json_input import parse as parse_json

__all__ = [
    "Arguments",
    "Execution",
    "GridSuiteArgs",
    "GridTreeArgs",
    "GroupArgs",
    "KitchenTreeArgs",
    "LearnerArgs",
    "RunArgs",
    "SplitArgs",
    "ViewArgs",
    "config_of",
    "field_docs",
    "parse_args",
]

A = TypeVar("A")

#: Arguments that say where results go, not what they are: left out of the manifest's config.
NOT_CONFIG = ("out",)
#: The most primitive steps one learning run may plan for: the learner draws 16 bytes of random numbers
#: per step up front, so this caps that buffer at 400 MB.
MAX_RUN_STEPS = 25_000_000


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


@dataclass(frozen=True)
class Arguments:
    """Base of every block: runs the checks of every block in the class's MRO after construction."""

    BOUNDS: ClassVar[dict[str, tuple[float, float]]] = {}
    CHOICES: ClassVar[dict[str, tuple[str, ...]]] = {}

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            if isinstance(value, float) and not math.isfinite(value):
                raise ValueError(f"{_flag(f.name)} {value}: settings must be finite numbers")
        for cls in reversed(type(self).__mro__):
            for name, (low, high) in cls.__dict__.get("BOUNDS", {}).items():
                if not low <= getattr(self, name) <= high:
                    raise ValueError(f"{_flag(name)} must be in {low:g}..{high:g}, got {getattr(self, name)}")
            for name, allowed in cls.__dict__.get("CHOICES", {}).items():
                if getattr(self, name) not in allowed:
                    raise ValueError(f"{_flag(name)} must be one of {allowed}, got {getattr(self, name)!r}")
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

    episodes: int = 500
    """SMDP Q-learning episodes per learning run"""
    max_steps: int = 500
    """episode cap in primitive steps"""
    gamma: float = 0.9
    """discount factor"""
    alpha: float = 0.15
    """learning rate"""
    epsilon: float = 0.05
    """epsilon of epsilon-greedy selection"""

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


def config_of(args: Any) -> dict[str, Any]:
    """The settings that decide an experiment's results (everything but :data:`NOT_CONFIG`)."""
    return {k: v for k, v in dataclasses.asdict(args).items() if k not in NOT_CONFIG}


# -- the command line ------------------------------------------------------------------------------------


def field_docs(cls: type) -> dict[str, str]:
    """The docstring under each field of a dataclass and its bases (a subclass's own docstring wins)."""
    docs: dict[str, str] = {}
    for klass in cls.__mro__:
        if not dataclasses.is_dataclass(klass):
            continue
        body = ast.parse(textwrap.dedent(inspect.getsource(klass))).body[0]
        assert isinstance(body, ast.ClassDef)
        for current, following in zip(body.body, body.body[1:]):
            if (
                isinstance(current, ast.AnnAssign)
                and isinstance(current.target, ast.Name)
                and isinstance(following, ast.Expr)
                and isinstance(following.value, ast.Constant)
                and isinstance(following.value.value, str)
            ):
                docs.setdefault(current.target.id, " ".join(following.value.value.split()))
    return docs


@dataclass(frozen=True)
class Execution:
    """How a sweep runs; results are byte-identical whatever these are."""

    workers: int
    """local worker processes (1 = in this process)"""
    ray: str | None
    """Ray cluster address ('auto', 'local', 'host:port'), or None for the local pool"""
    resume: bool
    """keep the finished units of an interrupted sweep in ``--out`` and run only the rest"""
    quiet: bool = False
    """no progress and no summary: only errors and the final list of files written"""


def _escape(text: str) -> str:
    """argparse %-formats help strings: a literal ``%`` (as in "t = 50 %") must be doubled."""
    return text.replace("%", "%%").replace("``", "'")


def _boolean(text: str) -> bool:
    words = {"true": True, "false": False, "1": True, "0": False}
    if text.lower() not in words:
        raise ValueError(text)
    return words[text.lower()]


_boolean.__name__ = "true/false"  # argparse names the type in its message: "invalid true/false value"


def _flag_type(default: Any) -> Callable[[str], Any]:
    return _boolean if isinstance(default, bool) else type(default)


def _positive_int(text: str) -> int:
    value = int(text)
    if not 1 <= value <= 256:
        raise ValueError(text)
    return value


_positive_int.__name__ = "worker count (1..256)"


def _read_config(path: str, defaults: Mapping[str, Any]) -> dict[str, Any]:
    """Settings from a JSON file ``{"field": value, ...}``, each checked against the field's type."""
    try:
        document = parse_json(read_capped(path))
    except FileNotFoundError:
        raise ValueError(f"--config {path}: no such file") from None
    except OSError as exc:
        raise ValueError(f"--config {path}: cannot read it ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise ValueError(f"--config {path}: cannot read it ({exc})") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"--config {path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    except JSONInputError as exc:
        raise ValueError(f"--config {path}: {exc}") from None
    if not isinstance(document, dict):
        raise ValueError(f"--config {path}: must be a JSON object of settings, got {type(document).__name__}")  # noqa: TRY004
    values: dict[str, Any] = {}
    for key, value in document.items():
        name = key.replace("-", "_")
        if name not in defaults or name in NOT_CONFIG:
            known = ", ".join(k for k in defaults if k not in NOT_CONFIG)
            raise ValueError(f"--config {path}: unknown setting {key!r} (known: {known})")
        expected = type(defaults[name])
        ok = isinstance(value, expected) and not (isinstance(value, bool) and expected is not bool)
        if expected is float and isinstance(value, int) and not isinstance(value, bool):
            value, ok = float(value), True
        if not ok:
            raise ValueError(
                f"--config {path}: {key!r} must be {expected.__name__}, got {json.dumps(value)}"
            )
        values[name] = value
    return values


def parse_args(
    cls: type[A], argv: Sequence[str], prog: str, presets: Mapping[str, Mapping[str, Any]]
) -> tuple[A, Execution]:
    """Build ``cls`` from the command line: defaults, ``--preset``, ``--config FILE``, explicit flags.

    ``presets`` maps a preset name to field overrides; the first preset is the default one. Returns the
    arguments and the :class:`Execution` flags.
    """
    docs = field_docs(cls)
    summary = (cls.__doc__ or "").strip().splitlines()[0]
    parser = Parser(prog=prog, description=_escape(summary))
    presets_help = "; ".join(f"{k}: {dict(v) or 'the defaults'}" for k, v in presets.items())
    parser.add_argument(
        "--preset", choices=list(presets), default=next(iter(presets)), help=_escape(f"settings: {presets_help}")
    )
    parser.add_argument(
        "--config", metavar="FILE", help="JSON object of settings, applied after --preset, before flags"
    )
    defaults = {f.name: f.default for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    for name, default in defaults.items():
        parser.add_argument(
            _flag(name), dest=name, type=_flag_type(default), default=argparse.SUPPRESS, help=_escape(docs.get(name, ""))
        )
    execution = parser.add_argument_group("execution (never changes results)")
    execution.add_argument(
        "--workers",
        type=_positive_int,
        default=default_workers(),
        help=(
            "local worker processes (default: one per core this process may use; each peaks at about 0.5 GB "
            "in the kitchen run, 0.3 GB in the grid; 1 runs in this process)"
        ),
    )
    execution.add_argument(
        "--ray",
        metavar="ADDRESS",
        default=None,
        help="run units on Ray: 'auto' (this machine's cluster), 'local' (a private instance) or host:port",
    )
    execution.add_argument(
        "--resume", action="store_true", help="keep the finished units in --out (same config only) and run the rest"
    )
    execution.add_argument(
        "--quiet", action="store_true", help="no progress or summary: only errors and the list of files written"
    )
    namespace = vars(parser.parse_args(list(argv)))
    preset = namespace.pop("preset")
    config_file = namespace.pop("config")
    run = Execution(namespace.pop("workers"), namespace.pop("ray"), namespace.pop("resume"), namespace.pop("quiet"))
    from_file = _read_config(config_file, defaults) if config_file else {}
    values = {**defaults, **presets[preset], **from_file, **namespace}
    return cls(**values), run
