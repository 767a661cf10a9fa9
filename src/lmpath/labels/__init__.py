"""Semantic labels: a target word -> overhead-visible context regions with weights.

``car`` -> parking lot, road, driveway. Sources: ``offline`` (a curated table and its nearest
entries, no network) and ``openai`` (any OpenAI-compatible chat API, local servers included).
"""

from __future__ import annotations

from lmpath.labels.base import LabelSource, clean_target, label_sources
from lmpath.labels.core import get_labels, parse_override
from lmpath.labels.openai_http import OpenAISource
from lmpath.labels.table import OfflineSource, load_table

__all__ = [
    "LabelSource",
    "OfflineSource",
    "OpenAISource",
    "clean_target",
    "get_labels",
    "label_sources",
    "load_table",
    "parse_override",
]
