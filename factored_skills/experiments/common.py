"""Plumbing shared by the experiments: arguments, seeds, summaries, atomic outputs.

Each experiment module reads top to bottom (cleanrl style): an arguments dataclass whose fields carry
docstrings, presets, the units it is cut into, one function that runs a unit, ``report`` that turns the
units' results into outputs, and ``main(argv)``. This module keeps the repeated parts out of their way:

- :func:`parse_args` turns the dataclass into a :class:`factored_skills.cli.Parser` (one ``--flag`` per
  field, help text from the field's docstring), applies ``--preset``, then ``--config FILE``, then explicit
  flags, and adds the execution flags (``--workers``, ``--ray``, ``--resume``) that never change results;
- :func:`config_of` is the part of the arguments that decides results (the manifest's config);
- :func:`rng_factory` gives each learning run its own Generator from ``(experiment, seed, key)``;
- :func:`curve_summary` turns per-seed learning curves into the metrics of :mod:`factoring.metrics`;
- :func:`write_json`, :func:`write_npz` write atomically (temporary file, then rename), so an
  interrupted run never leaves a half-written result behind.

Running the units is :mod:`factored_skills.experiments.sweep`'s job.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import inspect
import json
import os
import textwrap
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from factored_skills.cli import Parser
from factored_skills.safe_io import finite_json, make_out_folder
from factoring.metrics import summarise
from factoring.sweep.atomic import atomic_write
from factoring.sweep.executors import default_workers
from scenes.json_input import JSONInputError, read_capped
from scenes.json_input import parse as parse_json

__all__ = [
    "Execution",
    "config_of",
    "curve_summary",
    "field_docs",
    "format_phi",
    "parse_args",
    "prepare_out_dir",
    "rng_factory",
    "write_json",
    "write_npz",
]

A = TypeVar("A")
R = TypeVar("R")

_KEY_CODES = {"train": 1, "test": 2}


def field_docs(cls: type) -> dict[str, str]:
    """The docstring written under each field of a dataclass (``name: type = default`` then a string)."""
    source = textwrap.dedent(inspect.getsource(cls))
    body = ast.parse(source).body[0]
    docs: dict[str, str] = {}
    assert isinstance(body, ast.ClassDef)
    for current, following in zip(body.body, body.body[1:]):
        if (
            isinstance(current, ast.AnnAssign)
            and isinstance(current.target, ast.Name)
            and isinstance(following, ast.Expr)
            and isinstance(following.value, ast.Constant)
            and isinstance(following.value.value, str)
        ):
            docs[current.target.id] = " ".join(following.value.value.split())
    return docs


def _escape(text: str) -> str:
    """argparse %-formats help strings: a literal ``%`` (as in "t = 50 %") must be doubled."""
    return text.replace("%", "%%")


def _boolean(text: str) -> bool:
    words = {"true": True, "false": False, "1": True, "0": False}
    if text.lower() not in words:
        raise ValueError(text)
    return words[text.lower()]


_boolean.__name__ = "true/false"  # argparse names the type in its message: "invalid true/false value"


def _flag_type(default: Any) -> Callable[[str], Any]:
    return _boolean if isinstance(default, bool) else type(default)


#: Arguments that say where results go, not what they are: left out of the manifest's config.
NOT_CONFIG = ("out",)


@dataclasses.dataclass(frozen=True)
class Execution:
    """How a sweep runs; results are byte-identical whatever these are."""

    workers: int
    """local worker processes (1 = in this process)"""
    ray: str | None
    """Ray cluster address ('auto', 'local', 'host:port'), or None for the local pool"""
    resume: bool
    """keep the finished units of an interrupted sweep in ``--out`` and run only the rest"""


def config_of(args: Any) -> dict[str, Any]:
    """The settings that decide an experiment's results (everything but :data:`NOT_CONFIG`)."""
    return {k: v for k, v in dataclasses.asdict(args).items() if k not in NOT_CONFIG}


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise ValueError(text)
    return value


_positive_int.__name__ = "positive integer"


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
        default = defaults[name]
        expected = type(default)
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
        "--preset",
        choices=list(presets),
        default=next(iter(presets)),
        help=_escape(f"settings: {presets_help}"),
    )
    parser.add_argument(
        "--config", metavar="FILE", help="JSON object of settings, applied after --preset, before flags"
    )
    defaults = {f.name: f.default for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    for name, default in defaults.items():
        flag = "--" + name.replace("_", "-")
        parser.add_argument(
            flag,
            dest=name,
            type=_flag_type(default),
            default=argparse.SUPPRESS,
            help=_escape(docs.get(name, "")),
        )
    execution = parser.add_argument_group("execution (never changes results)")
    execution.add_argument(
        "--workers",
        type=_positive_int,
        default=default_workers(),
        help="local worker processes (default: one per core; 1 runs in this process)",
    )
    execution.add_argument(
        "--ray",
        metavar="ADDRESS",
        default=None,
        help="run units on Ray: 'auto' (this machine's cluster), 'local' (a private instance) or host:port",
    )
    execution.add_argument(
        "--resume",
        action="store_true",
        help="keep the finished units in --out (same config only) and run the rest",
    )
    namespace = vars(parser.parse_args(list(argv)))
    preset = namespace.pop("preset")
    config_file = namespace.pop("config")
    run = Execution(namespace.pop("workers"), namespace.pop("ray"), namespace.pop("resume"))
    from_file = _read_config(config_file, defaults) if config_file else {}
    values = {**defaults, **presets[preset], **from_file, **namespace}
    return cls(**values), run


def rng_factory(experiment: int, seed: int) -> Callable[[tuple], np.random.Generator]:
    """``rng_for(key)`` for one seed: an independent Generator per key such as ``("test", 3)``."""

    def rng_for(key: tuple) -> np.random.Generator:
        codes = [_KEY_CODES[k] if isinstance(k, str) else int(k) for k in key]
        return np.random.default_rng([experiment, seed, *codes])

    return rng_for


def curve_summary(
    curves: np.ndarray, baseline: np.ndarray, threshold: float, window: int = 10
) -> dict[str, dict[str, float]]:
    """Metrics of ``(seeds, episodes)`` curves against the no-options curves of the same seeds."""
    return summarise(curves, baseline, threshold=threshold, window=window)


def write_json(path: str | os.PathLike[str], document: Any) -> Path:
    """Write standard JSON atomically (sorted keys, indented; non-finite numbers as ``null``)."""

    def write(temporary: str) -> None:
        with open(temporary, "w", encoding="utf-8") as handle:
            json.dump(finite_json(document), handle, indent=2, sort_keys=True, allow_nan=False)
            handle.write("\n")

    return atomic_write(Path(path), write, ".json")


def write_npz(path: str | os.PathLike[str], arrays: Mapping[str, np.ndarray]) -> Path:
    """Write a compressed ``.npz`` atomically."""

    def write(temporary: str) -> None:
        with open(temporary, "wb") as handle:
            np.savez_compressed(handle, **arrays)

    return atomic_write(Path(path), write, ".npz")


def prepare_out_dir(out: str) -> Path:
    """Create the output directory (:func:`factored_skills.safe_io.make_out_folder`: empty paths,
    dangling or looping links and non-directories are bad input; the write probe has a unique name)."""
    return make_out_folder(out)


def format_phi(phi: Iterable[str], compact_prefixes: Sequence[str] = ("v",)) -> str:
    """A factored state set as text; runs of vision cells are counted (``25 of v*``) to stay readable."""
    names = sorted(phi)
    plain = [n for n in names if not any(n.startswith(p) and n[len(p) :].isdigit() for p in compact_prefixes)]
    parts = ", ".join(plain)
    for prefix in compact_prefixes:
        cells = [n for n in names if n.startswith(prefix) and n[len(prefix) :].isdigit()]
        if cells:
            parts += (", " if parts else "") + f"{len(cells)} cells {prefix}*"
    return "{" + parts + "}"
