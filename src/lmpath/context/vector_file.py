"""Read labelled features from a user's GIS layer: ``.geojson`` (built in) or ``.gpkg`` (pyogrio).

Every feature needs a ``label`` property naming what it is ("parking lot", "trail", ...); its other
properties travel as tags (``width``, ``lanes`` set a line's drawn width). Coordinates must be WGS84
lon/lat (GeoJSON's CRS84) unless the file names another CRS, which is then transformed.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from pyproj import CRS, Transformer
from pyproj.exceptions import CRSError
from shapely.errors import GeometryTypeError
from shapely.geometry import shape
from shapely.geometry.base import BaseGeometry

from lmpath.context.base import Bounds, MapFeatures, context_sources
from lmpath.context.rules import GeomKind, LabelRule, rule_for
from lmpath.errors import ContextError, require
from lmpath.vocabulary import normalise_label

_KIND: dict[str, GeomKind] = {
    "Polygon": "area",
    "MultiPolygon": "area",
    "LineString": "line",
    "MultiLineString": "line",
    "Point": "point",
    "MultiPoint": "point",
}


def _geojson(p: Path) -> tuple[list[BaseGeometry], list[dict[str, Any]], str | None]:
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ContextError(f"not a readable GeoJSON file: {exc}", path=p) from None
    feats = doc.get("features") if isinstance(doc, dict) else None
    if not isinstance(feats, list):
        raise ContextError("a GeoJSON FeatureCollection is needed", path=p)
    crs = ((doc.get("crs") or {}).get("properties") or {}).get("name")
    geoms, props = [], []
    for i, f in enumerate(feats):
        try:
            geoms.append(shape(f["geometry"]))
        except (KeyError, TypeError, ValueError, AttributeError, GeometryTypeError) as exc:
            raise ContextError(f"feature {i} has no valid geometry ({exc})", path=p) from None
        props.append(dict(f.get("properties") or {}))
    return geoms, props, crs


def _gpkg(p: Path) -> tuple[list[BaseGeometry], list[dict[str, Any]], str | None]:
    raw = require("pyogrio.raw", package="pyogrio", extra="gis")
    try:
        meta, _, wkb, columns = raw.read(str(p))  # type: ignore[attr-defined]
    except Exception as exc:  # pyogrio raises its own DataSourceError family
        raise ContextError(f"not a readable vector file: {exc}", path=p) from None
    names = list(meta.get("fields", []))
    geoms = list(shapely.from_wkb(wkb))
    props = [
        {str(n): col[i] for n, col in zip(names, columns, strict=True)} for i in range(len(geoms))
    ]
    return geoms, props, meta.get("crs")


def _to_lonlat(geoms: list[BaseGeometry], crs: str | None, p: Path) -> list[BaseGeometry]:
    if crs is None:
        return geoms
    try:
        src = CRS.from_user_input(crs)
    except CRSError:
        raise ContextError(f"unknown CRS {crs!r}", path=p) from None
    if src.equals(CRS.from_epsg(4326), ignore_axis_order=True) or src.to_string() in (
        "OGC:CRS84",
        "EPSG:4326",
    ):
        return geoms
    t = Transformer.from_crs(src, "EPSG:4326", always_xy=True)

    def back(xy: np.ndarray) -> np.ndarray:
        x, y = t.transform(xy[:, 0], xy[:, 1])
        return np.column_stack([x, y])

    return list(shapely.transform(np.asarray(geoms, dtype=object), back))


def read_vector_file(path: str | Path, bounds: Bounds | None = None) -> MapFeatures:
    """The labelled features of a ``.geojson``/``.gpkg`` file inside ``bounds`` (all when None).

    Raises
    ------
    ContextError
        Missing or unreadable file, a feature without a ``label``, or coordinates that are not
        lon/lat in a file that names no CRS.
    """
    p = Path(path)
    if not p.is_file():
        raise ContextError("no such vector file", path=p)
    geoms, props, crs = (_gpkg if p.suffix.lower() == ".gpkg" else _geojson)(p)
    geoms = _to_lonlat(geoms, crs, p)
    box = None if bounds is None else shapely.box(*bounds)
    out_g, out_t, out_k = [], [], []
    unknown: set[str] = set()
    for i, (g, pr) in enumerate(zip(geoms, props, strict=True)):
        label = pr.get("label")
        if not isinstance(label, str) or not label.strip():
            raise ContextError(f"feature {i} has no 'label' property", path=p)
        if g is None or g.is_empty or g.geom_type not in _KIND:
            continue
        x0, y0, x1, y1 = g.bounds
        if not (-180 <= x0 <= x1 <= 180 and -90 <= y0 <= y1 <= 90):
            raise ContextError(
                f"feature {i} is not in lon/lat degrees (bounds {g.bounds}); "
                "name the file's CRS or reproject it to EPSG:4326",
                path=p,
            )
        if box is not None and not g.intersects(box):
            continue
        if rule_for(label) is None:
            unknown.add(normalise_label(label))
        out_g.append(g)
        out_t.append({str(k): str(v) for k, v in pr.items() if v is not None and v != ""})
        out_k.append(_KIND[g.geom_type])
    warnings = (
        [f"{p.name}: label(s) outside the shared vocabulary: {', '.join(sorted(unknown))}"]
        if unknown
        else []
    )
    return MapFeatures(tuple(out_g), tuple(out_t), tuple(out_k), str(p), None, tuple(warnings))


@context_sources.register("vector-file")
@dataclass(frozen=True)
class VectorFileSource:
    """A ``.geojson``/``.gpkg`` layer with a ``label`` property per feature."""

    path: str
    name: str = "vector-file"

    def load(self, bounds: Bounds, rules: list[LabelRule]) -> MapFeatures:
        """The file's features inside ``bounds`` (every label; the rules pick)."""
        return read_vector_file(self.path, bounds)
