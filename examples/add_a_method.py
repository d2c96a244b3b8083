"""Add a method to every transfer experiment from a script of your own: a control of φ with no variables.

A method is one class (:mod:`factoring.methods`): a name (its key in ``summary.json``), a plot label, a
one-sentence glossary entry, and the options it tests. A φ method only says what φ is; the experiment
applies it to the options the same way it applies the learned φ. ``register`` adds it to the registry
every experiment reads, so the run below evaluates it beside the learned φ and the built-in methods, and
its row appears in the tables, figures, findings' inputs and the result readme.

    python examples/add_a_method.py --out results/with-empty-phi
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from factored_skills.cli import main
from factoring.methods import PhiMethod, TestBed, register


class EmptyPhi(PhiMethod):
    """φ(o) = ∅ for every option: what loosening initiation and termination is worth with no variables."""

    name = "empty_phi"
    label = "empty phi"
    glossary = "φ = no variable, for every option: initiation and termination hold everywhere."

    def sets(self, bed: TestBed, j: int) -> dict[str, frozenset[str]]:
        return {option: frozenset() for option in bed.oracle(j)}  # the options the truth knows


def run(out: Path, episodes: int) -> dict:
    register(EmptyPhi())
    flags = ["--seeds", "2", "--train-domains", "2", "--test-domains", "1", "--episodes", str(episodes)]
    code = main(["grid", "initial", *flags, "--workers", "1", "--quiet", "--out", str(out)])
    if code != 0:
        raise SystemExit(code)
    return json.loads((out / "summary.json").read_text())


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("results/with-empty-phi"))
    parser.add_argument("--episodes", type=int, default=50)
    args = parser.parse_args()
    summary = run(args.out, args.episodes)
    for method in ("factored", "empty_phi", "random_matched", "oracle", "none"):
        total = summary["methods"][method]["2"]["total_reward"]["mean"]
        print(f"{method:>15}: total reward after 2 tasks {total:,.0f}")
    print("glossary:", summary["readme"]["methods"].split("empty_phi = ")[1].split(";")[0])
