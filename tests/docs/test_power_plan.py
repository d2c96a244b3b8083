"""The power plan of the documentation agrees with the power computation and with the presets.

`docs/experiments/results.md` has one row per declared (primary) finding of every experiment: the pilot
it was planned from, the smallest observed effect of its claims, the seeds that give 80 % power at it and
at 0.5 sd (each claim tested at 2.5 % / the experiment's number of declared findings, Holm's strictest
step), the planned count (at the observed effect where the pilot shows one on the claimed side, else at
0.5 sd) and the paper preset's seeds, which either meet the plan or say that the plan was not afforded.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from factored_skills.cli import resolve_spec
from factored_skills.experiments.command_line import parse_args
from factored_skills.power import seeds_needed
from factored_skills.reproduce import EXPERIMENTS
from factoring.statistics import ONE_SIDED_LEVEL

PAGE = Path(__file__).resolve().parents[2] / "docs" / "experiments" / "results.md"
HEADER = "| experiment | declared finding | pilot (seeds) |"


def _rows() -> list[list[str]]:
    lines = PAGE.read_text(encoding="utf-8").split("\n")
    start = next(i for i, line in enumerate(lines) if line.strip().startswith(HEADER))
    rows = []
    for line in lines[start + 2 :]:
        if not line.strip().startswith("|"):
            break
        rows.append([cell.strip().strip("`") for cell in line.strip().strip("|").split("|")])
    return rows


def _number(cell: str) -> int | None:
    found = re.match(r"\d+", cell)
    return int(found.group(0)) if found else None


ROWS = _rows()


def _paper(suite: str, command: str):
    spec = resolve_spec(suite, command)
    args, _ = parse_args(spec.args, ["--preset", "paper"], "test", spec.presets)
    return spec, args


@pytest.mark.parametrize(("suite", "command"), EXPERIMENTS)
def test_every_declared_finding_has_its_row_and_the_preset_its_seeds(suite, command):
    spec, args = _paper(suite, command)
    mine = [row for row in ROWS if row[0] == f"{suite} {command}"]
    assert sorted(row[1] for row in mine) == sorted(p.key(args) for p in spec.primary)
    level = ONE_SIDED_LEVEL / len(spec.primary)
    for row in mine:
        _, finding, _, effect, at_effect, at_half, planned, preset = row
        observed = float(effect.replace("−", "-")) if re.fullmatch(r"[−-]?[\d.]+", effect) else None
        wanted = seeds_needed(observed, 0.8, level) if observed is not None and observed > 0 else None
        assert _number(at_effect) == wanted, f"{finding}: seeds at the observed effect {effect}"
        equivalence = at_half.startswith("equivalence")
        assert equivalence or _number(at_half) == seeds_needed(0.5, 0.8, level), finding
        plan = wanted if wanted is not None else None if equivalence else seeds_needed(0.5, 0.8, level)
        assert _number(planned) == plan, f"{finding}: planned"
        assert _number(preset) == args.seeds, f"{finding}: the paper preset runs {args.seeds} seeds"
        short = plan is not None and args.seeds < plan
        assert ("not afforded" in preset) == short, f"{finding}: {preset!r} against the plan {plan}"
