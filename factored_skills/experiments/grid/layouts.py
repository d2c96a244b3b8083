"""Which grid layouts a grid experiment uses: each seed's draw of training and test (or validation) layouts from
the sampled suite, or the layout files given on the command line, as domains in the view and door initiation a
setting asks for, and the manifest's record of the split.

Grid: learning draws its training layouts from the first 40 of the suite's 50 training layouts; the last 10
are validation layouts, never trained on; test layouts are the 20 held out.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache
from typing import Any

import numpy as np

from factored_skills.experiments.grid.portable_args import PortableArgs
from factored_skills.experiments.layout_files import file_record, layout_paths
from minigrid_like.domain import GridDomain
from scenes.errors import LayoutError
from scenes.grid_files import load_layout
from scenes.grid_layout import GridLayout
from scenes.grid_sampler import sample_suite

LayoutId = int | str
"""A layout of a seed: its index in the suite's list, or the path of the user's file it was read from."""


def _pick(rng: np.random.Generator, count: int, pool: Sequence[int], flag: str, where: str = "") -> list[int]:
    """``count`` of ``pool``'s indices, drawn without replacement; a count the pool cannot give fails."""
    if not 1 <= count <= len(pool):
        raise ValueError(f"{flag} must be in 1..{len(pool)}{where}, got {count}")
    return [pool[int(i)] for i in rng.choice(len(pool), count, replace=False)]


def _held_out(suite: Any, split: str) -> tuple[int, ...]:
    return suite.validation_indices if split == "validation" else tuple(range(len(suite.test)))


def draw_layouts(
    suite_seed: int, seed: int, n_train: int, n_test: int, split: str = "test"
) -> tuple[list[int], list[int]]:
    """The seed's training and evaluation layouts, drawn without replacement from ``default_rng([suite
    seed, seed])``: training layouts from the suite's fit pool (its training layouts but the validation
    ones), evaluation layouts from its test layouts or, with ``split="validation"``, its validation ones.
    Indices are into ``suite.train`` (training, validation) and ``suite.test`` (test)."""
    suite = sample_suite(suite_seed)
    rng = np.random.default_rng([suite_seed, seed])
    train = _pick(rng, n_train, suite.fit_indices, "--train-domains")
    return train, _pick(rng, n_test, _held_out(suite, split), "--test-domains", f" for the {split} split")


def evaluation_layouts(suite_seed: int, split: str) -> tuple[GridLayout, ...]:
    """The list :func:`draw_layouts`' evaluation indices point into."""
    suite = sample_suite(suite_seed)
    return suite.train if split == "validation" else suite.test


def grid_layout_files(value: str, flag: str) -> tuple[GridLayout, ...]:
    """The grid layouts of a path (:mod:`~factored_skills.experiments.layout_files`), each read and checked
    solvable by :func:`scenes.grid_files.load_layout`; one ``ValueError`` line naming the flag otherwise."""
    return tuple(_grid_layout(entry["file"], entry["sha256"], flag) for entry in file_record(value, flag))


@lru_cache(maxsize=256)
def _grid_layout(path: str, sha256: str, flag: str) -> GridLayout:
    """One layout file, read once per process and contents (``sha256`` keys the cache, so an edited file
    is read again)."""
    try:
        return load_layout(path)
    except LayoutError as exc:
        raise ValueError(f"{flag} {exc}") from None
    except OSError as exc:
        raise ValueError(f"{flag} {path}: cannot read it ({exc.strerror or exc})") from None


def seed_layouts(
    args: Any, seed: int
) -> tuple[list[LayoutId], list[LayoutId], list[GridLayout], list[GridLayout]]:
    """The seed's training and evaluated layouts, as ids and layouts: the draw of every grid experiment.

    A count draws from the suite as :func:`draw_layouts` does (the same layouts for a seed in every
    experiment); a path's layouts are used as they are, in file-name order, by every seed.
    """
    suite = sample_suite(args.suite_seed)
    rng = np.random.default_rng([args.suite_seed, seed])
    roles = (
        ("train_domains", suite.fit_indices, suite.train, ""),
        (
            args.evaluated_field(),
            _held_out(suite, args.split),
            evaluation_layouts(args.suite_seed, args.split),
            f" for the {args.split} split",
        ),
    )
    drawn: list[tuple[list[LayoutId], list[GridLayout]]] = []
    for name, pool, layouts, where in roles:
        value, flag = getattr(args, name), "--" + name.replace("_", "-")
        if isinstance(value, str):
            drawn.append(([str(p) for p in layout_paths(value, flag)], list(grid_layout_files(value, flag))))
        else:
            indices = _pick(rng, value, pool, flag, where)
            drawn.append((list(indices), [layouts[i] for i in indices]))
    (train_ids, train), (test_ids, test) = drawn
    return train_ids, test_ids, train, test


def sample_domains(
    suite_seed: int,
    seed: int,
    n_train: int,
    n_test: int,
    view_size: int | None,
    policy_scope: str = "reachable",
    split: str = "test",
    door_initiation: str = "key_held",
    egocentric: bool = False,
) -> tuple[list[int], list[int], list[GridDomain], list[GridDomain]]:
    """The seed's training and evaluation layouts (see :func:`draw_layouts`) and their domains, whose
    options have the given policy scope and door initiation (:mod:`minigrid_like.options`) and whose state
    carries the egocentric object variables with ``egocentric``."""
    suite = sample_suite(suite_seed)
    train_idx, test_idx = draw_layouts(suite_seed, seed, n_train, n_test, split)
    held_out = evaluation_layouts(suite_seed, split)
    kwargs = {
        "view_size": view_size,
        "policy_scope": policy_scope,
        "door_initiation": door_initiation,
        "egocentric": egocentric,
    }
    train = [GridDomain(suite.train[i], **kwargs) for i in train_idx]  # type: ignore[arg-type]
    test = [GridDomain(held_out[i], **kwargs) for i in test_idx]  # type: ignore[arg-type]
    return train_idx, test_idx, train, test


def layout_record(args: Any) -> dict[str, Any]:
    """The manifest's record of the grid split: layouts by their index in the suite's lists, and in place
    of a role's suite layouts the user's files that replaced them (with their SHA-256)."""
    suite = sample_suite(args.suite_seed)
    record: dict[str, Any] = {
        "suite_seed": args.suite_seed,
        "training": [f"train/{i}" for i in suite.fit_indices],
        "validation": [f"train/{i}" for i in suite.validation_indices],
        "test": [f"test/{i}" for i in range(len(suite.test))],
        "evaluated_on": args.split,
    }
    roles = {"train_domains": "training", "test_domains": "test", "validation_layouts": "validation"}
    for name, files in args.layout_files().items():
        record[roles[name]] = files
    return record


def seed_domains(
    args: Any, seed: int, view_size: int | None, door_initiation: str = "key_held"
) -> tuple[list[LayoutId], list[LayoutId], list[GridDomain], list[GridDomain]]:
    """:func:`seed_layouts` as domains, in the view and door initiation an experiment's setting asks for;
    with a local view and a :class:`PortableArgs` block that asks for it, the state carries the egocentric
    object variables."""
    train_ids, test_ids, train, test = seed_layouts(args, seed)
    egocentric = view_size is not None and isinstance(args, PortableArgs) and args.egocentric_state()
    kwargs = {
        "view_size": view_size,
        "policy_scope": args.policy_scope,
        "door_initiation": door_initiation,
        "egocentric": egocentric,
    }
    return (
        train_ids,
        test_ids,
        [GridDomain(layout, **kwargs) for layout in train],  # type: ignore[arg-type]
        [GridDomain(layout, **kwargs) for layout in test],  # type: ignore[arg-type]
    )


def check_domain_counts(args: Any, view_size: int | None) -> None:
    """Fail before any work if the domain counts do not fit the suite, or a layout file is bad (draws
    seed 0's domains; a path's layouts are read and checked solvable)."""
    seed_domains(args, 0, view_size)
