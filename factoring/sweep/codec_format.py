"""The vocabulary both directions of the result codec share: format name and version, the inline array
limit, the tree tag, the names of non-finite floats, and :class:`CodecError`.

Split out of :mod:`factoring.sweep.codec` (whose docstring describes the format) so the encoder
(:mod:`factoring.sweep.codec_encoder`), the decoder (:mod:`factoring.sweep.codec_decoder`) and the tree
rebuilder (:mod:`factoring.sweep.codec_trees`) read the same constants without importing each other.
"""

from __future__ import annotations

import math

__all__ = ["FORMAT", "INLINE_LIMIT", "VERSION", "CodecError"]

FORMAT = "factored-skills/result"
VERSION = 1
INLINE_LIMIT = 32
"""Arrays of at most this many finite numbers are written inline in the JSON structure."""

_TREE_CLASS = "sklearn.tree:DecisionTreeClassifier"
_NON_FINITE = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}


class CodecError(ValueError):
    """A payload that is not a well-formed encoded result (damaged, crafted or of another format)."""


def _non_finite_name(value: float) -> str:
    return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
