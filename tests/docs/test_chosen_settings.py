"""The chosen-settings table of the docs against the code: the commands' actual defaults, the settings each
experiment's spec says were chosen on validation (``Experiment.chosen``) and ``reproduce``'s readings.

A row whose default is not the validation choice must say so ("default, not the validation choice") and
the choice must run in ``reproduce`` (the spec's ``chosen`` for the command as it is, a reading for a
command with flags); a row whose default is the choice must not say so. The defaults are read from the
code, so the table must follow when a default changes.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from factored_skills.cli import resolve_spec
from factored_skills.experiments.command_line import parse_args
from factored_skills.reproduce import READINGS

PAGE = Path(__file__).resolve().parents[2] / "docs" / "experiments" / "results.md"
NOT_CHOSEN = "default, not the validation choice"


def _value(text: str) -> str:
    """A cell's value: its first word, without Markdown (``**`cmi`**`` -> ``cmi``)."""
    return text.replace("*", "").replace("`", "").strip().split(":")[0].split(" (")[0].split()[0]


def _shown(value: object) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    return f"{value:g}" if isinstance(value, float) else str(value)


def _rows() -> list[dict]:
    lines = PAGE.read_text(encoding="utf-8").splitlines()
    start = lines.index(
        "| command | setting | dissertation | chosen on validation layouts | the command's default |"
    )
    rows = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        cells = [cell.strip() for cell in line.strip().strip("|").split("|")]
        chosen = re.search(r"\*\*(.+?)\*\*", cells[3])
        assert chosen, f"no chosen value in bold: {line}"
        for command in re.findall(r"`([^`]+)`", cells[0]):
            suite, name, *flags = command.split()
            rows.append(
                {
                    "suite": suite,
                    "command": name,
                    "flags": flags,
                    "setting": re.search(r"`([^`]+)`", cells[1]).group(1),
                    "chosen": _value(chosen.group(1)),
                    "default": _value(cells[4]),
                    "says_not_chosen": NOT_CHOSEN in cells[4],
                }
            )
    return rows


ROWS = _rows()


def test_the_table_has_rows():
    assert len(ROWS) >= 10 and {r["suite"] for r in ROWS} == {"grid", "kitchen"}


@pytest.mark.parametrize("row", ROWS, ids=lambda r: f"{r['suite']}-{r['command']}-{r['setting']}")
def test_each_row_states_the_actual_default_and_whether_it_is_the_choice(row):
    spec = resolve_spec(row["suite"], row["command"])
    args, _ = parse_args(spec.args, ["--preset", "paper", *row["flags"]], "test", spec.presets)
    default = _shown(getattr(args, row["setting"]))
    assert row["default"] == default, f"the table says the default is {row['default']}, the code {default}"
    assert row["says_not_chosen"] == (default != row["chosen"])
    if default == row["chosen"]:
        return
    if not row["flags"]:  # the command as it is: the spec names the choice, reproduce runs it
        assert _shown(spec.chosen.get(row["setting"])) == row["chosen"]
    else:  # a command with flags: a reading of reproduce carries the flags and the choice
        plain, _ = parse_args(spec.args, ["--preset", "paper"], "test", spec.presets)
        flagged = {k: getattr(args, k) for k in vars(args) if getattr(args, k) != getattr(plain, k)}
        assert any(
            all(reading.get(k) == v for k, v in flagged.items() if k != row["setting"])
            and _shown(reading.get(row["setting"])) == row["chosen"]
            for reading in READINGS.get((row["suite"], row["command"]), ())
        ), f"no reproduce reading runs {row}"


@pytest.mark.parametrize("suite,command", sorted({(r["suite"], r["command"]) for r in ROWS}))
def test_every_choice_a_spec_names_is_in_the_table(suite, command):
    spec = resolve_spec(suite, command)
    rows = {
        r["setting"]: r for r in ROWS if (r["suite"], r["command"]) == (suite, command) and not r["flags"]
    }
    for setting, value in spec.chosen.items():
        assert setting in rows and rows[setting]["chosen"] == _shown(value), f"{suite} {command}: {setting}"
