"""docs/cli.md is what the command-line parsers print now (regenerate with ``python docs/gen_cli.py``)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def load_generator():
    spec = importlib.util.spec_from_file_location("gen_cli", ROOT / "docs" / "gen_cli.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_cli_reference_is_up_to_date():
    gen = load_generator()
    page = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")
    assert page == gen.render(), "docs/cli.md is out of date: run `python docs/gen_cli.py` and commit it"


def test_the_cli_reference_has_every_command():
    from factored_skills.cli import COMMANDS, TOOLS

    page = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")
    for suite, command in COMMANDS:
        assert f"## `factored-skills {suite} {command}`" in page
        assert f"usage: factored-skills {suite} {command}" in page
    for name in TOOLS:
        assert f"## `factored-skills {name}`" in page
