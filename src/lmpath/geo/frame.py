"""The local metric frame all planning happens in: the UTM zone of the fence (pyproj)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pyproj import CRS, Transformer
from pyproj.aoi import AreaOfInterest
from pyproj.database import query_utm_crs_info

from lmpath.errors import GeometryError


@dataclass(frozen=True)
class LocalFrame:
    """A projected CRS in metres and its transforms to and from WGS84 (lon, lat order).

    Examples
    --------
    >>> f = LocalFrame.for_lonlat(13.4, 52.5)
    >>> f.crs
    'EPSG:32633'
    >>> back = f.to_wgs84(f.to_local([[13.4, 52.5]]))
    >>> bool(abs(back[0, 0] - 13.4) < 1e-9)
    True
    """

    crs: str
    _fwd: Transformer = field(init=False, repr=False, compare=False)
    _inv: Transformer = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "_fwd", Transformer.from_crs("EPSG:4326", self.crs, always_xy=True)
        )
        object.__setattr__(
            self, "_inv", Transformer.from_crs(self.crs, "EPSG:4326", always_xy=True)
        )

    @classmethod
    def for_lonlat(cls, lon: float, lat: float) -> LocalFrame:
        """The UTM zone (WGS84 datum) that holds (lon, lat)."""
        if not (-180.0 <= lon <= 180.0 and -90.0 <= lat <= 90.0):
            raise GeometryError(f"coordinate out of range: lon={lon}, lat={lat}")
        if abs(lat) > 84.0:
            return cls("EPSG:3413" if lat > 0 else "EPSG:3031")  # polar stereographic
        infos = query_utm_crs_info(
            datum_name="WGS 84",
            area_of_interest=AreaOfInterest(lon, lat, lon, lat),
        )

        # The zone whose central meridian is nearest, in case of overlap at a boundary.
        def off_centre(info: object) -> float:
            aou = getattr(info, "area_of_use", None)
            return abs((aou.west + aou.east) / 2 - lon) if aou is not None else float("inf")

        best = min(infos, key=off_centre)
        return cls(CRS.from_authority(best.auth_name, best.code).to_string())

    def to_local(self, lonlat: np.ndarray | list[list[float]]) -> np.ndarray:
        """WGS84 (lon, lat) points, shape (n, 2), to local metres, shape (n, 2)."""
        a = np.asarray(lonlat, dtype=np.float64).reshape(-1, 2)
        x, y = self._fwd.transform(a[:, 0], a[:, 1])
        return np.column_stack([x, y])

    def to_wgs84(self, xy: np.ndarray | list[list[float]]) -> np.ndarray:
        """Local metres, shape (n, 2), to WGS84 (lon, lat), shape (n, 2)."""
        a = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        lon, lat = self._inv.transform(a[:, 0], a[:, 1])
        return np.column_stack([lon, lat])
