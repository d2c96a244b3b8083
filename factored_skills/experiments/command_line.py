"""The command line of an experiment: its arguments dataclass as flags, presets, config files, execution.

:func:`parse_args` turns an arguments dataclass (:mod:`factored_skills.experiments.args`) into a command
line — a ``--flag`` per field, its help the field's docstring (:func:`field_docs`) — applies ``--preset``,
then ``--config FILE``, then explicit flags, and adds the execution flags (``--workers``, ``--ray``,
``--resume``, :class:`Execution`) that never change results. The dataclass checks the values itself.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import functools
import inspect
import json
import textwrap
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from factored_skills.experiments.args import (
    MAX_WORKERS,
    NOT_CONFIG,
    bound_text,
    bounds_of,
    choices_of,
    flag,
    shown,
)
from factored_skills.experiments.layout_files import COUNT_OR_PATH, count_or_path
from factored_skills.parsing import Parser
from factoring.cores import default_workers
from scenes.json_input import JSONInputError, read_capped
from scenes.json_input import parse as parse_json

__all__ = ["CommandLine", "Execution", "field_docs", "parse_args"]

A = TypeVar("A")


@functools.lru_cache(maxsize=None)
def _module_classes(path: str) -> dict[str, ast.ClassDef]:
    """The classes defined at the top of the module file ``path``, by name (each file is parsed once:
    ``inspect.getsource`` would parse the whole module again for every class)."""
    tree = ast.parse(Path(path).read_text(encoding="utf-8"))
    return {node.name: node for node in tree.body if isinstance(node, ast.ClassDef)}


def _class_definition(klass: type) -> ast.ClassDef:
    """The syntax tree of ``klass``'s definition, read from its module's source."""
    found = None
    if "." not in klass.__qualname__:
        found = _module_classes(inspect.getfile(klass)).get(klass.__name__)
    if found is None:  # a nested class: inspect finds it
        found = ast.parse(textwrap.dedent(inspect.getsource(klass))).body[0]
    assert isinstance(found, ast.ClassDef)
    return found


def field_docs(cls: type) -> dict[str, str]:
    """The docstring under each field of a dataclass and its bases (a subclass's own docstring wins).

    A class whose ``DOCS_FROM`` is ``(source, renames)`` takes the docstrings of its undocumented fields
    from the dataclass ``source``, field ``renames.get(name, name)`` there: a block that mirrors another
    settings class says what each field means once, where the settings are defined.
    """
    docs: dict[str, str] = {}
    for klass in cls.__mro__:
        if not dataclasses.is_dataclass(klass):
            continue
        body = _class_definition(klass)
        for current, following in zip(body.body, body.body[1:]):
            if (
                isinstance(current, ast.AnnAssign)
                and isinstance(current.target, ast.Name)
                and isinstance(following, ast.Expr)
                and isinstance(following.value, ast.Constant)
                and isinstance(following.value.value, str)
            ):
                docs.setdefault(current.target.id, " ".join(following.value.value.split()))
        source, renames = klass.__dict__.get("DOCS_FROM", (None, {}))
        if source is not None:
            theirs = field_docs(source)
            for f in dataclasses.fields(klass):
                if renames.get(f.name, f.name) in theirs:
                    docs.setdefault(f.name, theirs[renames.get(f.name, f.name)])
    return docs


@dataclass(frozen=True)
class CommandLine:
    """What an experiment's command line is built from: its arguments dataclass and its presets.

    Defined beside the experiment's arguments in a module on the standard library only
    (:mod:`factored_skills.experiments.grid.arguments`, :mod:`factored_skills.experiments.kitchen.arguments`),
    so that ``--help`` prints the very parser the experiment parses with, without importing the experiment.
    """

    args: type
    """the arguments dataclass (:mod:`factored_skills.experiments.args`)"""
    presets: Mapping[str, Mapping[str, Any]]
    """preset name -> field overrides; the first preset is the default one"""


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


def _typed(convert: Callable[[str], Any], name: str) -> Callable[[str], Any]:
    """``convert`` whose failure names the type and echoes at most a short piece of the value."""

    def typed(text: str) -> Any:
        try:
            return convert(text)
        except (ValueError, TypeError, OverflowError):
            raise argparse.ArgumentTypeError(f"invalid {name} value: {shown(text, quote=True)}") from None

    return typed


def _value_text(value: Any) -> str:
    """A setting's value as it is typed on the command line."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value == "":
        return "''"
    return str(value)


def _setting_help(
    cls: type, name: str, doc: str, defaults: Mapping[str, Any], presets: Mapping[str, Mapping[str, Any]]
) -> str:
    """A field's ``--help`` line: its docstring, then its choices or range, and its default under the
    default (first) preset and under every preset that changes it."""
    parts = []
    choices, bounds = choices_of(cls).get(name), bounds_of(cls).get(name)
    if choices:
        parts.append("choices: " + ", ".join(map(_value_text, choices)))
    elif bounds and max(map(abs, bounds)) < 1e9:  # a bound of 1e9 only says "finite"
        parts.append(f"in {bound_text(bounds[0])}..{bound_text(bounds[1])}")
    values = {preset: overrides.get(name, defaults[name]) for preset, overrides in presets.items()}
    first = next(iter(values))
    parts.append(f"default: {_value_text(values[first])}")
    others = [f"{preset}: {_value_text(v)}" for preset, v in values.items() if v != values[first]]
    if others:
        parts.append("--preset " + ", ".join(others))
    return f"{doc} ({'; '.join(parts)})" if doc else f"({'; '.join(parts)})"


def _flag_type(name: str, default: Any) -> Callable[[str], Any]:
    if name in COUNT_OR_PATH:
        return count_or_path
    if isinstance(default, bool):
        return _typed(_boolean, "true/false")
    return _typed(type(default), type(default).__name__)


def _workers(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be a whole number of processes, got {shown(text, quote=True)}"
        ) from None
    if not 1 <= value <= MAX_WORKERS:
        raise argparse.ArgumentTypeError(
            f"must be in 1..{MAX_WORKERS} (this machine's cores, at least 4; each worker takes up to 0.5 GB), got {value}"
        )
    return value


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
            raise ValueError(f"--config {path}: unknown setting {shown(key, quote=True)} (known: {known})")
        expected = type(defaults[name])
        ok = isinstance(value, expected) and not (isinstance(value, bool) and expected is not bool)
        if name in COUNT_OR_PATH and isinstance(value, str):
            ok = True  # a layout file or folder instead of a count
        if expected is float and isinstance(value, int) and not isinstance(value, bool):
            try:
                value, ok = float(value), True
            except OverflowError:
                raise ValueError(f"--config {path}: {shown(key, quote=True)} is too large a number") from None
        if not ok:
            raise ValueError(
                f"--config {path}: {shown(key, quote=True)} must be {expected.__name__}, got {shown(json.dumps(value))}"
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
        "--preset",
        choices=list(presets),
        default=next(iter(presets)),
        help=_escape(f"settings: {presets_help} (default: {next(iter(presets))})"),
    )
    parser.add_argument(
        "--config",
        metavar="FILE",
        help="JSON object of settings, applied after --preset, before flags (default: none)",
    )
    defaults = {f.name: f.default for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    for name, default in defaults.items():
        parser.add_argument(
            flag(name),
            dest=name,
            type=_flag_type(name, default),
            default=argparse.SUPPRESS,
            help=_escape(_setting_help(cls, name, docs.get(name, ""), defaults, presets)),
            **(
                {"metavar": "N|PATH"}
                if name in COUNT_OR_PATH
                else {"metavar": "PATH"}
                if name == "validation_layouts"
                else {}
            ),
        )
    execution = parser.add_argument_group("execution (never changes results)")
    execution.add_argument(
        "--workers",
        type=_workers,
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
        help="run units on Ray: 'auto' (this machine's cluster), 'local' (a private instance) or host:port "
        "(default: none, the local worker pool)",
    )
    execution.add_argument(
        "--resume",
        action="store_true",
        help="keep the finished units in --out (same config only) and run the rest",
    )
    execution.add_argument(
        "--quiet",
        action="store_true",
        help="no progress or summary: only errors and the list of files written",
    )
    namespace = vars(parser.parse_args(list(argv)))
    preset = namespace.pop("preset")
    config_file = namespace.pop("config")
    run = Execution(
        namespace.pop("workers"), namespace.pop("ray"), namespace.pop("resume"), namespace.pop("quiet")
    )
    from_file = _read_config(config_file, defaults) if config_file else {}
    values = {**defaults, **presets[preset], **from_file, **namespace}
    return cls(**values), run
