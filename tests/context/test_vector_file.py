from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from lmpath.context.vector_file import VectorFileSource, read_vector_file
from lmpath.errors import ContextError

SPACENET = (
    Path(__file__).resolve().parents[2]
    / ".."
    / "shared"
    / "data"
    / "imagery"
    / "spacenet_via_solaris"
)


def _write(path: Path, features: list[dict[str, Any]], crs: str | None = None) -> Path:
    doc: dict[str, Any] = {"type": "FeatureCollection", "features": features}
    if crs:
        doc["crs"] = {"type": "name", "properties": {"name": crs}}
    path.write_text(json.dumps(doc))
    return path


def _feature(coords: Any, label: Any, kind: str = "LineString", **props: Any) -> dict[str, Any]:
    return {
        "type": "Feature",
        "geometry": {"type": kind, "coordinates": coords},
        "properties": {"label": label, **props},
    }


def test_labelled_geojson_reads_with_tags_and_kinds(tmp_path: Path) -> None:
    p = _write(tmp_path / "mine.geojson", [
        _feature([[13.0, 52.0], [13.001, 52.0]], "trail", width=3),
        _feature([[[13.0, 52.0], [13.001, 52.0], [13.001, 52.001], [13.0, 52.0]]], "parking lot", "Polygon"),
        _feature([13.0, 52.0], "helipad", "Point"),
    ])  # fmt: skip
    feats = VectorFileSource(str(p)).load((12.9, 51.9, 13.1, 52.1), [])
    assert feats.kinds == ("line", "area", "point")
    assert feats.tags[0] == {"label": "trail", "width": "3"}
    assert any("helipad" in w for w in feats.warnings)  # outside the shared vocabulary
    assert len(read_vector_file(p, (14.0, 53.0, 14.1, 53.1))) == 0  # bounding box


def test_projected_crs_is_transformed(tmp_path: Path) -> None:
    p = _write(tmp_path / "utm.geojson", [_feature([[500000, 5760000], [500100, 5760000]], "road")],
               crs="urn:ogc:def:crs:EPSG::32633")  # fmt: skip
    (g,) = read_vector_file(p).geoms
    lon, lat = g.coords[0]
    assert lon == pytest.approx(15.0, abs=1e-6) and 51.9 < lat < 52.1


@pytest.mark.parametrize(
    ("features", "crs", "message"),
    [
        ([_feature([[1, 2], [3, 4]], None)], None, "feature 0 has no 'label'"),
        ([_feature([[500000, 5760000], [500100, 5760000]], "road")], None, "not in lon/lat"),
        ([_feature([[1, 2], [3, 4]], "road")], "EPSG:999999", "unknown CRS"),
        ([{"type": "Feature", "geometry": {"type": "Blob"}, "properties": {"label": "road"}}],
         None, "no valid geometry"),
    ],
)  # fmt: skip
def test_bad_vector_files_name_the_fault(
    tmp_path: Path, features: list[dict[str, Any]], crs: str | None, message: str
) -> None:
    p = _write(tmp_path / "bad.geojson", features, crs)
    with pytest.raises(ContextError, match=message) as info:
        read_vector_file(p)
    assert "bad.geojson" in str(info.value)


def test_unreadable_and_missing_files(tmp_path: Path) -> None:
    (tmp_path / "x.geojson").write_text("{not json")
    with pytest.raises(ContextError, match="not a readable GeoJSON"):
        read_vector_file(tmp_path / "x.geojson")
    with pytest.raises(ContextError, match="no such vector file"):
        read_vector_file(tmp_path / "y.geojson")


def test_geopackage_through_pyogrio(tmp_path: Path) -> None:
    pyogrio = pytest.importorskip(
        "pyogrio", reason="GeoPackage reading needs pyogrio (lmpath[gis])"
    )
    import numpy as np
    import shapely

    p = tmp_path / "layer.gpkg"
    geoms = np.array(
        [shapely.to_wkb(shapely.LineString([(13.0, 52.0), (13.001, 52.0)]))], dtype=object
    )
    pyogrio.raw.write(
        p,
        geoms,
        [np.array(["footpath"], dtype=object)],
        ["label"],
        geometry_type="LineString",
        crs="EPSG:4326",
        driver="GPKG",
    )
    feats = read_vector_file(p)
    assert feats.kinds == ("line",) and feats.tags[0]["label"] == "footpath"


def test_spacenet_road_centrelines_read_as_labelled_lines(tmp_path: Path) -> None:
    src = SPACENET / "sample_roads.geojson"
    if not src.is_file():
        pytest.skip("../shared/data/imagery (SpaceNet sample roads) is not present")
    doc = json.loads(src.read_text())
    for f in doc["features"]:
        f["properties"]["label"] = "road"
    p = tmp_path / "roads.geojson"
    p.write_text(json.dumps(doc))
    feats = read_vector_file(p)
    assert len(feats) == 27 and set(feats.kinds) == {"line"}
