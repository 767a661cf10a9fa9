"""The label stage's entry point: override, cache, then the chosen label source."""

from __future__ import annotations

import logging
from collections.abc import Iterable
from typing import TYPE_CHECKING

from lmpath.errors import LabelError
from lmpath.labels import cache
from lmpath.labels.base import MAX_TARGET_CHARS, clean_target, label_sources
from lmpath.types import Label, LabelSet
from lmpath.vocabulary import normalise_label

if TYPE_CHECKING:
    import httpx

    from lmpath.params import LabelParams
    from lmpath.progress import ProgressFactory

log = logging.getLogger("lmpath")


def parse_override(items: Iterable[str], target: str = "override") -> LabelSet:
    """Labels given by the user, ``"phrase"`` or ``"phrase=weight"`` each (weight 1 by default).

    Examples
    --------
    >>> parse_override(["Parking lot", "road=0.5", "parking lot"]).labels
    (Label(label='parking lot', weight=1.0, rationale='given by the user'), \
Label(label='road', weight=0.5, rationale='given by the user'))
    """
    labels: dict[str, Label] = {}
    for item in items:
        phrase, sep, weight_text = str(item).partition("=")
        name = normalise_label(clean_target(phrase)) if phrase.strip() else ""
        if not name:
            raise LabelError(f"empty label in --labels: {item!r}")
        try:
            weight = float(weight_text) if sep else 1.0
            label = Label(name, weight, "given by the user")
        except ValueError:
            raise LabelError(
                f"bad weight in --labels item {item!r}: want a number in (0, 1]"
            ) from None
        labels.setdefault(name, label)
    if not labels:
        raise LabelError("--labels holds no labels")
    return LabelSet(target, tuple(labels.values()), "override")


def get_labels(
    target: str,
    params: LabelParams,
    *,
    client: httpx.Client | None = None,
    api_key: str | None = None,
    progress: ProgressFactory | None = None,
) -> LabelSet:
    """Overhead-visible context labels for ``target``.

    ``params.override`` wins over everything; otherwise a cached answer (when ``params.cache_dir``
    is set and the source is cacheable), otherwise the source ``params.llm`` names.

    Parameters
    ----------
    target
        The search target, e.g. ``"car"``; treated as data (cleaned and length-capped).
    params
        The ``[labels]`` settings.
    client
        HTTP client for network backends (tests pass one on a loopback server).
    api_key
        Credential for network backends; never logged, cached or put in errors.
    progress
        Progress for slow steps (the offline source's embedding-model load); None shows nothing.

    Examples
    --------
    >>> from lmpath.params import LabelParams
    >>> get_labels("hiker", LabelParams(n_labels=2)).names
    ('trail', 'footpath')
    >>> get_labels("car", LabelParams(override=("beach",))).source
    'override'
    """
    clean = clean_target(target)
    if params.override:
        return parse_override(params.override, clean)
    length = len(" ".join(str(target).split()))
    if params.llm == "offline" and length > MAX_TARGET_CHARS:
        # capped text would be matched as if it were the target (issue 17: 10,000 characters of
        # gibberish got labels); an LLM gets the capped text as data, the table refuses it
        raise LabelError(
            f"the target is {length:,} characters long: the offline label table matches a word "
            f"or a short phrase (at most {MAX_TARGET_CHARS} characters); give the context "
            "labels with --labels, or use --llm openai"
        )
    source = label_sources.create(
        params.llm, params, client=client, api_key=api_key, progress=progress
    )
    key = source.cache_key
    if key is not None and params.cache_dir is not None:
        hit = cache.load(params.cache_dir, key, clean, params.n_labels)
        if hit is not None:
            return hit
    result = source.labels(clean, params.n_labels)
    if key is not None and params.cache_dir is not None:
        cache.store(params.cache_dir, key, result, params.n_labels)
    log.info("labels for %r (%s): %s", clean, result.source, ", ".join(result.names))
    return result
