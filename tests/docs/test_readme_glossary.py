"""The README's table of compared methods is the registry's glossary, word for word, one row per method."""

from __future__ import annotations

import re
from pathlib import Path

from factoring import methods

README = Path(__file__).resolve().parents[2] / "README.md"


def test_the_readme_defines_every_compared_method_in_the_registrys_words():
    section = (
        README.read_text(encoding="utf-8").split("## What the results compare", 1)[1].split("\n## ", 1)[0]
    )
    rows = dict(re.findall(r"^\| `([a-z_]+)` \| (.+) \|$", section, flags=re.M))
    assert rows == methods.glossary()


def test_the_readme_defines_both_truths_of_phi():
    section = (
        README.read_text(encoding="utf-8").split("## What the results compare", 1)[1].split("\n## ", 1)[0]
    )
    assert "**I/β truth**" in section and "**policy truth**" in section
