"""The README stays a short front page: its length, its two quick-start commands (the test command is the
one `.ci/run` runs), links that lead to files that exist, and no work-history wording in it or the docs."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
MAIN_JOB = "pip install -e . && factored-skills kitchen run --preset quick --out results/kitchen"
TEST_COMMAND = 'pip install -e ".[test]" && python -m pytest -q -n 2'


def test_the_readme_is_at_most_250_lines():
    assert len(README.read_text(encoding="utf-8").splitlines()) <= 250


def test_the_quick_start_commands_and_ci_agree():
    lines = README.read_text(encoding="utf-8").splitlines()
    assert MAIN_JOB in lines and TEST_COMMAND in lines
    assert TEST_COMMAND in (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()


def test_every_relative_link_of_the_readme_exists():
    text = README.read_text(encoding="utf-8")
    for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
        if "://" not in target:
            assert (ROOT / target).exists(), f"README links to {target}, which does not exist"


HISTORY = re.compile(r"\bissues? ?#?\d+|\bthis round\b|\bthis session\b|\blast stop\b|issue tracker", re.I)


@pytest.mark.parametrize("page", [README, *sorted((ROOT / "docs").rglob("*.md"))], ids=lambda p: p.name)
def test_no_page_speaks_of_work_history(page):
    found = HISTORY.findall(page.read_text(encoding="utf-8"))
    assert not found, f"{page.relative_to(ROOT)}: {found}"
