"""`factored-skills report OUT`: rebuild a sweep's tables and plots from its result store, running nothing.

The store (``OUT/manifest.json`` and ``OUT/units/``, see :mod:`factoring.sweep.store`) names the experiment
and its full config; this command rebuilds the experiment's arguments from the config, reads every unit's
result (each checked against its checksum) and calls the experiment's own ``report``, which writes
``summary.json``, the curves and the figures exactly as the run did. A store that is unfinished or has a
damaged unit file is refused with one line naming the problem (``--resume`` on the run recomputes it).
"""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Sequence
from pathlib import Path

from factored_skills.cli import COMMANDS, Parser
from factored_skills.result_types import RESULT_CODEC
from factoring.sweep import ResultStore, StoreError
from factoring.sweep.store import lock_store


def experiment_module(experiment: str):
    """The module of an experiment named as in a manifest (``"grid initial"``, ``"kitchen run"``)."""
    key = tuple(experiment.split(" ", 1))
    target = COMMANDS.get(key)  # type: ignore[arg-type]
    module = importlib.import_module(target[0].split(":")[0]) if target else None
    if module is None or not hasattr(module, "report"):
        raise StoreError(f"the manifest names experiment {experiment!r}, which has no report")
    return module


def main(argv: Sequence[str]) -> int:
    parser = Parser(prog="factored-skills report", description=(__doc__ or "").splitlines()[0])
    parser.add_argument("out", help="the --out folder of a run (holds manifest.json and units/)")
    options = parser.parse_args(list(argv))
    store = ResultStore.read(options.out, RESULT_CODEC)
    module = experiment_module(store.experiment)
    fields = {f.name for f in dataclasses.fields(module.ARGS)}
    unknown = sorted(set(store.config) - fields)
    if unknown:
        raise StoreError(f"{store.manifest_path}: config has settings '{store.experiment}' does not know: {unknown}")
    args = module.ARGS(**{**store.config, "out": options.out})
    if set(module.units(args)) != set(store.units):
        raise StoreError(f"{store.manifest_path}: its unit list does not match its config")
    with lock_store(options.out):  # not while a run is rewriting the store
        results = store.load_all()
        return module.report(args, results, Path(options.out))
