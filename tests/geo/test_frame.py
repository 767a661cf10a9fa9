from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lmpath.errors import GeometryError
from lmpath.geo.frame import LocalFrame


@settings(max_examples=200, deadline=None)
@given(
    lon=st.floats(-179.9, 179.9),
    lat=st.floats(-80.0, 83.9),
    dx=st.floats(-2000, 2000),
    dy=st.floats(-2000, 2000),
)
def test_wgs84_local_roundtrip_within_1cm(lon: float, lat: float, dx: float, dy: float) -> None:
    frame = LocalFrame.for_lonlat(lon, lat)
    xy = frame.to_local([[lon, lat]]) + np.array([[dx, dy]])
    ll = frame.to_wgs84(xy)
    back = frame.to_local(ll)
    assert np.hypot(*(back - xy)[0]) < 0.01


def test_utm_zone_choice() -> None:
    assert LocalFrame.for_lonlat(-77.497, 38.75).crs == "EPSG:32618"
    assert LocalFrame.for_lonlat(151.2, -33.9).crs == "EPSG:32756"


def test_local_distances_are_metres() -> None:
    frame = LocalFrame.for_lonlat(8.5, 47.4)
    a, b = frame.to_local([[8.5, 47.4], [8.5, 47.401]])
    assert abs(np.hypot(*(b - a)) - 111.2) < 0.5  # 0.001 deg of latitude


def test_out_of_range() -> None:
    with pytest.raises(GeometryError):
        LocalFrame.for_lonlat(200.0, 10.0)
