"""The argument blocks of how φ is learned: the per-variable trees of each suite (Algorithm 1), or the
per-option conditional-independence learner, selected by ``--phi-learner``."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from factored_skills.experiments.args import Arguments, flag
from factoring.phi_learners import PHI_LEARNERS

if TYPE_CHECKING:  # the learners import scikit-learn: imported where they are built, not for --help
    from factoring.factorer import OptionFactorer

__all__ = ["PHI_SETTINGS", "GridTreeArgs", "KitchenTreeArgs", "PhiLearnerArgs", "check_phi_learner"]

PHI_SETTINGS = ("phi_learner", "phi_alpha", "phi_max_parents")
PHI_BOUNDS: dict[str, tuple[float, float]] = {"phi_alpha": (1e-12, 0.5), "phi_max_parents": (0, 8)}


def check_phi_learner(args: Any) -> None:
    """The CMI learner's settings apply to it alone: refuse them beside the trees."""
    if args.phi_learner != "cmi":
        for name in PHI_SETTINGS[1:]:
            if getattr(args, name) != next(f.default for f in dataclasses.fields(args) if f.name == name):
                raise ValueError(f"{flag(name)} applies to --phi-learner cmi only")


@dataclass(frozen=True)
class PhiLearnerArgs(Arguments):
    """How φ is learned from the logs: the dissertation's trees + Algorithm 1, or per-option G-tests."""

    BOUNDS: ClassVar = dict(PHI_BOUNDS)
    CHOICES: ClassVar = {"phi_learner": PHI_LEARNERS}
    RECORDED_WHEN_SET: ClassVar = PHI_SETTINGS

    phi_learner: str = "cart"
    """how phi is learned from the logs: 'cart' trees + Algorithm 1 (dissertation), or 'cmi' per-option G-tests"""
    phi_alpha: float = 0.01
    """--phi-learner cmi: level of its conditional-independence tests"""
    phi_max_parents: int = 3
    """--phi-learner cmi: most parents per effect and initiation conditions per option"""

    def check(self) -> None:
        check_phi_learner(self)

    def factorer(self, seed: int) -> OptionFactorer:
        """The φ learner of these settings, fitted afresh at every refit (cloned by the learning loop)."""
        if self.phi_learner == "cmi":
            from factoring.phi_learners.cmi import CMIFactorer

            return CMIFactorer(alpha=self.phi_alpha, max_parents=self.phi_max_parents)  # type: ignore[return-value]
        return self.tree_factorer(seed)

    def tree_factorer(self, seed: int) -> OptionFactorer:
        """The per-variable trees of Algorithm 1 (each suite's block sets their parameters)."""
        from factoring.factorer import OptionFactorer

        return OptionFactorer(random_state=seed)


@dataclass(frozen=True)
class GridTreeArgs(PhiLearnerArgs):
    """The per-variable CART trees of the grid experiments and Algorithm 1's reading of them."""

    BOUNDS: ClassVar = {"min_impurity_decrease": (0.0, 1.0)}
    CHOICES: ClassVar = {"branch": ("any", "executed")}

    min_impurity_decrease: float = 0.0
    """CART pruning of every variable's tree (0 = fully grown, the dissertation's default)"""
    branch: str = "any"
    """Algorithm 1 reading: 'any' option column on a path to a 'changed' leaf, or the 'executed' side only"""

    def tree_factorer(self, seed: int) -> OptionFactorer:
        from factoring.factorer import OptionFactorer

        return OptionFactorer(
            random_state=seed,
            branch=self.branch,
            min_impurity_decrease=self.min_impurity_decrease,  # type: ignore[arg-type]
        )


@dataclass(frozen=True)
class KitchenTreeArgs(PhiLearnerArgs):
    """The kitchen's per-variable trees: a depth limit, single-leaf and branch readings of Algorithm 1."""

    BOUNDS: ClassVar = {"max_depth": (0, 100)}
    CHOICES: ClassVar = {"single_leaf": ("all", "none"), "branch": ("any", "executed")}

    max_depth: int = 1
    """depth limit of the per-variable trees; 0 grows them fully (the dissertation's CART)"""
    single_leaf: str = "all"
    """a variable whose tree is one 'changed' leaf joins 'all' options' phi, or 'none' (dissertation)"""
    branch: str = "any"
    """Algorithm 1 credits an option split on along a path on 'any' side (the dissertation's reading), or on
    its 'executed' side only"""

    def tree_factorer(self, seed: int) -> OptionFactorer:
        from factoring.factorer import OptionFactorer

        return OptionFactorer(
            random_state=seed,
            branch=self.branch,  # type: ignore[arg-type]
            single_leaf=self.single_leaf,  # type: ignore[arg-type]
            max_depth=self.max_depth or None,
        )
