"""The command lines of the tools (`report`, `reproduce`), built in one place from the standard library
only: the tools parse with them, and ``factored-skills TOOL --help`` prints them without importing the
experiments (an answer in well under a second)."""

from __future__ import annotations

from argparse import ArgumentDefaultsHelpFormatter
from pathlib import Path

from factored_skills.parsing import Parser

__all__ = ["DOCS", "DOCS_DEFAULT", "TOOL_DESCRIPTIONS", "power_parser", "report_parser", "reproduce_parser"]

DOCS = Path(__file__).resolve().parents[1] / "docs"
"""The documentation folder whose pages hold the reproduce blocks: ``reproduce --readme``'s default."""

DOCS_DEFAULT = "the repository's docs folder"
"""``--readme``'s default as ``--help`` shows it (the same on every machine); it stands for :data:`DOCS`."""

#: First line of each tool's help.
TOOL_DESCRIPTIONS = {
    "report": "rebuild a sweep's tables and plots from its result store, running nothing",
    "tune": "choose an experiment's settings on the validation layouts, trying every combination of --grid",
    "reproduce": "every experiment, one Markdown report",
    "power": "seeds each finding of a finished run needs for a given power, from its per-seed differences",
}


def _parser(tool: str) -> Parser:
    """An empty parser for ``tool``, its defaults shown in ``--help``."""
    return Parser(
        prog=f"factored-skills {tool}",
        description=TOOL_DESCRIPTIONS[tool],
        formatter_class=ArgumentDefaultsHelpFormatter,
    )


def report_parser() -> Parser:
    parser = _parser("report")
    parser.add_argument("out", help="the --out folder of a run (holds manifest.json and units/)")
    parser.add_argument(
        "--quiet", action="store_true", help="no summary: only errors and the list of files written"
    )
    return parser


def power_parser() -> Parser:
    parser = _parser("power")
    parser.add_argument(
        "out", type=Path, help="the --out folder of a finished run (summary.json, curves.npz)"
    )
    parser.add_argument("--effect", type=float, default=0.5, help="the effect to power for, in sd of d")
    parser.add_argument(
        "--difference", type=float, default=None, help="the effect in reward units instead of --effect"
    )
    parser.add_argument("--power", type=float, default=0.8, help="the power wanted")
    return parser


def _switch(parser: Parser, flag: str, default: str, help: str) -> None:
    """A ``true``/``false`` setting (kept as the string: the reproduce plans compare it so)."""
    parser.add_argument(flag, choices=["true", "false"], default=default, help=help)


def reproduce_parser() -> Parser:
    parser = _parser("reproduce")
    parser.add_argument("--preset", choices=["quick", "paper"], default="quick", help="how long the runs are")
    parser.add_argument("--out", default="results/reproduce", help="output folder (one subfolder per run)")
    parser.add_argument(
        "--only", default="", help="comma-separated experiments to run, e.g. 'grid-initial,kitchen-run'"
    )
    _switch(parser, "--dissertation", "true", "also run the dissertation's settings")
    _switch(parser, "--readings", "true", "also run every other reading (READINGS)")
    _switch(
        parser,
        "--tuning",
        "false",
        "also run every documented tune command (reproduce_tuning.TUNING: hours at their budgets)",
    )
    _switch(
        parser,
        "--documented",
        "false",
        "also run every command a documentation table outside the experiments' blocks names "
        "(reproduce_documented.DOCUMENTED: hours at their budgets)",
    )
    parser.add_argument(
        "--readme",
        default=DOCS_DEFAULT,
        metavar="PATH",
        help="Markdown file, or folder of pages, whose reproduce blocks the report is compared with",
    )
    parser.add_argument("--workers", default=None, help="local worker processes (default: one per core)")
    parser.add_argument("--ray", default=None, metavar="ADDRESS", help="run on this Ray cluster")
    parser.add_argument("--resume", action="store_true", help="finish the runs already started in --out")
    parser.add_argument(
        "--quiet", action="store_true", help="no progress or summaries: each experiment runs with --quiet"
    )
    parser.add_argument(
        "--paste-into",
        default=None,
        nargs="+",
        metavar="PATH",
        help="after the report, replace the reproduce blocks of each file, or of every *.md page under each "
        "folder (e.g. docs), by the report's",
    )
    return parser
