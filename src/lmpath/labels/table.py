"""The curated offline table: common search targets -> weighted overhead-visible context labels.

The data is ``table.json`` in this package. Every label is a phrase of
:data:`lmpath.vocabulary.LABEL_CLASSES`, so the offline segmenter can serve all of them. A target
that is not in the table is matched to its nearest entries (:mod:`lmpath.labels.similarity`).
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from types import MappingProxyType
from typing import Any

from lmpath.errors import LabelError
from lmpath.labels.base import label_sources
from lmpath.labels.similarity import Matcher, Neighbour, resolve_matcher
from lmpath.progress import ProgressFactory, get_progress
from lmpath.types import Label, LabelSet
from lmpath.vocabulary import LABEL_CLASSES, normalise_label

log = logging.getLogger("lmpath")

_ARTICLES = ("a ", "an ", "the ")
#: Below this similarity the nearest entry is a poor guess, and the user is told so.
WEAK_MATCH = 0.5
#: Below this similarity nothing in the table matches (string similarity 0 shares no letters in
#: order; sentence embeddings put unrelated words at 0.3-0.5): an error unless --labels is given.
NO_MATCH = 0.2
#: Neighbours within this similarity of the best one are blended into the answer.
BLEND_MARGIN = 0.08


@dataclass(frozen=True)
class OfflineTable:
    """The parsed table: ``targets`` maps a target to its labels, ``aliases`` maps a word to a target."""

    targets: MappingProxyType[str, tuple[Label, ...]]
    aliases: MappingProxyType[str, str]
    version: int

    def lookup(self, target: str) -> str | None:
        """The table entry for ``target`` (exact, alias, article or plural stripped), or None.

        Examples
        --------
        >>> table = load_table()
        >>> table.lookup("The Cars"), table.lookup("lorry"), table.lookup("minivan")
        ('car', 'truck', None)
        """
        key = normalise_label(target)
        for art in _ARTICLES:
            key = key.removeprefix(art)
        for cand in _singulars(key):
            if cand in self.targets:
                return cand
            if cand in self.aliases:
                return self.aliases[cand]
        return None

    @property
    def index(self) -> tuple[tuple[str, str], ...]:
        """(phrase, target) pairs searched for unseen targets: every target and every alias."""
        pairs = [(k, k) for k in self.targets] + list(self.aliases.items())
        return tuple(pairs)


def _singulars(word: str) -> tuple[str, ...]:
    """``word`` and the singular forms it may have (``buses`` -> ``buse``, ``bus``)."""
    forms = [word]
    if word == "people":
        forms.append("person")
    if word.endswith("ies") and len(word) > 4:
        forms.append(word[:-3] + "y")
    if word.endswith("s") and not word.endswith("ss"):
        forms.append(word[:-1])
    if word.endswith("es"):
        forms.append(word[:-2])
    return tuple(forms)


def parse_table(data: Any, *, source: str = "table.json") -> OfflineTable:
    """Validate the table's JSON data; every label must be in the offline vocabulary."""
    try:
        raw_targets = data["targets"]
        raw_aliases = data.get("aliases", {})
        version = int(data.get("version", 0))
    except (TypeError, KeyError, ValueError) as exc:
        raise LabelError(f"malformed offline label table: {exc!r}", path=source) from None
    targets: dict[str, tuple[Label, ...]] = {}
    for name, rows in raw_targets.items():
        try:
            labels = tuple(Label(str(lab), float(w), str(why)) for lab, w, why in rows)
        except (TypeError, ValueError) as exc:
            raise LabelError(f"target {name!r}: bad label row ({exc})", path=source) from None
        outside = [lab.label for lab in labels if lab.label not in LABEL_CLASSES]
        if not labels or outside:
            raise LabelError(
                f"target {name!r}: labels outside the vocabulary {outside}", path=source
            )
        targets[normalise_label(name)] = tuple(sorted(labels, key=lambda lab: -lab.weight))
    bad = {a: t for a, t in raw_aliases.items() if t not in targets}
    if bad:
        raise LabelError(f"aliases pointing to no target: {bad}", path=source)
    aliases = {normalise_label(a): t for a, t in raw_aliases.items()}
    return OfflineTable(MappingProxyType(targets), MappingProxyType(aliases), version)


@lru_cache(maxsize=1)
def load_table() -> OfflineTable:
    """The table shipped with lmpath (parsed once per process)."""
    text = resources.files("lmpath.labels").joinpath("table.json").read_text(encoding="utf-8")
    return parse_table(json.loads(text))


def blend(table: OfflineTable, neighbours: list[Neighbour], n: int) -> tuple[Label, ...]:
    """Labels of several table entries, each weight averaged with the entries' similarities."""
    scores = [max(nb.score, 1e-6) for nb in neighbours]
    total = sum(scores)
    acc: dict[str, float] = {}
    why: dict[str, str] = {}
    for nb, score in zip(neighbours, scores, strict=True):
        for lab in table.targets[nb.target]:
            acc[lab.label] = acc.get(lab.label, 0.0) + score / total * lab.weight
            why.setdefault(lab.label, f"as for {nb.target}: {lab.rationale}")
    ranked = sorted(acc.items(), key=lambda kv: -kv[1])[:n]
    return tuple(Label(lab, round(min(1.0, max(w, 1e-3)), 3), why[lab]) for lab, w in ranked)


class OfflineSource:
    """The offline default: the curated table, and its nearest entries for unseen targets.

    Parameters
    ----------
    matcher
        How unseen targets are compared with the table's phrases; None picks one on first need
        (the sentence-embedding model if installed, else string similarity).
    similarity
        ``"auto"``, ``"embedding"`` or ``"string"``: which matcher ``None`` stands for.
    progress
        Shows the seconds-long load of the sentence-embedding model (an unseen target's first
        match) as a bar of unknown length; None shows nothing.

    Examples
    --------
    >>> src = OfflineSource()
    >>> src.labels("car", 3).names
    ('parking lot', 'road', 'driveway')
    """

    cache_key: str | None = None

    def __init__(
        self,
        matcher: Matcher | None = None,
        *,
        similarity: str = "auto",
        progress: ProgressFactory | None = None,
    ) -> None:
        self._matcher = matcher
        self._similarity = similarity
        self._progress = progress
        self.table = load_table()

    @property
    def matcher(self) -> Matcher:
        """The matcher for unseen targets (resolved on first use: loading a model takes seconds)."""
        if self._matcher is None:
            shown = None if self._similarity == "string" else self._progress  # nothing to load
            bar = get_progress(shown)(None, "loading the word-matching model")
            try:
                self._matcher = resolve_matcher(self._similarity)
            finally:
                bar.close()
        return self._matcher

    def labels(self, target: str, n: int) -> LabelSet:
        """At most ``n`` labels for ``target``."""
        hit = self.table.lookup(target)
        if hit is not None:
            return LabelSet(target, self.table.targets[hit][:n], "offline")
        key = normalise_label(target)
        neighbours = self.matcher.nearest(key, self.table.index)
        best = neighbours[0]
        warnings: tuple[str, ...] = ()
        nearest = f"nearest {best.target!r}, similarity {best.score:.2f}"
        if best.score < NO_MATCH:
            raise LabelError(
                f"nothing in the offline label table matches the target {target!r} ({nearest}): "
                "give the context labels with --labels, or use --llm openai"
            )
        if best.score < WEAK_MATCH:
            warnings = (
                f"no close match for the target {target!r} in the offline label table "
                f"({nearest}); the labels may not fit: pass --labels or use --llm openai",
            )
            log.info("%s", warnings[0])
        close = [nb for nb in neighbours if nb.score >= best.score - BLEND_MARGIN][:3]
        names = ",".join(nb.target for nb in close)
        log.info(
            "offline labels for %r from nearest entries %s (%s)", target, names, self.matcher.name
        )
        return LabelSet(target, blend(self.table, close, n), f"offline:nearest={names}", warnings)


@label_sources.register("offline")
def _offline(
    params: Any,
    *,
    client: Any = None,
    api_key: str | None = None,
    progress: ProgressFactory | None = None,
) -> OfflineSource:
    return OfflineSource(similarity=params.similarity, progress=progress)
