"""OSM tags that come with labels (an OpenAI-compatible backend's answer) reach the map prior."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import httpx
import numpy as np
import pytest
from shapely.geometry import Point

from lmpath.context.base import MapFeatures
from lmpath.context.raster import build_map_prior
from lmpath.context.rules import RULES, label_rule
from lmpath.labels import get_labels
from lmpath.labels.cache import load, store
from lmpath.labels.schema import parse_answer
from lmpath.params import LabelParams
from lmpath.types import GeoRaster, Label, LabelSet
from tests.context.conftest import lonlat
from tests.labels.llm_server import LLMServer, chat

ANSWER = {
    "labels": [
        {"label": "boat ramp", "weight": 0.9, "rationale": "boats are launched there",
         "osm_tags": ["leisure=slipway", "colour=blue", "not a tag"]},
        {"label": "marina", "weight": 0.6, "rationale": "boats moor there", "osm_tags": []},
    ]
}  # fmt: skip


def test_answer_tags_are_validated_and_unknown_dropped_with_a_warning(
    caplog: pytest.LogCaptureFixture,
) -> None:
    with caplog.at_level(logging.WARNING, logger="lmpath"):
        labels = parse_answer(json.dumps(ANSWER), target="boat", n=4)
    assert labels[0].osm_tags == ("leisure=slipway",) and labels[1].osm_tags == ()
    assert "colour=blue" in caplog.text and "not a tag" in caplog.text
    # an answer without the field (older prompt, another model) still parses
    (plain,) = parse_answer('{"labels": [{"label": "road"}]}', target="car", n=4)
    assert plain.osm_tags == ()


def test_label_rule_widens_the_vocabulary_rule() -> None:
    marina = label_rule("marina", ["leisure=slipway"])
    assert marina is not None and marina.near_m == RULES["marina"].near_m
    assert marina.matches({"leisure": "slipway"}, "point") and marina.matches(
        {"leisure": "marina"}, "area"
    )
    ramp = label_rule("boat ramp", ["leisure=slipway"])
    assert ramp is not None and ramp.label == "boat ramp"
    assert label_rule("boat ramp") is None and label_rule("boat ramp", ["colour=red"]) is None


def test_openai_labels_with_tags_draw_the_map_prior(
    llm_server: LLMServer, tmp_path: Path, grid: GeoRaster
) -> None:
    llm_server.script = [chat(json.dumps(ANSWER))]
    params = LabelParams(llm="openai", base_url=llm_server.url, cache_dir=str(tmp_path))
    with httpx.Client() as client:
        labels = get_labels("boat", params, client=client, api_key="sk-test")
    assert labels.labels[0].osm_tags == ("leisure=slipway",)
    with httpx.Client() as client:  # the cache keeps the tags
        again = get_labels("boat", params, client=client, api_key="sk-test")
    assert again.labels[0].osm_tags == ("leisure=slipway",) and len(llm_server.seen) == 1
    (xy,) = lonlat([(50, 50)])
    feats = MapFeatures((Point(xy),), ({"leisure": "slipway"},), ("point",), "test")
    prior = build_map_prior(feats, labels, grid)
    assert prior.feature_counts["boat ramp"] == 1 and prior.unsupported == ()
    assert prior.heatmap.data[50, 50] > 0 and np.isclose(prior.heatmap.data.sum(), 1.0)


def test_cache_round_trips_tags(tmp_path: Path) -> None:
    ls = LabelSet(
        "boat", (Label("boat ramp", 0.9, "r", ("leisure=slipway",)), Label("marina")), "x"
    )
    store(tmp_path, "k", ls, 4)
    back = load(tmp_path, "k", "boat", 4)
    assert back is not None and back.labels == ls.labels
