"""One experiment spec, one run path, one report path.

An experiment is an :class:`Experiment`: its name (``"grid initial"``), its arguments dataclass
(:mod:`.args`), presets, the stages of units it is cut into, and ``report``, which turns the units'
results into an :class:`~factored_skills.experiments.outputs.Outputs` (the files and the printed
summary). :func:`run` is the whole life of a command — parse, check, run every stage through
:class:`~factored_skills.experiments.sweep.Sweep`, write the outputs — and :func:`rebuild` is
`factored-skills report`: the same outputs from a finished result store, running nothing.

Adding an experiment is one module that defines the arguments, ``units``/``run_unit`` and the findings,
and ends with an ``EXPERIMENT = Experiment(...)``; the CLI's registry names it.
"""

from __future__ import annotations

import contextlib
import io
import signal
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from factored_skills.experiments.command_line import Execution, parse_args
from factored_skills.experiments.outputs import Outputs, write_outputs
from factored_skills.experiments.primary import Primary, declare, primary_lines
from factored_skills.experiments.sweep import Sweep
from factoring.sweep import Unit
from factoring.sweep.interrupts import Interrupted

__all__ = ["Experiment", "Primary", "Stage", "rebuild", "run", "run_parsed"]


def _args_payload(args: Any, earlier: Mapping[Unit, Any]) -> Any:
    return args


@dataclass(frozen=True)
class Stage:
    """Units that can run in parallel; a later stage may depend on an earlier one's results."""

    description: str
    units: Callable[[Any], list[Unit]]
    """The stage's units, from the arguments alone (the manifest lists every stage's units up front)."""
    run_unit: Callable[[Any, Unit], Any]
    """``run_unit(payload, unit)`` -> the unit's result (plain data; sent back from a worker)."""
    payload: Callable[[Any, Mapping[Unit, Any]], Any] = _args_payload
    """What every unit of the stage receives, from the arguments and the earlier stages' results."""


@dataclass(frozen=True)
class Experiment:
    """Everything the generic run and report paths need to know about one experiment."""

    name: str
    args: type
    presets: Mapping[str, Mapping[str, Any]]
    stages: Sequence[Stage]
    report: Callable[[Any, Mapping[Unit, Any], Path], Outputs]
    """Results of every unit -> the outputs (pure: writes nothing itself, except through Outputs, and
    computes nothing a unit could: `factored-skills report` runs it on a finished store, so anything
    slow or needing a simulator, like filming the kitchen agent, is a stage whose result is stored)."""
    check: Callable[[Any], None] = field(default=lambda args: None)
    """Checks that need more than the arguments' own (e.g. domain counts against the suite)."""
    layouts: Callable[[Any], Mapping[str, Any]] | None = None
    """Which layouts are trained on, held out for validation and evaluated on (recorded in the manifest)."""
    primary: Sequence[Primary] = ()
    """The findings declared before the run (:mod:`.primary`): labelled primary at their reading and
    Holm-corrected together; every other finding is labelled exploratory."""
    chosen: Mapping[str, Any] = field(default_factory=dict)
    """Settings chosen on validation layouts that the command's defaults do not (all) carry: the primary
    reading of its findings, and a run of its own in ``reproduce``, whose default run is then labelled
    "default, not the validation choice". Empty: the defaults are the validation choices."""

    @classmethod
    def of_units(
        cls,
        name: str,
        args: type,
        presets: Mapping[str, Mapping[str, Any]],
        units: Callable[[Any], list[Unit]],
        run_unit: Callable[[Any, Unit], Any],
        report: Callable[[Any, Mapping[Unit, Any], Path], Outputs],
        check: Callable[[Any], None] = lambda args: None,
        layouts: Callable[[Any], Mapping[str, Any]] | None = None,
        primary: Sequence[Primary] = (),
        chosen: Mapping[str, Any] | None = None,
    ) -> Experiment:
        """An experiment of one stage whose units all receive the arguments."""
        stages = [Stage(name, units, run_unit)]
        return cls(name, args, presets, stages, report, check, layouts, primary, dict(chosen or {}))

    def units(self, args: Any) -> list[Unit]:
        """Every unit of every stage, in order."""
        return [unit for stage in self.stages for unit in stage.units(args)]

    def run_stages(self, args: Any, sweep: Sweep) -> dict[Unit, Any]:
        results: dict[Unit, Any] = {}
        for stage in self.stages:
            payload = stage.payload(args, results)
            results.update(sweep.run(stage.run_unit, payload, stage.units(args), stage.description))
        return results


def _signal_name(exc: KeyboardInterrupt) -> str:
    return "SIGTERM" if getattr(exc, "signum", signal.SIGINT) == signal.SIGTERM else "Ctrl-C"


def run(experiment: Experiment, argv: Sequence[str]) -> int:
    """`factored-skills SUITE COMMAND [options]` for one experiment.

    An interrupt while units run is the runner's (:class:`~factoring.sweep.interrupts.Interrupted`: what
    was kept, and ``--resume``); one between stages or while the outputs are written says the same here.
    """
    args, execution = parse_args(
        experiment.args, argv, f"factored-skills {experiment.name}", experiment.presets
    )
    experiment.check(args)
    run_parsed(experiment, args, execution)
    return 0


def run_parsed(experiment: Experiment, args: Any, execution: Execution) -> Outputs:
    """Run every stage of ``experiment`` with checked ``args`` into ``args.out``; write and return the outputs.

    The folder's run lock is held from before the first unit until the last output (figures, frames,
    ``summary.md``) is written, so a second run on the same ``--out`` is refused for the whole run.
    """
    layouts = experiment.layouts(args) if experiment.layouts else None
    with contextlib.ExitStack() as lock:  # the run lock, until the last output is written
        with Sweep(experiment.name, args, execution, experiment.units(args), layouts) as sweep:
            lock.enter_context(sweep.keep_lock())
            try:
                results = experiment.run_stages(args, sweep)
            except Interrupted:
                raise
            except KeyboardInterrupt as exc:
                raise Interrupted(
                    f"{_signal_name(exc)}; {experiment.name}: the finished units are kept in "
                    f"{sweep.store.units_dir}; rerun the same command with --resume to finish",
                    getattr(exc, "signum", signal.SIGINT),
                ) from None
        try:
            return _write(experiment, args, results, sweep.out, execution.quiet)
        except KeyboardInterrupt as exc:
            raise Interrupted(
                f"{_signal_name(exc)} while writing the outputs; {experiment.name}: every unit is kept in "
                f"{sweep.store.units_dir}; rerun the same command with --resume (or `factored-skills report "
                f"{sweep.out}`) to write them",
                getattr(exc, "signum", signal.SIGINT),
            ) from None


def _write(experiment: Experiment, args: Any, results: Mapping[Unit, Any], out: Path, quiet: bool) -> Outputs:
    """The outputs, their findings labelled primary / exploratory and the declared ones Holm-corrected
    (:func:`.primary.declare`); with ``quiet``, whatever the report prints on its way is dropped."""
    with contextlib.redirect_stdout(io.StringIO()) if quiet else contextlib.nullcontext():
        outputs = experiment.report(args, results, out)
    if isinstance(outputs.summary.get("findings"), Mapping):
        found = declare(
            experiment.primary, args, experiment.presets, outputs.summary["findings"], experiment.chosen
        )
        outputs.summary["findings"] = found
        outputs.lines = [*outputs.lines, *primary_lines(found)]
    write_outputs(outputs, out, quiet=quiet)
    return outputs


def rebuild(
    experiment: Experiment, args: Any, results: Mapping[Unit, Any], out: Path, quiet: bool = False
) -> int:
    """Write a finished sweep's outputs again from its units' results (`factored-skills report`)."""
    _write(experiment, args, results, out, quiet)
    return 0
