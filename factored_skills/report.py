"""`factored-skills report OUT`: rebuild a sweep's tables and plots from its result store, running nothing.

The store (``OUT/manifest.json`` and ``OUT/units/``, see :mod:`factoring.sweep.store`) names the experiment
and its full config; this command rebuilds the experiment's arguments from the config, reads every unit's
result (each checked against its checksum) and writes the experiment's outputs through the same path a
run takes (:func:`factored_skills.experiments.spec.rebuild`): ``summary.json``, the curves, the figures
and the kitchen's ``frames/`` (the film is a unit's stored result) exactly as the run did, with no
simulator: a report only reads and draws. A store that is unfinished or has a
damaged unit file is refused with one line naming the problem (``--resume`` on the run recomputes it).
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Sequence
from pathlib import Path

from factored_skills.cli import COMMANDS
from factored_skills.experiments.args import LAYOUT_FILES, config_of
from factored_skills.experiments.layout_files import COUNT_OR_PATH
from factored_skills.experiments.spec import Experiment, rebuild
from factored_skills.result_types import RESULT_CODEC
from factored_skills.tool_parsers import report_parser
from factoring.loading import load
from factoring.sweep import ResultStore, StoreError
from factoring.sweep.store import lock_store


def experiment_spec(experiment: str) -> Experiment:
    """The spec of an experiment named as in a manifest (``"grid initial"``, ``"kitchen run"``)."""
    target = COMMANDS.get(tuple(experiment.split(" ", 1)))  # type: ignore[arg-type]
    if target is not None:
        spec = load(target[0])
        if isinstance(spec, Experiment):
            return spec
    raise StoreError(f"the manifest names experiment {experiment!r}, which has no report")


def _check_types(store: ResultStore, args_class: type) -> None:
    """Every config setting has its field's type (a manifest edited by hand, checksum and all, may not)."""
    defaults = {f.name: f.default for f in dataclasses.fields(args_class)}
    for key, value in store.config.items():
        if key == LAYOUT_FILES or (key in COUNT_OR_PATH and isinstance(value, str)):
            continue  # the files' record; a layout path in place of a count
        default = defaults[key]
        if default is dataclasses.MISSING or default is None:
            continue
        expected = type(default)
        plain_int = isinstance(value, int) and not isinstance(value, bool)
        if isinstance(value, bool) != (expected is bool) or not (
            isinstance(value, expected) or (expected is float and plain_int)
        ):
            raise StoreError(
                f"{store.manifest_path}: config setting {key!r} must be {expected.__name__}, "
                f"got {json.dumps(value)} (edited by hand?)"
            )


def main(argv: Sequence[str]) -> int:
    parser = report_parser()
    options = parser.parse_args(list(argv))
    store = ResultStore.read(options.out, RESULT_CODEC)
    spec = experiment_spec(store.experiment)
    fields = {f.name for f in dataclasses.fields(spec.args)}
    settings = {k: v for k, v in store.config.items() if k != LAYOUT_FILES}  # derived from the paths
    unknown = sorted(set(settings) - fields)
    if unknown:
        raise StoreError(
            f"{store.manifest_path}: config has settings '{store.experiment}' does not know: {unknown}"
        )
    _check_types(store, spec.args)
    try:
        args = spec.args(**{**settings, "out": options.out})
        expected = set(spec.units(args))
    except (TypeError, AttributeError, KeyError, IndexError) as exc:
        raise StoreError(f"{store.manifest_path}: its config does not make valid settings ({exc})") from None
    if expected != set(store.units):
        missing = sorted(unit.id for unit in expected - set(store.units))
        if (
            set(store.units) < expected
        ):  # a stage added since (the kitchen's filming): nothing to read it from
            raise StoreError(
                f"{store.manifest_path}: its unit list lacks {', '.join(missing)} (a store made before that "
                f"stage existed?); run the experiment again into this --out to make every unit"
            )
        raise StoreError(f"{store.manifest_path}: its unit list does not match its config")
    if config_of(args).get(LAYOUT_FILES) != store.config.get(LAYOUT_FILES):
        raise StoreError(
            f"{store.manifest_path}: the layout files are not those the run used (see {LAYOUT_FILES} there)"
        )
    with lock_store(options.out):  # not while a run is rewriting the store
        results = store.load_all()
        return rebuild(spec, args, results, Path(options.out), quiet=options.quiet)
