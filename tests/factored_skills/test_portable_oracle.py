"""The oracle of the grid's portable reading (the policy truth over the portable inputs) against every φ the
portable options can be made from: never beaten beyond noise (two standard errors over seeds) on small
grid budgets, and its φ holds each option's target."""

from __future__ import annotations

import dataclasses
from itertools import combinations

import numpy as np

from factored_skills.experiments.grid.arguments import GroupingArgs
from factored_skills.experiments.grid.layouts import seed_domains
from factored_skills.experiments.grid.transfer import grid_bed
from factored_skills.experiments.plumbing import rng_factory
from factoring import methods
from factoring.methods import PhiMethod, TestBed, compare
from factoring.portable import effects

ARGS = dataclasses.replace(
    GroupingArgs(),
    train_domains=1,
    test_domains=2,
    episodes=120,
    options="portable",
    mapping="role",
    explore="own",
)
FLAG_ROLES = ("hasKeyA", "doorAOpen", "hasKeyB", "doorBOpen")


class _Flags(PhiMethod):
    """φ = the flags of the given roles and every egocentric variable, for every option: the portable
    reading keeps of it those flags and the option's own target."""

    label = glossary = "given flags"

    def __init__(self, roles: tuple[str, ...]) -> None:
        self.roles, self.name = roles, "+".join(roles) or "target only"

    def sets(self, bed: TestBed, j: int):
        frame = bed.source_frame  # type: ignore[attr-defined]
        named = {role: name for name, role in frame.roles.items()}
        phi = frozenset({named[r] for r in self.roles} | set(frame.egocentric))
        return {option.name: phi for option in bed.source_options}


class _RandomPerOption(PhiMethod):
    """Per option, a random subset of the frame's flags (and every egocentric variable), drawn per seed."""

    label = glossary = "random flags per option"

    def __init__(self, k: int) -> None:
        self.k, self.name = k, f"random flags {k}"

    def sets(self, bed: TestBed, j: int):
        frame = bed.source_frame  # type: ignore[attr-defined]
        flags = sorted(v for v in frame.portable if v not in frame.egocentric)
        rng = bed.draw(0, 100 + self.k)  # type: ignore[misc]
        return {
            o.name: frozenset(rng.choice(flags, size=rng.integers(0, len(flags) + 1), replace=False))
            | set(frame.egocentric)
            for o in bed.source_options
        }


def test_the_portable_oracle_is_never_beaten_beyond_noise():
    others = [methods.method(n) for n in ("hand_frame", "all_variables", "random", "none", "unfactored")]
    others += [
        _Flags(roles) for size in range(len(FLAG_ROLES) + 1) for roles in combinations(FLAG_ROLES, size)
    ]
    others += [_RandomPerOption(k) for k in range(3)]
    totals: dict[str, list[float]] = {}
    for seed in range(5):
        _, _, train, test = seed_domains(ARGS, seed, 5)
        bed = grid_bed(
            ARGS, train, test, "transferred", rng_factory(441, seed), portable=ARGS.portable_setting()
        )
        bed.source_frame = train[0].portable_frame()  # type: ignore[attr-defined]
        oracle = bed.oracle(0)
        frame = bed.source_frame
        for option in bed.source_options:  # the target (the cell of the object the option sets) is kept
            targets = {v for v, flag in frame.egocentric.items() if flag in effects(option)}
            assert targets and targets <= oracle[option.name]
        for name, curves in compare(bed, [methods.method("oracle"), *others]).items():
            totals.setdefault(name, []).append(float(curves.sum(axis=1).mean()))
    oracle_totals = np.array(totals.pop("oracle"))
    for name, values in totals.items():
        difference = oracle_totals - np.array(values)
        noise = 2 * difference.std(ddof=1) / np.sqrt(len(difference))
        assert difference.mean() >= -noise, (
            f"{name} beats the oracle by {-difference.mean():.0f} (2 SE {noise:.0f})"
        )
