"""The grid's portable-option settings: which options the local-view experiments (grouping, view size)
carry to new domains — §4.4's factored options, or portable ones (:mod:`factoring.portable`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

from factored_skills.experiments.args import Arguments
from factored_skills.experiments.choices import INITIATIONS, MAPPINGS

if TYPE_CHECKING:  # both import the numeric stack: PortableSetting is imported where it is built
    from factoring.learning import Exploration
    from factoring.portable import PortableSetting

__all__ = ["PortableArgs"]


@dataclass(frozen=True)
class PortableArgs(Arguments):
    """Which options the local-view experiments carry to new domains (default: §4.4's).

    ``factored``: the first domain's options with φ applied, policies on the projected state (§4.4).
    ``portable``: the state gains egocentric object variables (where each key and door sits in the
    agent's frame) and the options read φ's portable part only (:mod:`factoring.portable`). These
    settings are left out of the recorded config while at their defaults
    (``RECORDED_WHEN_SET``, :func:`config_of`), so runs of §4.4's reading are recorded as before.
    """

    CHOICES: ClassVar = {
        "options": ("factored", "portable"),
        "egocentric": ("off", "on"),
        "initiation": INITIATIONS,
        "mapping": MAPPINGS,
        "explore": ("transferred", "own"),
    }
    RECORDED_WHEN_SET: ClassVar = ("options", "egocentric", "initiation", "mapping", "explore")

    options: str = "factored"
    """options carried to new domains: §4.4's 'factored' options, or 'portable' ones (egocentric variables)"""
    egocentric: str = "off"
    """'on' appends the egocentric object variables <colour>KeyCell/<colour>DoorCell to the state (always on
    with --options portable)"""
    initiation: str = "gate"
    """portable options' I*: the 'projected' I, that projection gated on the target being in view ('gate'), or
    the projected states a CART classifier of the first domain's executions predicts to succeed ('classifier')"""
    mapping: str = "name"
    """portable options apply to a domain by variable 'name' (§4.4), or by 'role' (key of the first / second pair)"""
    explore: str = "transferred"
    """options exploring training domains after the first: the first domain's 'transferred' ones (§4.4) or each
    domain's 'own' optimal options"""

    def check(self) -> None:
        if self.options == "factored" and (self.initiation, self.mapping) != ("gate", "name"):
            raise ValueError("--initiation and --mapping apply to portable options: add --options portable")
        if self.options == "portable" and getattr(self, "test_options", "transferred") == "own":
            raise ValueError(
                "--options portable tests the first domain's portable options: it needs --test-options transferred"
            )

    def egocentric_state(self) -> bool:
        """Whether the domains' state carries the egocentric object variables."""
        return self.options == "portable" or self.egocentric == "on"

    def exploration(self) -> Exploration:
        return self.explore  # type: ignore[return-value]

    def portable_setting(self) -> PortableSetting | None:
        """The portable options' setting, or None for §4.4's factored options."""
        if self.options != "portable":
            return None
        from factoring.portable import PortableSetting

        return PortableSetting(self.initiation, self.mapping)  # type: ignore[arg-type]
