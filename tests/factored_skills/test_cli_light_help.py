"""Every ``--help`` of the CLI: exit 0, every option's default and choices named, no numeric stack imported.

The commands are enumerated from the CLI's own registries (:data:`factored_skills.cli.COMMANDS`,
:data:`~factored_skills.cli.TOOLS`), so a command added later is covered without touching this file.
Each help runs in a fresh interpreter, whose ``sys.modules`` is inspected afterwards: a help that imports
NumPy, scikit-learn, PyBullet or Matplotlib takes seconds instead of a fraction of one (the speed itself
is measured by ``benchmarks/cli_help.py``, not here).
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from factored_skills import cli
from factored_skills.experiments.args import choices_of, flag

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ("numpy", "sklearn", "pybullet", "matplotlib")
EXPERIMENTS = sorted(key for key, (target, _) in cli.COMMANDS.items() if target.endswith(":EXPERIMENT"))
COMMAND_LINES = [[suite, command] for suite, command in sorted(cli.COMMANDS)] + [
    [t] for t in sorted(cli.TOOLS)
]
ALL_HELPS = [[], *([suite] for suite in sorted({s for s, _ in cli.COMMANDS})), *COMMAND_LINES]

PROBE = """
import contextlib, io, json, sys
from factored_skills.cli import main
out = io.StringIO()
with contextlib.redirect_stdout(out):
    try:
        code = main(sys.argv[1:] + ["--help"])
    except SystemExit as exc:
        code = exc.code
print(json.dumps({"code": code, "help": out.getvalue(), "modules": sorted(sys.modules)}))
"""


def help_of(words: list[str]) -> dict:
    """``factored-skills WORDS --help`` in a fresh interpreter: exit code, the help, the modules loaded."""
    done = subprocess.run(
        [sys.executable, "-c", PROBE, *words],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(ROOT), "COLUMNS": "100"},
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


def option_blocks(text: str) -> dict[str, str]:
    """``--flag`` -> its whole entry in the help (the flag's line and the lines of its description)."""
    blocks: dict[str, str] = {}
    current = None
    for line in text.splitlines():
        match = re.match(r"^  (-\w, )?(--[\w-]+)", line)
        if match:
            current = match.group(2)
            blocks[current] = line
        elif current and line.startswith("      "):
            blocks[current] += " " + line.strip()
        else:
            current = None
    return blocks


def optional_flags_with_values(text: str) -> list[str]:
    """The flags the usage line shows in brackets (not required) followed by a value."""
    usage = text.split("\n\n")[0]
    return re.findall(r"\[(--[\w-]+) [^\]]+\]", usage)


@pytest.mark.parametrize("words", ALL_HELPS, ids=lambda words: " ".join(words) or "factored-skills")
def test_help_exits_0_and_imports_no_numeric_stack(words) -> None:
    answer = help_of(words)
    assert answer["code"] == 0
    assert answer["help"].startswith("usage: factored-skills"), answer["help"][:200]
    loaded = [name for name in HEAVY if name in answer["modules"]]
    assert not loaded, f"`factored-skills {' '.join(words)} --help` imports {loaded}"


@pytest.mark.parametrize("words", COMMAND_LINES, ids=" ".join)
def test_every_optional_setting_names_its_default(words) -> None:
    text = help_of(words)["help"]
    blocks = option_blocks(text)
    flags = optional_flags_with_values(text)
    assert flags or words in (["report"], ["tune"]), text  # a folder and a switch; tune: required only
    for name in flags:
        assert "default" in blocks[name], f"{' '.join(words)} {name}: no default in {blocks[name]!r}"


@pytest.mark.parametrize("key", EXPERIMENTS, ids=" ".join)
def test_experiment_help_names_every_setting_with_its_choices(key) -> None:
    """Every field of the arguments is a flag whose help names its default, and its choices where it has any."""
    line = cli.command_line(*key)
    blocks = option_blocks(help_of(list(key))["help"])
    for field in dataclasses.fields(line.args):
        block = blocks[flag(field.name)]
        assert "default:" in block, block
    for field, allowed in choices_of(line.args).items():
        assert "choices: " + ", ".join(allowed) in blocks[flag(field)], blocks[flag(field)]
    assert "(default: " + next(iter(line.presets)) + ")" in blocks["--preset"]


@pytest.mark.parametrize("key", EXPERIMENTS, ids=" ".join)
def test_the_help_is_the_parser_the_experiment_runs_with(key) -> None:
    """The light command line ``--help`` prints from is the experiment's own arguments and presets."""
    line = cli.command_line(*key)
    assert line is not None, f"{key}: name its CommandLine in {cli.COMMAND_LINE_MODULE.format(suite=key[0])}"
    spec = cli.resolve_spec(*key)
    assert line.args is spec.args
    assert dict(line.presets) == dict(spec.presets)


def test_the_light_choices_equal_their_sources() -> None:
    from factored_skills.experiments import choices
    from factoring import portable
    from kitchen_sim.tasks import TASKS
    from minigrid_like import options
    from scenes.kitchen_dataset import CURRENT_VERSION, DATA_ROOT

    assert choices.DOOR_INITIATIONS == options.DOOR_INITIATIONS
    assert choices.INITIATIONS == portable.INITIATIONS
    assert choices.MAPPINGS == portable.MAPPINGS
    assert choices.KITCHEN_TASKS_FILE == DATA_ROOT / CURRENT_VERSION / "tasks.json"
    assert choices.KITCHEN_TASKS == tuple(TASKS)


def test_help_anywhere_on_a_tool_line_is_the_tools_help() -> None:
    answer = help_of(["tune", "grid", "initial"])
    assert answer["code"] == 0 and answer["help"].startswith("usage: factored-skills tune")
    assert not [name for name in HEAVY if name in answer["modules"]]


def test_a_bad_option_before_help_is_refused_as_in_a_run() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "factored_skills", "grid", "initial", "--seeds", "x", "--help"],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    assert done.returncode == 2
    assert done.stderr.startswith("error: factored-skills grid initial: argument --seeds: invalid int value")
