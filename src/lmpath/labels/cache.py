"""On-disk cache of label answers, so that re-planning is offline and reproducible.

One JSON file per answer, named by the sha256 of (backend key, target, number of labels); the
backend key holds the backend, its URL, the model and the prompt version. Files are written
atomically and hold no credentials.
"""

from __future__ import annotations

import hashlib
import json
import logging
from pathlib import Path
from typing import Any

from lmpath.atomic import write_json
from lmpath.types import Label, LabelSet
from lmpath.vocabulary import normalise_label

log = logging.getLogger("lmpath")

CACHE_FORMAT = 1


def cache_file(cache_dir: str | Path, backend_key: str, target: str, n: int) -> Path:
    """Where the answer of ``backend_key`` for ``target`` and ``n`` labels is kept.

    Examples
    --------
    >>> a = cache_file("/c", "openai|m|v1", "Car", 4)
    >>> a == cache_file("/c", "openai|m|v1", "car", 4), a == cache_file("/c", "openai|m|v1", "car", 5)
    (True, False)
    """
    blob = json.dumps([CACHE_FORMAT, backend_key, normalise_label(target), n])
    return Path(cache_dir) / f"{hashlib.sha256(blob.encode()).hexdigest()}.json"


def load(cache_dir: str | Path, backend_key: str, target: str, n: int) -> LabelSet | None:
    """The cached answer, or None; an unreadable or foreign file is logged and ignored."""
    path = cache_file(cache_dir, backend_key, target, n)
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if data.get("format") != CACHE_FORMAT or data.get("key") != backend_key:
            raise ValueError("written for another backend or format")
        labels = tuple(
            Label(
                d["label"],
                float(d["weight"]),
                d.get("rationale", ""),
                tuple(str(t) for t in d.get("osm_tags", ())),
            )
            for d in data["labels"]
        )
        result = LabelSet(target, labels, f"cache:{data['source']}")
    except (OSError, ValueError, KeyError, TypeError) as exc:
        log.warning("ignoring unreadable label cache file %s (%s)", path, exc)
        return None
    log.info("labels for %r from the cache %s", target, path)
    return result


def store(cache_dir: str | Path, backend_key: str, labels: LabelSet, n: int) -> Path:
    """Keep an answer; returns the file written."""
    path = cache_file(cache_dir, backend_key, labels.target, n)
    data: dict[str, Any] = {
        "format": CACHE_FORMAT,
        "key": backend_key,
        "target": labels.target,
        "n": n,
        "source": labels.source,
        "labels": [
            {
                "label": lab.label,
                "weight": lab.weight,
                "rationale": lab.rationale,
                **({"osm_tags": list(lab.osm_tags)} if lab.osm_tags else {}),
            }
            for lab in labels.labels
        ],
    }
    write_json(path, data)
    return path
