"""`factored-skills power DIR`: how many seeds each finding of a finished run needs, by the rule's own test.

The rule (:mod:`factoring.statistics`) decides a claim "a > b" by the one-sided paired t test at level
2.5 % on the per-seed differences ``d = a - b``. Its power at ``n`` seeds for a true standardised effect
``e = mean(d) / sd(d)`` is exact: ``P(T > t(0.975, n - 1))`` with ``T`` noncentral t, ``n - 1`` degrees of
freedom and noncentrality ``e · √n`` (``scipy.stats.nct``). For each finding this command prints the
per-seed sd of the difference, the observed effect, the power at the run's seed count, and the smallest
number of seeds giving ``--power`` (default 80 %) at (a) the observed effect and (b) ``--effect`` (in sd
units; ``--difference`` gives it in reward units instead, divided by each finding's observed sd). No
count is below the rule's minimum of 5 seeds (:data:`factoring.statistics.MIN_SEEDS`).

The per-seed differences are read back from ``curves.npz``: a finding's claim in ``summary.json`` keeps
only its mean difference, so every per-seed total reward the curves give (an array summed over its
episodes: ``none`` for ``(seeds, episodes)``, ``factored[:, j]`` for column ``j`` of ``(seeds, columns,
episodes)`` — training task ``j + 1``, or the ``j``-th N — and ``factored[:, mean]``, the mean of those
totals over columns) is paired with every other, and a claim is matched to the pair whose mean per-seed
difference equals its recorded ``difference`` (same seed count). Claims matching no pair (a difference of
asymptotic performance, say) or several pairs of different spread are listed as not recovered. Equivalence
claims ("holds", with a ``margin``) get their sd but no power (two one-sided tests: not computed here).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from factored_skills.parsing import UsageError
from factored_skills.tool_parsers import power_parser
from factoring.statistics import MIN_SEEDS, ONE_SIDED_LEVEL

__all__ = [
    "MAX_SEEDS",
    "Recovered",
    "candidates",
    "claims",
    "main",
    "power",
    "primary_plan",
    "recover",
    "seeds_needed",
]

MAX_SEEDS = 1_000_000
"""The search for a seed count stops here (reported as more than this)."""

_NOT_TOTALS = ("seeds", "n_values", "curves_readme")


def power(effect: float, n: int, level: float = ONE_SIDED_LEVEL) -> float:
    """Exact power of the one-sided one-sample t test at ``level`` with ``n`` values, true effect ``effect``
    (mean over sd, on the claimed side); 0 below 2 values."""
    if n < 2:
        return 0.0
    df = n - 1
    return float(stats.nct.sf(stats.t.ppf(1.0 - level, df), df, effect * math.sqrt(n)))


def seeds_needed(effect: float, target: float = 0.8, level: float = ONE_SIDED_LEVEL) -> int | None:
    """The fewest seeds (at least :data:`MIN_SEEDS`) whose power at ``effect`` reaches ``target``; None when
    no count up to :data:`MAX_SEEDS` does (an effect of 0 or on the other side never does)."""
    if not effect > 0 or not math.isfinite(effect):
        return MIN_SEEDS if effect == math.inf else None
    low, high = MIN_SEEDS, MIN_SEEDS
    while power(effect, high, level) < target:  # power rises with n for a positive effect
        if high >= MAX_SEEDS:
            return None
        low, high = high + 1, min(2 * high, MAX_SEEDS)
    while low < high:
        middle = (low + high) // 2
        if power(effect, middle, level) >= target:
            high = middle
        else:
            low = middle + 1
    return high


def candidates(curves: Mapping[str, np.ndarray], n_seeds: int) -> dict[str, np.ndarray]:
    """Every per-seed total reward the curves give, by label (see the module docstring)."""
    found: dict[str, np.ndarray] = {}
    for name, array in curves.items():
        if (
            name in _NOT_TOTALS
            or array.dtype.kind not in "fiu"
            or array.ndim < 2
            or array.shape[0] != n_seeds
        ):
            continue
        totals = np.asarray(array, dtype=np.float64).sum(axis=-1)
        if totals.ndim == 1:
            found[name] = totals
        elif totals.ndim == 2:
            for j in range(totals.shape[1]):
                found[f"{name}[:, {j}]"] = totals[:, j]
            found[f"{name}[:, mean]"] = totals.mean(axis=1)
    return found


def _listed(finding: Mapping[str, Any], where: str, seeds: int) -> Iterator[tuple[str, Mapping[str, Any]]]:
    """The claims a finding keeps as a value (or one per number of tasks) beside ``<stem>_ci95`` (the
    kitchen's ``auc_gain_over_none`` / ``auc_gain_ci95``), as claims "a > b" of ``seeds`` seeds."""
    for key, intervals in finding.items():
        if not key.endswith("_ci95") or key == "ci95":
            continue
        stem = key[: -len("_ci95")]
        partner = next(
            (k for k in finding if k.startswith(stem) and k != key and not k.endswith("_ci95")), None
        )
        if partner is None:
            continue
        means = finding[partner]
        many = isinstance(means, list)
        for j, (mean, ci) in enumerate(zip(means, intervals) if many else [(means, intervals)]):
            if isinstance(mean, int | float) and not isinstance(mean, bool):
                label = f"{where}/{partner}[{j}]" if many else f"{where}/{partner}"
                yield label, {"difference": mean, "ci95": ci, "seeds": seeds, "claim": f"{partner} > 0"}


def claims(
    findings: Mapping[str, Any], path: str = "", seeds: int | None = None
) -> Iterator[tuple[str, Mapping[str, Any]]]:
    """Every claim (a mapping with ``difference``, ``ci95`` and ``seeds``) inside ``findings``, by path; with
    ``seeds`` (the run's), also the claims kept as ``<stem>_ci95`` beside their values."""
    for key, value in findings.items():
        if not isinstance(value, Mapping):
            continue
        where = f"{path}/{key}" if path else str(key)
        if "difference" in value and "ci95" in value and "seeds" in value:
            yield where, value
        elif seeds is not None:
            yield from _listed(value, where, seeds)
        yield from claims(value, where, seeds)


def _direction(claim: Mapping[str, Any]) -> str | None:
    text = str(claim.get("claim", ""))
    if "margin" in claim:
        return None
    return "less" if "<" in text and ">" not in text else "greater"


class Recovered:
    """One claim whose per-seed differences were read back: ``d = totals[a] - totals[b]``."""

    def __init__(self, path: str, claim: Mapping[str, Any], a: str, b: str, d: np.ndarray):
        self.path, self.claim, self.a, self.b, self.d = path, claim, a, b, d
        self.alternatives: list[str] = []
        """Other pairs with the same mean difference and sd (methods with identical per-seed totals)."""
        self.direction = _direction(claim)
        self.sd = float(d.std(ddof=1)) if d.size > 1 else math.nan
        mean = float(d.mean())
        signed = mean if self.direction != "less" else -mean
        self.effect = signed / self.sd if self.sd > 0 else (math.inf if signed > 0 else math.nan)


def recover(
    findings: Mapping[str, Any], curves: Mapping[str, np.ndarray]
) -> tuple[list[Recovered], list[tuple[str, str]]]:
    """The claims matched to a pair of per-seed totals, and the others with why they were not."""
    seeds = curves.get("seeds")
    n_seeds = (
        int(np.asarray(seeds).size)
        if seeds is not None
        else next((int(a.shape[0]) for k, a in curves.items() if k not in _NOT_TOTALS and a.ndim >= 2), 0)
    )
    totals = candidates(curves, n_seeds)
    pairs = [(a, b, totals[a] - totals[b]) for a in totals for b in totals if a != b]
    means = np.array([d.mean() for _, _, d in pairs]) if pairs else np.zeros(0)
    matched: list[Recovered] = []
    missed: list[tuple[str, str]] = []
    for path, claim in claims(findings, seeds=n_seeds):
        if "threshold" in claim:  # a gap closed: d = (a - b) - t (c - b), over triples of totals
            pairs_now = _gap_pairs(totals, float(claim["threshold"]))
            found = _match(path, claim, pairs_now, n_seeds, missed)
            if found is not None:
                matched.append(found)
            continue
        found = _match(path, claim, (pairs, means), n_seeds, missed)
        if found is not None:
            matched.append(found)
    return matched, missed


def _gap_pairs(totals: Mapping[str, np.ndarray], threshold: float) -> tuple[list, np.ndarray]:
    """Every ``(a, "b | c", (a - b) - t (c - b))`` over distinct totals, with the mean of each."""
    triples = [
        (a, f"{b} | {c}", (totals[a] - totals[b]) - threshold * (totals[c] - totals[b]))
        for a in totals
        for b in totals
        for c in totals
        if len({a, b, c}) == 3
    ]
    return triples, np.array([d.mean() for _, _, d in triples]) if triples else np.zeros(0)


def _match(
    path: str, claim: Mapping[str, Any], candidates_: tuple[list, np.ndarray], n_seeds: int, missed: list
) -> Recovered | None:
    """The claim matched to the candidate differences whose mean is its recorded one (or why not)."""
    pairs, means = candidates_
    recorded = claim["difference"]
    if claim["seeds"] != n_seeds:
        missed.append((path, f"{claim['seeds']} seeds, the curves have {n_seeds}"))
        return None
    if not isinstance(recorded, int | float) or not math.isfinite(recorded):
        missed.append((path, "no finite difference recorded"))
        return None
    scale = max(1.0, abs(float(recorded)))
    hits = [pairs[i] for i in np.flatnonzero(np.abs(means - recorded) <= 1e-9 * scale)]
    spreads = {float(f"{d.std(ddof=1):.10g}") for _, _, d in hits} if n_seeds > 1 else set()
    if not hits:
        missed.append((path, "no pair of per-seed total rewards in curves.npz has this mean difference"))
        return None
    if len(spreads) > 1:
        missed.append(
            (path, f"{len(hits)} pairs of per-seed totals have this mean difference, with different sd")
        )
        return None
    hits.sort(key=lambda hit: -sum(label.split("[")[0] in path for label in hit[:2]))  # named first
    found = Recovered(path, claim, *hits[0])
    found.alternatives = [f"{a} - {b}" for a, b, _ in hits[1:]]
    return found


def primary_plan(
    findings: Mapping[str, Any], matched: Sequence[Recovered], effect: float, target: float = 0.8
) -> list[dict[str, Any]]:
    """Per declared finding (one with ``p_holm``): the seeds it needs for ``target`` power, each of its
    claims tested at ``ONE_SIDED_LEVEL / family`` (Holm's strictest step, so the plan holds whatever the
    other findings' p-values) and the finding needing all of them (the largest count; a lower bound when
    its claims are not perfectly correlated). ``observed``: the smallest observed effect of its claims and
    the seeds at it (None: some claim has no effect on its side); ``planned``: the seeds at ``effect`` sd.
    Equivalence claims (no direction) are counted but not planned."""
    rows = []
    for name, entry in findings.items():
        if not isinstance(entry, Mapping) or "p_holm" not in entry:
            continue
        parts = entry.get("declared", {}).get("parts") or [""]
        prefixes = [f"{name}/{part}".rstrip("/") for part in parts]
        mine = [f for f in matched if any(f.path == p or f.path.startswith(p + "/") for p in prefixes)]
        tested = [f for f in mine if f.direction is not None]
        level = ONE_SIDED_LEVEL / max(1, int(entry.get("family", 1)))
        effects = [f.effect for f in tested]
        needs = [seeds_needed(e, target, level) for e in effects]
        rows.append(
            {
                "finding": name,
                "claims": len(tested),
                "equivalence_claims": len(mine) - len(tested),
                "family": int(entry.get("family", 1)),
                "level": level,
                "seeds": tested[0].d.size if tested else None,
                "observed_effect": min(effects) if effects else None,
                "seeds_at_observed": max(needs) if needs and None not in needs else None,
                "seeds_at_effect": seeds_needed(effect, target, level) if tested else None,
            }
        )
    return rows


def _count(effect: float, target: float) -> str:
    """:func:`seeds_needed` as printed: a count, ``never`` (no effect on the claimed side), or ``> MAX``."""
    if not effect > 0:
        return "never (no effect on the claimed side)"
    n = seeds_needed(effect, target)
    return f"> {MAX_SEEDS:,}" if n is None else str(n)


def _g(value: float) -> str:
    return "–" if value is None or not math.isfinite(value) else f"{value:.4g}"


def lines(out: Path, effect: float | None, difference: float | None, target: float) -> list[str]:
    """The printed report for the run in ``out``."""
    summary_path, curves_path = out / "summary.json", out / "curves.npz"
    for path in (summary_path, curves_path):
        if not path.is_file():
            raise UsageError(f"{path} does not exist: power reads a finished run's --out folder")
    summary = json.loads(summary_path.read_text(encoding="utf-8"))
    with np.load(curves_path, allow_pickle=False) as archive:
        curves = {name: archive[name] for name in archive.files}
    matched, missed = recover(summary.get("findings", {}), curves)

    def wanted_label(value: float) -> str:
        return (
            f"effect {effect:g} sd" if difference is None else f"difference {difference:g} = {_g(value)} sd"
        )

    result = [
        f"power of the rule's one-sided paired t test at level {ONE_SIDED_LEVEL:.1%} "
        f"({summary.get('experiment', out.name)}, {out}); seeds needed for {target:.0%} power, at least {MIN_SEEDS}",
        "per-seed differences d = a - b read back from curves.npz (X = sum over episodes; X[:, j] column j, "
        "X[:, mean] the mean over columns)",
        "",
    ]
    for found in matched:
        n = found.d.size
        result.append(f"{found.path}: a = {found.a}, b = {found.b}, claim {found.claim.get('claim', '')}")
        if found.alternatives:
            shown = ", ".join(found.alternatives[:4]) + (", ..." if len(found.alternatives) > 4 else "")
            result.append(f"  (the same per-seed differences as {shown})")
        if found.direction is None:
            result.append(
                f"  seeds = {n}, difference = {_g(float(found.d.mean()))}, sd = {_g(found.sd)}, "
                f"margin = {_g(float(found.claim['margin']))}; equivalence claim: power not computed"
            )
            continue
        wanted_effect = (
            effect if difference is None else (difference / found.sd if found.sd > 0 else math.nan)
        )
        now = (
            1.0
            if found.effect == math.inf
            else power(found.effect, n)
            if math.isfinite(found.effect)
            else math.nan
        )
        few = f" (the rule makes no claim below {MIN_SEEDS} seeds)" if n < MIN_SEEDS else ""
        result.append(
            f"  seeds = {n}, difference = {_g(float(found.d.mean()))}, sd = {_g(found.sd)}, "
            f"observed effect = {_g(found.effect)} sd, power at {n} seeds = {_g(now)}{few}"
        )
        result.append(
            f"  seeds needed: at the observed effect {_count(found.effect, target)}; "
            f"at {wanted_label(wanted_effect)} {_count(wanted_effect, target)}"
        )
    result += ["", f"recovered from curves.npz: {len(matched)} claim(s); not recovered: {len(missed)}"]
    result += [f"  {path}: {why}" for path, why in missed]
    planning = effect if effect is not None else 0.5
    plan = primary_plan(summary.get("findings", {}), matched, planning, target)
    if plan:
        result += [
            "",
            f"declared findings (each claim at {ONE_SIDED_LEVEL:.1%} / family; all its claims must hold):",
        ]
    for row in plan:
        observed = row["observed_effect"]
        at_observed = row["seeds_at_observed"]
        result.append(
            f"  {row['finding']}: {row['claims']} claim(s) at level {row['level']:.4g}"
            + (
                f" (+{row['equivalence_claims']} equivalence, not planned)"
                if row["equivalence_claims"]
                else ""
            )
            + f"; smallest observed effect {_g(observed)} sd: "
            + (
                f"{at_observed} seeds"
                if at_observed is not None
                else "never (a claim has no effect on its side)"
                if row["claims"]
                else "no claim of it recovered from curves.npz"
            )
            + f"; at {planning:g} sd: {row['seeds_at_effect']} seeds"
        )
    return result


def main(argv: Sequence[str]) -> int:
    parser = power_parser()
    options = parser.parse_args(list(argv))
    if not 0 < options.power < 1:
        raise UsageError(f"--power must be between 0 and 1, got {options.power}")
    print("\n".join(lines(options.out, options.effect, options.difference, options.power)))
    return 0


if __name__ == "__main__":  # pragma: no cover
    import sys

    sys.exit(main(sys.argv[1:]))
