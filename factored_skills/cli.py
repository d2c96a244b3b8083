"""`factored-skills SUITE COMMAND [options]`: one entry point for every experiment and tool.

Commands are registered by name as ``"module:name"`` strings and imported only when chosen, so
`factored-skills grid demo` never imports PyBullet and start-up stays fast. ``name`` is either a function
taking its own ``argv`` list and returning an exit code, or an experiment spec
(:class:`factored_skills.experiments.spec.Experiment`), which the generic run path executes.

Bad input (an unknown command, a bad option value, a missing or malformed file) is answered with one
line on stderr, ``error: ...``, and exit code 2. Set ``FACTORED_SKILLS_DEBUG=1`` to see the traceback.
Ctrl-C and SIGTERM end a command the same way: one line ``interrupted: ...`` (for a sweep, what was kept
and that ``--resume`` finishes it) and exit code 130 (SIGINT) or 143 (SIGTERM), as a shell reports them.
Output into a pipe closed early (``factored-skills report OUT | head``) ends the command quietly with
exit code 141, as a shell reports SIGPIPE: no traceback, no message.

``--help`` is answered before any numeric stack is imported, so it exits 0 at once: a tool's
(``tune``, ``report``, ``reproduce``, ``power``) from :mod:`factored_skills.tool_parsers`, an experiment's
from its command line (:func:`command_line`), built from its arguments and presets alone; the other
commands' modules import their heavy libraries only once their options are parsed.
"""

from __future__ import annotations

import importlib
import os
import signal
import sys
import threading
from collections.abc import Callable, Sequence

from factored_skills.parsing import EXIT_BAD_INPUT, Parser, UsageError
from factored_skills.tool_parsers import TOOL_DESCRIPTIONS, power_parser, report_parser, reproduce_parser
from factoring.loading import load

#: (suite, command) -> "module:function" and a one-line help text.
COMMANDS: dict[tuple[str, str], tuple[str, str]] = {
    ("grid", "demo"): ("factored_skills.grid_demo:main", "picture of sampled grid domains and a rollout"),
    ("grid", "initial"): (
        "factored_skills.experiments.grid.initial:EXPERIMENT",
        "section 4.3: learn phi, transfer to test domains",
    ),
    ("grid", "grouping"): (
        "factored_skills.experiments.grid.grouping:EXPERIMENT",
        "section 4.4.1: local view, t=1 vs t=50%",
    ),
    ("grid", "gridsize"): (
        "factored_skills.experiments.grid.gridsize:EXPERIMENT",
        "appendix B: local view 3x3 vs 5x5 vs 7x7",
    ),
    ("grid", "redundant"): (
        "factored_skills.experiments.grid.redundant:EXPERIMENT",
        "section 4.5: N redundant variables, all methods",
    ),
    ("grid", "noisy"): (
        "factored_skills.experiments.grid.noisy:EXPERIMENT",
        "section 4.5: N noisy variables, all methods",
    ),
    ("grid", "ppo"): (
        "factored_skills.baselines.ppo_table:grid_main",
        "PPO ([deep] extra) beside the factored options at equal steps",
    ),
    ("kitchen", "render"): ("factored_skills.kitchen_render:main", "PNG + MP4 of a pan-to-stove rollout"),
    ("kitchen", "run"): (
        "factored_skills.experiments.kitchen.run:EXPERIMENT",
        "section 4.6: a task's skills (--task, default the pan's) transferred to held-out kitchens",
    ),
    ("kitchen", "ppo"): (
        "factored_skills.baselines.ppo_table:kitchen_main",
        "PPO on the slots observation ([deep] extra) beside the factored options at equal steps",
    ),
    ("kitchen", "cross-task"): (
        "factored_skills.experiments.kitchen.cross_task:EXPERIMENT",
        "skills factored on one task (--source), carried to another (--target) by a learned binding",
    ),
}

#: Where the experiments of a suite name their command lines (arguments and presets, on the standard library
#: only): ``COMMAND_LINES["SUITE COMMAND"]`` of this module, for every experiment spec of :data:`COMMANDS`.
COMMAND_LINE_MODULE = "factored_skills.experiments.{suite}.arguments"

#: Commands that belong to no suite: name -> "module:function" and a one-line help text.
TOOLS: dict[str, tuple[str, str]] = {
    "report": ("factored_skills.report:main", "rebuild a run's tables and plots: report OUT"),
    "tune": (
        "factored_skills.tune:main",
        "choose settings on validation layouts: tune SUITE COMMAND --grid JSON",
    ),
    "reproduce": (
        "factored_skills.reproduce:main",
        "every experiment, one Markdown report: reproduce --preset quick|paper",
    ),
    "power": (
        "factored_skills.power:main",
        "seeds each finding of a run needs for 80 % power: power OUT [--effect SD]",
    ),
}

__all__ = [
    "COMMANDS",
    "COMMAND_LINE_MODULE",
    "EXIT_BAD_INPUT",
    "TOOLS",
    "Parser",
    "UsageError",
    "main",
    "resolve",
    "resolve_spec",
]


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that it ends a command the way Ctrl-C does."""

    signum = signal.SIGTERM


def _raise_terminated(signum: int, frame: object) -> None:
    raise Terminated("SIGTERM")


def _usage(suite: str | None = None) -> str:
    lines = [f"usage: factored-skills {suite or 'SUITE'} COMMAND [options]", "", "commands:"]
    for (name, command), (_, help_text) in sorted(COMMANDS.items()):
        if suite in (None, name):
            lines.append(f"  {name} {command:<10} {help_text}")
    if suite is not None:
        lines.append("")
        lines.append(f"Run `factored-skills {suite} COMMAND --help` for a command's options.")
        return "\n".join(lines)
    for name, (_, help_text) in sorted(TOOLS.items()):
        lines.append(f"  {name:<15} {help_text}")
    lines.append("")
    lines.append("Run `factored-skills SUITE COMMAND --help` for a command's options.")
    return "\n".join(lines)


def _tool_parser(tool: str) -> Parser:
    """The options of a tool, for its ``--help``: ``report`` and ``reproduce`` parse with these very
    parsers (:mod:`factored_skills.tool_parsers`); ``tune`` takes an experiment's own options besides."""
    if tool == "report":
        return report_parser()
    if tool == "reproduce":
        return reproduce_parser()
    if tool == "power":
        return power_parser()
    from argparse import SUPPRESS, ArgumentDefaultsHelpFormatter

    parser = Parser(
        prog="factored-skills tune",
        usage="factored-skills tune SUITE COMMAND --grid JSON [experiment options] --out DIR",
        description=TOOL_DESCRIPTIONS[tool],
        epilog="The experiment options are those of `factored-skills SUITE COMMAND --help`.",
        formatter_class=ArgumentDefaultsHelpFormatter,
    )
    experiments = sorted(f"{s} {c}" for (s, c), (t, _) in COMMANDS.items() if t.endswith(":EXPERIMENT"))
    parser.add_argument("suite", choices=sorted({s for s, _ in COMMANDS}), help="the experiment's suite")
    parser.add_argument("command", help=f"the experiment (one of: {', '.join(experiments)})")
    parser.add_argument(
        "--grid",
        required=True,
        default=SUPPRESS,  # required: no default to show
        metavar="JSON",
        help="settings to try, e.g. '{\"alpha\": [0.1, 0.5]}'",
    )
    parser.add_argument(
        "--out",
        required=True,
        default=SUPPRESS,
        metavar="DIR",
        help="one subfolder per combination, and the choice",
    )
    return parser


def _tool_help(tool: str) -> str:
    return _tool_parser(tool).format_help()


def _load(target: str) -> Callable[[Sequence[str]], int]:
    found = load(target)
    if callable(found):
        return found
    from factored_skills.experiments.spec import run  # an experiment spec: the generic run path

    return lambda argv: run(found, argv)


def command_line(suite: str, command: str):
    """The command line of experiment ``suite command`` from :data:`COMMAND_LINE_MODULE`, importing no
    experiment; None for a command that is no experiment spec or names none there."""
    target, _ = COMMANDS[(suite, command)]
    if not target.endswith(":EXPERIMENT"):
        return None
    try:
        module = importlib.import_module(COMMAND_LINE_MODULE.format(suite=suite))
    except ModuleNotFoundError:
        return None
    return getattr(module, "COMMAND_LINES", {}).get(f"{suite} {command}")


def _experiment_help(suite: str, command: str, argv: Sequence[str]) -> int | None:
    """``SUITE COMMAND ... --help`` of an experiment from its command line alone (:func:`command_line`): the
    parser prints its help and exits 0, or refuses a bad option before it as the run would. None when the
    experiment names no command line (its module is imported, as for a run)."""
    line = command_line(suite, command)
    if line is None:
        return None
    from factored_skills.experiments.command_line import parse_args

    parse_args(line.args, argv, f"factored-skills {suite} {command}", line.presets)
    return 0  # pragma: no cover - parse_args exits after printing the help


def resolve(suite: str, command: str) -> Callable[[Sequence[str]], int]:
    """Import and return the function registered for ``suite command``."""
    try:
        target, _ = COMMANDS[(suite, command)]
    except KeyError:
        known = ", ".join(f"'{s} {c}'" for s, c in sorted(COMMANDS))
        raise UsageError(f"unknown command '{suite} {command}' (known: {known})") from None
    return _load(target)


def resolve_spec(suite: str, command: str):
    """The experiment spec registered for ``suite command`` (a :class:`UsageError` for other commands)."""
    try:
        target, _ = COMMANDS[(suite, command)]
    except KeyError:
        known = ", ".join(
            f"'{s} {c}'" for s, c in sorted(COMMANDS) if COMMANDS[(s, c)][0].endswith(":EXPERIMENT")
        )
        raise UsageError(f"unknown experiment '{suite} {command}' (known: {known})") from None
    spec = load(target)
    if callable(spec):
        raise UsageError(f"'{suite} {command}' is a tool, not an experiment")
    return spec


EXIT_BROKEN_PIPE = 128 + 13  # SIGPIPE, as a shell reports it


def _quiet_broken_pipe() -> int:
    """The reader of stdout went away: send what is still buffered nowhere, so exit is silent."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass
    return EXIT_BROKEN_PIPE


def main(argv: Sequence[str] | None = None) -> int:
    in_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _raise_terminated) if in_main_thread else None
    try:
        code = _main(argv)
        sys.stdout.flush()  # a closed pipe shows here, for output still buffered
        return code
    except BrokenPipeError:
        return _quiet_broken_pipe()
    except KeyboardInterrupt as exc:
        if os.environ.get("FACTORED_SKILLS_DEBUG"):
            raise
        print(f"interrupted: {str(exc) or 'Ctrl-C'}", file=sys.stderr)
        return 128 + int(getattr(exc, "signum", signal.SIGINT))
    finally:
        if in_main_thread:
            signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)


def _main(argv: Sequence[str] | None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(_usage())
        return 0 if argv else EXIT_BAD_INPUT
    if argv[0] in ("-V", "--version"):
        from factored_skills import __version__

        print(__version__)
        return 0
    try:
        if argv[0] in TOOLS:
            if {"-h", "--help"} & set(argv[1:]):  # anywhere, as argparse reads it: `tune grid initial --help`
                print(_tool_help(argv[0]))
                return 0
            return int(_load(TOOLS[argv[0]][0])(argv[1:]) or 0)
        suites = {suite for suite, _ in COMMANDS}
        if argv[0] in suites and (len(argv) < 2 or argv[1] in ("-h", "--help")):
            print(_usage(argv[0]))
            return 0 if len(argv) > 1 else EXIT_BAD_INPUT
        if len(argv) < 2:
            raise UsageError(f"'{argv[0]}' needs a command (see factored-skills --help)")
        if (argv[0], argv[1]) in COMMANDS and {"-h", "--help"} & set(argv[2:]):
            answered = _experiment_help(argv[0], argv[1], argv[2:])
            if answered is not None:
                return answered
        command = resolve(argv[0], argv[1])
        return int(command(argv[2:]) or 0)
    except BrokenPipeError:
        raise
    except (ValueError, OSError, KeyError) as exc:
        if os.environ.get("FACTORED_SKILLS_DEBUG"):
            raise
        message = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        print(f"error: {message}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
