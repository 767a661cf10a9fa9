"""Validation of an LLM's answer: JSON (or JSON inside prose) -> clean, weighted labels.

Labels are normalised (:func:`lmpath.vocabulary.normalise_label`), length-limited and de-duplicated;
weights are clipped to (0, 1] (an answer in percent, largest weight in (10, 100], is
rescaled first); the target itself is dropped.
"""

from __future__ import annotations

import json
import logging
import math
import re
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from lmpath.errors import LabelError
from lmpath.osm_tags import clean_tags
from lmpath.types import Label
from lmpath.vocabulary import normalise_label

log = logging.getLogger("lmpath")

MAX_LABEL_CHARS = 48
MAX_LABEL_WORDS = 5
MAX_RATIONALE_CHARS = 200
MIN_WEIGHT = 0.01
_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]+")


class LabelItem(BaseModel):
    """One label of an answer, normalised and bounded."""

    model_config = ConfigDict(extra="ignore")

    label: str
    weight: float = 1.0
    rationale: str = ""
    osm_tags: tuple[str, ...] = ()

    @field_validator("osm_tags", mode="before")
    @classmethod
    def _osm_tags(cls, v: Any) -> tuple[str, ...]:
        if v is None:
            return ()
        kept, dropped = clean_tags(v if isinstance(v, list | tuple) else [v])
        if dropped:
            log.warning("dropping unknown or malformed OSM tag(s) from the answer: %s", dropped)
        return kept

    @field_validator("label")
    @classmethod
    def _label(cls, v: str) -> str:
        name = normalise_label(_CONTROL.sub(" ", v))
        if not name:
            raise ValueError("empty label")
        if len(name) > MAX_LABEL_CHARS or len(name.split()) > MAX_LABEL_WORDS:
            raise ValueError(f"label too long: {name[:60]!r}")
        return name

    @field_validator("weight")
    @classmethod
    def _weight(cls, v: float) -> float:
        if not math.isfinite(v):
            raise ValueError("weight is not a finite number")
        return v

    @field_validator("rationale", mode="before")
    @classmethod
    def _rationale(cls, v: Any) -> str:
        text = re.sub(r"\s+", " ", _CONTROL.sub(" ", str(v or ""))).strip()
        return text[:MAX_RATIONALE_CHARS]


class LabelAnswer(BaseModel):
    """The whole answer: at least one label."""

    labels: list[LabelItem] = Field(min_length=1)


def extract_json(text: str) -> Any:
    """The first JSON object or array in ``text`` (plain, fenced in ``` or inside prose), or None.

    Examples
    --------
    >>> extract_json('Sure! ```json\\n{"labels": []}\\n``` Enjoy.')
    {'labels': []}
    >>> extract_json("no json here") is None
    True
    """
    try:
        return json.loads(text)
    except ValueError:
        pass
    decoder = json.JSONDecoder()
    for match in re.finditer(r"[\[{]", text):
        try:
            value, _ = decoder.raw_decode(text, match.start())
        except ValueError:
            continue
        if isinstance(value, dict | list) and value:
            return value
    return None


def _items(data: Any) -> list[Any]:
    if isinstance(data, dict):
        if "labels" in data:
            data = data["labels"]
        else:  # tolerate {"regions": [...]} and the like: the one list in the object
            lists = [v for v in data.values() if isinstance(v, list)]
            data = lists[0] if len(lists) == 1 else data
    if not isinstance(data, list):
        raise LabelError("the answer holds no list of labels")
    return [{"label": x} if isinstance(x, str) else x for x in data]


def _valid_items(raw: list[Any]) -> list[LabelItem]:
    items = []
    for x in raw:
        try:
            items.append(LabelItem.model_validate(x))
        except ValidationError as exc:
            log.info("dropping an invalid label from the answer: %s", exc.errors()[0]["msg"])
    return items


def parse_answer(text: str | None, *, target: str, n: int) -> tuple[Label, ...]:
    """The labels in an LLM's answer ``text``, best first, at most ``n``.

    Raises :class:`LabelError` for an empty answer, one with no JSON, or one with no usable label.

    Examples
    --------
    >>> parse_answer('{"labels": [{"label": "Roads", "weight": 0.5}, {"label": "roads"}]}',
    ...              target="car", n=3)
    (Label(label='roads', weight=1.0, rationale=''),)
    """
    if text is None or not text.strip():
        raise LabelError("the model gave an empty answer")
    data = extract_json(text)
    if data is None:
        raise LabelError(f"the answer is not valid JSON: {text.strip()[:80]!r}")
    items = _valid_items(_items(data))
    own = normalise_label(target)
    items = [it for it in items if it.label not in (own, own + "s")]
    if not items:
        raise LabelError(f"the answer holds no usable label: {text.strip()[:80]!r}")
    weights = [it.weight for it in items]
    scale = 0.01 if 10 < max(weights) <= 100 else 1.0  # answered in percent; else clipped
    best: dict[str, Label] = {}
    for it in items:
        w = min(1.0, max(MIN_WEIGHT, it.weight * scale))
        if it.label not in best or w > best[it.label].weight:
            rationale = it.rationale or best.get(it.label, it).rationale
            best[it.label] = Label(it.label, w, rationale, it.osm_tags)
    ranked = sorted(
        best.values(), key=lambda lab: -lab.weight
    )  # stable: ties keep the model's order
    return tuple(ranked[:n])
