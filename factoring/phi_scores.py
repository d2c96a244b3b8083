"""Scoring learned φ against the ground truth, and the oracle-φ and random-φ ablations.

A learned factored state set φ(o) is a set of variable names; :mod:`factoring.ground_truth` gives, per
option, its effects and its relevant variables (effects ∪ preconditions). Precision, recall and F1 of φ
are computed against both, per option (:func:`score_phi`, :func:`phi_scores`) and averaged over options
(:func:`mean_phi_scores`). Everything takes plain ``{option name: set of names}`` dicts, so an experiment
scores whatever φ it holds in a few lines::

    truths = ground_truth(domain)
    scores = phi_scores(factored_sets, truths)        # {option: {"effects": {...}, "relevant": {...}}}

Empty-set conventions (0/0 has no value; these are our choices)
    - recall of an empty truth is 1.0: there was nothing to recover;
    - precision of an empty φ is 1.0 when the truth is empty too (φ is exactly right) and 0.0 otherwise:
      an option that learned nothing is not rewarded for claiming nothing;
    - F1 is the harmonic mean, 0.0 when precision and recall are both 0.
    An option of the truth without a learned φ is scored as an empty φ; φ of an option the truth does not
    know (not in this domain) is not scored.

Ablations (methods beside the learned φ in the transfer experiments)
    - **oracle φ** (:func:`oracle_sets`): φ(o) = effects ∪ preconditions of the ground truth;
    - **random φ** (:func:`random_sets`): per option, as many variables as its learned φ holds, drawn
      uniformly without replacement from the domain's variables — the same size with no information.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np

from factoring.domain import Domain
from factoring.ground_truth import GroundTruth, ground_truth
from factoring.options import Option

__all__ = [
    "mean_phi_scores",
    "oracle_of",
    "oracle_sets",
    "phi_scores",
    "random_sets",
    "score_phi",
    "set_scores",
]

TARGETS = ("effects", "relevant", "policy")
"""What φ is scored against: the effects, effects ∪ preconditions (the truth where φ projects I and β),
and the policy truth where it was computed (:mod:`factoring.policy_truth`: φ read by the policy)."""


def set_scores(predicted: Iterable[str], truth: Iterable[str]) -> dict[str, float]:
    """``{"precision", "recall", "f1"}`` of a predicted name set against a true one (conventions above)."""
    predicted, truth = set(predicted), set(truth)
    hits = len(predicted & truth)
    precision = hits / len(predicted) if predicted else (1.0 if not truth else 0.0)
    recall = hits / len(truth) if truth else 1.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
    return {"precision": precision, "recall": recall, "f1": f1}


def score_phi(phi: Iterable[str], truth: GroundTruth) -> dict[str, dict[str, float]]:
    """Scores of one option's φ: ``{"effects": {...}, "relevant": {...}}`` (each from :func:`set_scores`)."""
    phi = set(phi)
    scores = {"effects": set_scores(phi, truth.effects), "relevant": set_scores(phi, truth.relevant)}
    if truth.policy is not None:
        scores["policy"] = set_scores(phi, truth.policy)
    return scores


def phi_scores(
    factored_sets: Mapping[str, Iterable[str]], truths_by_option: Mapping[str, GroundTruth]
) -> dict[str, dict[str, dict[str, float]]]:
    """:func:`score_phi` for every option of the truth (a missing φ counts as empty), in name order."""
    return {
        name: score_phi(factored_sets.get(name, ()), truths_by_option[name])
        for name in sorted(truths_by_option)
    }


def mean_phi_scores(scores: Mapping[str, Mapping[str, Mapping[str, float]]]) -> dict[str, dict[str, float]]:
    """The mean over options of :func:`phi_scores` (macro average); NaN when there are no options."""
    with_policy = bool(scores) and all("policy" in s for s in scores.values())
    return {
        target: {
            metric: float(np.mean([s[target][metric] for s in scores.values()])) if scores else float("nan")
            for metric in ("precision", "recall", "f1")
        }
        for target in TARGETS
        if target != "policy" or with_policy
    }


def oracle_sets(truths: Mapping[str, GroundTruth]) -> dict[str, frozenset[str]]:
    """The oracle-φ ablation: φ(o) = effects ∪ preconditions of every option of the truth."""
    return {name: truth.relevant for name, truth in truths.items()}


def random_sets(
    factored_sets: Mapping[str, Iterable[str]], variable_names: Sequence[str], rng: np.random.Generator
) -> dict[str, frozenset[str]]:
    """The random-φ ablation: per option (in name order), ``len(φ)`` names drawn without replacement.

    Drawn uniformly from ``variable_names`` (the domain's variables, in the order given); a φ larger than
    the domain gets every variable. ``rng`` is the only source of randomness.
    """
    names = list(dict.fromkeys(variable_names))
    chosen: dict[str, frozenset[str]] = {}
    for option in sorted(factored_sets):
        size = min(len(set(factored_sets[option])), len(names))
        picks = rng.choice(len(names), size=size, replace=False) if size else []
        chosen[option] = frozenset(names[i] for i in picks)
    return chosen


def oracle_of(
    truth: Callable[[int], tuple[Domain, Sequence[Option]]],
) -> Callable[[int], dict[str, frozenset[str]]]:
    """The :attr:`factoring.methods.TestBed.oracle` of ``truth(j)`` = (the domain whose rules are the truth for test domain
    ``j``, the options whose truth it is): effects ∪ preconditions, computed once per truth domain."""
    cache: dict[int, tuple[Domain, dict[str, frozenset[str]]]] = {}  # the domain kept: its id stays its own

    def oracle(j: int) -> dict[str, frozenset[str]]:
        domain, options = truth(j)
        if id(domain) not in cache:
            cache[id(domain)] = (domain, oracle_sets(ground_truth(domain, options)))
        return cache[id(domain)][1]

    return oracle
