"""Primary findings: the claims an experiment declares before it runs, and the Holm correction over them.

Each experiment's spec (:class:`~factored_skills.experiments.spec.Experiment`) lists its
:class:`Primary` findings: the dissertation's claim, the *primary reading* it is judged on (the preset, the
settings beside it, hence the seeds and the test layouts), the test, and the margin where the claim is an
equivalence. :func:`declare` then labels the findings of a finished run in ``summary.json``:

- a declared finding of a run made at its primary reading is ``role: "primary"``; every other finding —
  an undeclared one, or a declared one in a run at another reading (another preset, a reading of
  ``reproduce``, a changed flag) — is ``role: "exploratory"``, and says why;
- the declared findings of a run form one family: each gets ``p_value`` (its raw one-sided p-value; a
  finding of several claims that must all hold takes the largest, :func:`factoring.statistics.finding_p_value`)
  and ``p_holm`` (Holm-adjusted over the family, :func:`factoring.statistics.holm`); its ``reproduced`` and
  ``verdict`` are decided on ``p_holm`` ≤ 2.5 % (the interval's verdict stays as ``verdict_unadjusted``).

Test layouts are the second level of every finding. They are *fixed and stated*: each seed draws its own
test layouts from the suite's fixed held-out pool (named in the manifest), so a seed's score already
averages over a random draw of layouts and the t interval over seeds carries the between-layout variance;
the claim is about that pool, not about layouts in general. A run given layout files uses the same
layouts for every seed: its findings are about those files only, and say so (``test_layouts``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from factored_skills.experiments.args import config_of
from factoring.statistics import ONE_SIDED_LEVEL, TOO_FEW_SEEDS, finding_p_value, holm, verdict_of

__all__ = ["Primary", "declare", "learned_vs_hand_frame", "primary_args", "primary_lines"]


@dataclass(frozen=True)
class Primary:
    """One finding declared before the run: what is claimed, on which reading, by which test."""

    name: str
    """Its key in ``summary.json``'s ``findings``."""
    claim: str
    """The dissertation's claim, in words."""
    test: str
    """The test: which paired differences, one-sided or equivalence."""
    preset: str = "paper"
    """The preset of the primary reading."""
    reading: Mapping[str, Any] = field(default_factory=dict)
    """Settings of the primary reading beside the preset (empty: the preset as it is)."""
    margin: str | None = None
    """The equivalence margin, for claims that something does not change."""
    parts: tuple[str, ...] = ()
    """The claims inside the finding that make it up, as ``/``-separated paths (``unfactored/falls``), all
    of which must hold; empty: every claim inside it (or its own p-value)."""

    def key(self, args: Any) -> str:
        """Its key for this run: ``{n}`` in ``name`` stands for the run's number of training tasks."""
        return self.name.format(n=getattr(args, "n_train", ""))

    def missing(self, finding: Mapping[str, Any]) -> list[str]:
        """The declared :attr:`parts` that ``finding`` does not hold (a report that drifted from its
        declaration: then the finding cannot be judged)."""
        return [path for path in self.parts if _part(finding, path) is None]

    def p_value(self, finding: Mapping[str, Any]) -> float:
        """The finding's one p-value: the largest of its parts' (intersection-union), NaN if one is missing."""
        if not self.parts:
            return finding_p_value(finding)
        entries = [_part(finding, path) for path in self.parts]
        values = [finding_p_value(entry) if entry is not None else float("nan") for entry in entries]
        return max(values) if not any(v != v for v in values) else float("nan")


def _part(finding: Mapping[str, Any], path: str) -> Mapping[str, Any] | None:
    """The claim at ``path`` (``/``-separated keys) inside ``finding``, or None where it has none."""
    entry: Any = finding
    for step in path.split("/"):
        entry = entry.get(step) if isinstance(entry, Mapping) else None
    return entry if isinstance(entry, Mapping) else None


def learned_vs_hand_frame(reading: Mapping[str, Any] | None = None) -> Primary:
    """The finding every experiment with a hand-given agent space declares (the portable frame of the grid's
    portable options, the kitchen's class-level variables; :mod:`factoring.agent_space`): learning φ adds
    to what the frame hands the options. ``reading``: the settings that give the experiment its frame,
    where its primary reading is not already one that has it."""
    return Primary(
        "learned_phi_vs_hand_frame",
        "the learned phi beats the hand-given agent space used as phi without learning (Konidaris & Barto's"
        " portable options: is the transfer the frame's or the learned phi's?)",
        "one-sided paired t over seeds, after 1 task and after the last, in every setting:"
        " AUC learned - AUC hand_frame > 0",
        reading=dict(reading or {}),
    )


def primary_args(
    args_type: type,
    presets: Mapping[str, Mapping[str, Any]],
    primary: Primary,
    chosen: Mapping[str, Any] | None = None,
) -> Any:
    """The arguments of ``primary``'s reading: the command's defaults, its preset, the settings chosen on
    validation layouts (``chosen``, the experiment's), then the finding's own settings."""
    return dataclasses.replace(
        args_type(), **{**presets[primary.preset], **(chosen or {}), **primary.reading}
    )


def _departures(args: Any, wanted: Any) -> dict[str, Any]:
    """The settings where ``args`` differs from the primary reading ``wanted`` (``out`` aside)."""
    ours, theirs = config_of(args), config_of(wanted)
    differ = sorted(k for k in set(ours) | set(theirs) if ours.get(k) != theirs.get(k))
    return {k: getattr(args, k, ours.get(k)) for k in differ}  # the run's value, recorded or not


def _count(args: Any) -> Any:
    """How many test layouts each seed evaluates (grid ``test_domains``, kitchen ``test_layouts``)."""
    return getattr(args, "test_domains", getattr(args, "test_layouts", None))


def _test_layouts(args: Any) -> str:
    """The second level as this run has it: layouts drawn per seed from the pool, or fixed files."""
    given = [name for name in ("test_domains", "test_layouts") if isinstance(getattr(args, name, 0), str)]
    if given:
        return f"fixed: the layout files of --{given[0].replace('_', '-')}, the same for every seed (claims about them only)"
    return "each seed draws its own from the suite's fixed held-out pool (named in the manifest); claims are about that pool"


def declare(
    primary: Sequence[Primary],
    args: Any,
    presets: Mapping[str, Mapping[str, Any]],
    findings: Mapping[str, Any],
    chosen: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """``findings`` with every finding labelled primary or exploratory and the declared ones Holm-adjusted.

    A declared finding missing from ``findings`` (a control that did not run) is left out of the family.
    Entries without a verdict (notes, the rule, ratios) are kept as they are.
    """
    out = dict(findings)
    family = [p for p in primary if isinstance(out.get(p.key(args)), Mapping)]
    raw_p = [p.p_value(out[p.key(args)]) for p in family]
    adjusted = holm(raw_p)
    for p, p_raw, p_holm in zip(family, raw_p, adjusted):
        wanted = primary_args(type(args), presets, p, chosen)
        departs = _departures(args, wanted)
        entry = dict(out[p.key(args)])
        raw = verdict_of(entry, getattr(args, "seeds", None))
        holds = bool(p_holm <= ONE_SIDED_LEVEL and raw != TOO_FEW_SEEDS)
        entry.update(
            role="primary" if not departs else "exploratory",
            declared={
                "claim": p.claim,
                "test": p.test,
                "preset": p.preset,
                "reading": {**(chosen or {}), **p.reading},
                "seeds": getattr(wanted, "seeds", None),
                "test_layouts_per_seed": _count(wanted),
            }
            | ({"margin": p.margin} if p.margin else {})
            | ({"parts": list(p.parts)} if p.parts else {}),
            test_layouts=_test_layouts(args),
            p_value=p_raw,
            p_holm=p_holm,
            family=len(family),
            reproduced_unadjusted=bool(entry.get("reproduced")),
            verdict_unadjusted=raw,
            reproduced=holds,
            verdict=TOO_FEW_SEEDS if raw == TOO_FEW_SEEDS else ("yes" if holds else "no"),
        )
        gone = p.missing(out[p.key(args)])
        if gone:  # said, not left to read as a plain "no"
            entry["missing_parts"] = gone
        if departs:
            entry["why_exploratory"] = (
                "declared primary, but this run is not its primary reading: "
                + ", ".join(f"{k}={v}" for k, v in departs.items())
            )
        out[p.key(args)] = entry
    declared = {p.key(args) for p in family}
    for name, value in findings.items():
        if name not in declared and isinstance(value, Mapping) and "reproduced" in value:
            out[name] = {**value, "role": "exploratory", "why_exploratory": "not declared before the run"}
    return out


def primary_lines(findings: Mapping[str, Any]) -> list[str]:
    """The printed block of the declared findings: raw and Holm-adjusted p, the verdict from the adjusted."""
    declared = {k: v for k, v in findings.items() if isinstance(v, Mapping) and "p_holm" in v}
    if not declared:
        return []
    size = next(iter(declared.values()))["family"]
    lines = ["", f"declared findings (Holm over {size}; the verdict is the adjusted one's):"]
    for name, entry in declared.items():
        lines.append(
            f"  {name} [{entry['role']}]: reproduced? {entry['verdict']} "
            f"(p = {entry['p_value']:.3g}, Holm p = {entry['p_holm']:.3g}; unadjusted: {entry['verdict_unadjusted']})"
            + (
                f"; cannot be judged, parts missing: {', '.join(entry['missing_parts'])}"
                if "missing_parts" in entry
                else ""
            )
        )
    return lines
