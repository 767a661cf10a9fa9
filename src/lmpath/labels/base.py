"""The label-source interface, its registry, and the target clean-up every source shares.

A label source turns a target word into a :class:`~lmpath.types.LabelSet`: overhead-visible regions
where the target is usually found, each with a weight in (0, 1] and a short rationale.
"""

from __future__ import annotations

import re
import unicodedata
from typing import Protocol

from lmpath.errors import LabelError
from lmpath.registry import Registry
from lmpath.types import LabelSet

#: Longest target text kept; the target is data, and a short word or phrase is all a search needs.
MAX_TARGET_CHARS = 80


class LabelSource(Protocol):
    """Expands a target into weighted context labels."""

    @property
    def cache_key(self) -> str | None:
        """What identifies this source's answers on disk (backend, model, prompt version).

        None for deterministic local sources, which are never cached.
        """
        ...

    def labels(self, target: str, n: int) -> LabelSet:
        """At most ``n`` labels for ``target`` (already cleaned by :func:`clean_target`)."""
        ...


#: Label sources by CLI name (``--llm``). Factories take ``(params, *, client, api_key)``.
label_sources: Registry[LabelSource] = Registry("label source")


def clean_target(text: str) -> str:
    """The target as safe, short data: control characters removed, spaces collapsed, length capped.

    Raises :class:`LabelError` when nothing is left.

    Examples
    --------
    >>> clean_target("  red\\x00  car\\n")
    'red car'
    >>> len(clean_target("x" * 500))
    80
    """
    if not isinstance(text, str):
        raise LabelError(f"the target must be text, got {type(text).__name__}")
    kept = "".join(" " if unicodedata.category(ch).startswith(("C", "Z")) else ch for ch in text)
    t = re.sub(r"\s+", " ", kept).strip()
    if not t:
        raise LabelError(f"the target {text!r} is empty once control characters are removed")
    return t[:MAX_TARGET_CHARS].rstrip()
