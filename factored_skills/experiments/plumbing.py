"""Plumbing shared by the experiments: random streams, summaries, atomic outputs.

- :func:`rng_factory` gives each learning run its own Generator from ``(experiment, seed, key)``;
- :func:`curve_summary` turns per-seed learning curves into the metrics of :mod:`factoring.metrics`;
- :func:`phi_per_step` keeps φ after each training domain, sorted and scored, as grid and kitchen runs do;
- :func:`write_json`, :func:`write_npz` write atomically (temporary file, then rename), so an
  interrupted run never leaves a half-written result behind.

Running the units is :mod:`factored_skills.experiments.sweep`'s job.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from factored_skills.safe_io import finite_json, make_out_folder
from factoring.metrics import summarise
from factoring.phi_scores import phi_scores
from factoring.sweep.atomic import atomic_write

__all__ = [
    "curve_summary",
    "format_phi",
    "phi_per_step",
    "prepare_out_dir",
    "rng_factory",
    "write_json",
    "write_npz",
]

_KEY_CODES = {"train": 1, "test": 2}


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


def phi_per_step(steps: Sequence[Any], truths: Mapping[str, Any]) -> dict[str, list]:
    """φ after each training domain as a run's result keeps it: Algorithm 1's (``raw_factored_sets``) and
    after grouping (``factored_sets``), each option's variables sorted, and both scored against the
    options' ground ``truths`` (``phi_scores``, ``phi_scores_grouped``, by
    :func:`factoring.phi_scores.phi_scores`).

    ``steps`` are a learning loop's (grid transfer or kitchen training), each with both sets of φ.
    """

    def named(sets: Mapping[str, Iterable[str]]) -> dict[str, list[str]]:
        return {option: sorted(phi) for option, phi in sets.items()}

    return {
        "raw_factored_sets": [named(s.raw_factored_sets) for s in steps],
        "factored_sets": [named(s.factored_sets) for s in steps],
        "phi_scores": [phi_scores(s.raw_factored_sets, truths) for s in steps],
        "phi_scores_grouped": [phi_scores(s.factored_sets, truths) for s in steps],
    }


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
