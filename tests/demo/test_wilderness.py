"""The wilderness scene: same seed same bytes, the hiker rule, the map as OSM, the demo command."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import shapely

from lmpath.demo.wilderness import (
    N_HIKERS,
    hikers_geojson,
    make_wilderness,
    place_hikers,
    write_wilderness,
)
from lmpath.errors import ConfigError
from lmpath.subjects.isrid import FIND_SHARES
from lmpath.subjects.ring import RING_SHARES, DistanceRing
from tests.cli.runner import run_ok

SMALL = {"size_m": (800.0, 600.0), "gsd_m": 2.0}


@pytest.fixture(scope="module")
def scene() -> object:
    return make_wilderness(3, **SMALL)


def test_same_seed_same_bytes(tmp_path: Path, scene: object) -> None:
    a = write_wilderness(scene, tmp_path / "a")  # type: ignore[arg-type]
    b = write_wilderness(make_wilderness(3, **SMALL), tmp_path / "b")
    for key in ("image", "classes", "hikers", "plan", "map"):
        assert a[key].read_bytes() == b[key].read_bytes(), key
    c = make_wilderness(4, **SMALL)
    assert not np.array_equal(c.hikers_xy, scene.hikers_xy)  # type: ignore[attr-defined]


def test_hikers_and_plan(scene: object) -> None:
    w = scene
    assert len(w.hikers_xy) == N_HIKERS  # type: ignore[attr-defined]
    x0, y0, x1, y1 = w.image.bounds  # type: ignore[attr-defined]
    xy = w.hikers_xy  # type: ignore[attr-defined]
    assert ((xy[:, 0] > x0) & (xy[:, 0] < x1) & (xy[:, 1] > y0) & (xy[:, 1] < y1)).all()
    assert set(w.hiker_feature) <= set(FIND_SHARES)  # type: ignore[attr-defined]
    home = w.plan["mission"]["plannedHomePosition"]  # type: ignore[attr-defined]
    assert home[:2] == pytest.approx(list(w.ipp_latlon), abs=1e-8)  # type: ignore[attr-defined]
    gj = hikers_geojson(w)  # type: ignore[arg-type]
    assert len(gj["features"]) == N_HIKERS


def test_placement_keeps_both_published_marginals() -> None:
    # every feature everywhere in a 3 x 3 km scene with the IPP at its south-west corner
    scene = shapely.box(0, 0, 3000, 3000)
    regions = dict.fromkeys(FIND_SHARES, scene)
    ring = DistanceRing((0.5, 1.0, 2.0, 4.0))
    xy, feats = place_hikers(regions, (0.0, 0.0), ring, scene, np.random.default_rng(0), 4000)
    shares = np.array([feats.count(k) for k in FIND_SHARES]) / len(feats)
    expect = np.array(list(FIND_SHARES.values())) / sum(FIND_SHARES.values())
    assert shares == pytest.approx(expect, abs=0.03)
    # hikers per unit area in each ring (inside the scene) follow the ring's density
    d = np.hypot(xy[:, 0], xy[:, 1])
    edges = ring.edges_m
    dens = []
    for k in range(4):  # the 75-95 % ring reaches beyond the scene
        band = (
            shapely.Point(0, 0)
            .buffer(edges[k + 1], quad_segs=64)
            .difference(shapely.Point(0, 0).buffer(edges[k], quad_segs=64))
        )
        n = ((d >= edges[k]) & (d < edges[k + 1])).sum()
        dens.append(n / band.intersection(scene).area)
    want = [RING_SHARES[k] / (np.pi * (edges[k + 1] ** 2 - edges[k] ** 2)) for k in range(4)]
    ratio = np.array(dens) / np.array(want)
    assert ratio / ratio[0] == pytest.approx([1.0, 1.0, 1.0, 1.0], rel=0.15)


def test_no_room_for_hikers_is_an_error() -> None:
    scene = shapely.box(0, 0, 100, 100)
    far = dict.fromkeys(FIND_SHARES, shapely.box(5000, 5000, 5001, 5001))
    with pytest.raises(ConfigError, match="no room"):
        place_hikers(far, (0, 0), DistanceRing((0.5, 1.0, 2.0, 4.0)), scene,
                     np.random.default_rng(0), 3)  # fmt: skip


def test_map_reads_back_as_osm(tmp_path: Path, scene: object) -> None:
    osmium = pytest.importorskip("osmium")
    path = write_wilderness(scene, tmp_path / "s")["map"]  # type: ignore[arg-type]
    tags: list[dict[str, str]] = []
    for obj in osmium.FileProcessor(str(path)):
        if obj.is_way() or obj.is_relation():
            tags.append(dict(obj.tags))
    found = {(k, v) for t in tags for k, v in t.items()}
    for want in (("highway", "path"), ("waterway", "stream"), ("natural", "water"),
                 ("amenity", "parking"), ("building", "hut"), ("natural", "wood")):  # fmt: skip
        assert want in found, want


def test_demo_wilderness_end_to_end(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "w"
    run_ok(
        ["demo", "--scene", "wilderness", "--size", "800x600", "--time-limit", "2",
         "--out", str(out)],
        capsys,
    )  # fmt: skip
    s = json.loads((out / "summary.json").read_text())
    subj = s["prior"]["subject"]
    assert subj["name"] == "hiker" and subj["ipp_from"] == "--ipp"
    assert subj["context"] == "map find shares"
    assert s["prior"]["context"]["source"].endswith("map.osm")
    assert 0 < subj["fence_mass_of_ring"] < 1 and s["label_source"] == "isrid-find-locations"
    assert s["camera"]["altitude_m"] == 80.0
    for name in ("report.html", "scene/map.osm", "scene/hikers.geojson", "scene/demo.plan"):
        assert (out / name).is_file(), name
    html = (out / "report.html").read_text()
    assert "lost hikers of the wilderness scene" in html and "coverage-tsp" in html
    assert "distance ring x map find shares" in html


def test_demo_wilderness_search_ends_on_its_iterations_not_the_clock(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """The demo's min-time gets a cap it does not reach (the default 30 s stopped its ~400 cells on
    the clock, so the mission depended on the machine); ``--time-limit`` still wins."""
    import lmpath.cli.demo as demo_cli

    seen: list[tuple[float, int]] = []

    def capture(
        out_dir: Path, scene_dir: Path, wild: object, target: str, params: Any, *a: Any
    ) -> None:
        seen.append((params.planner.time_limit_s, params.planner.restarts))

    monkeypatch.setattr(demo_cli, "_demo_wilderness_run", capture)
    for extra in ([], ["--time-limit", "2"]):
        args = ["demo", "--scene", "wilderness", "--size", "800x600", "--out"]
        run_ok([*args, str(tmp_path / f"w{len(seen)}"), *extra], capsys)
    assert seen == [(demo_cli.WILDERNESS_TIME_LIMIT_S, 3), (2.0, 3)]
    assert demo_cli.WILDERNESS_TIME_LIMIT_S >= 600
