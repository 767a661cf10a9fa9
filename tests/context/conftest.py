"""Fixtures of the context tests: a loopback Overpass server, a small area and grid near Helsinki."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest
from affine import Affine
from shapely.geometry import box

from lmpath.geo.frame import LocalFrame
from lmpath.types import GeoRaster, SearchArea
from tests.context.overpass_server import OverpassServer, start
from tests.labels.conftest import llm_server  # noqa: F401  (the loopback LLM server fixture)

FRAME = LocalFrame("EPSG:32635")  # UTM 35N holds Helsinki (24.94 E)
X0, Y0 = 385_000.0, 6_672_000.0  # a 200 x 100 m box in central Helsinki


@pytest.fixture
def overpass() -> Iterator[OverpassServer]:
    """A scripted Overpass server on a free loopback port, stopped after the test."""
    state = OverpassServer()
    httpd = start(state)
    try:
        yield state
    finally:
        httpd.shutdown()
        httpd.server_close()


@pytest.fixture
def area() -> SearchArea:
    """A 200 x 100 m searchable box."""
    fence = box(X0, Y0, X0 + 200, Y0 + 100)
    return SearchArea(FRAME, fence, (), fence, np.array([X0 + 10, Y0 + 10]))


@pytest.fixture
def grid() -> GeoRaster:
    """A 1 m grid over the box of :func:`area`."""
    return GeoRaster(np.zeros((100, 200), np.float32), Affine(1, 0, X0, 0, -1, Y0 + 100), FRAME.crs)


def lonlat(xy: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Local (x, y) offsets from the box's south-west corner -> lon/lat."""
    pts = FRAME.to_wgs84(np.asarray(xy, dtype=float) + np.array([X0, Y0]))
    return [(float(a), float(b)) for a, b in pts]
