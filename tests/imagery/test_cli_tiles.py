from __future__ import annotations

import json
from pathlib import Path

import pytest
import rasterio

from lmpath.cli import main
from lmpath.cli.tiles import tile_token_from_env
from tests.scenes import field_plan, write_antimeridian_plan

from .conftest import TileServer


def _plan(tmp_path: Path) -> Path:
    p = tmp_path / "field.plan"
    p.write_text(json.dumps(field_plan()))
    return p


def _run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    try:
        main(args)
        code = 0
    except SystemExit as exc:
        code = int(exc.code or 0)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_tiles_writes_a_geotiff_then_runs_offline(
    tile_server: TileServer, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan, out, cache = _plan(tmp_path), tmp_path / "img.tif", tmp_path / "cache"
    args = ["tiles", str(plan), "--url", tile_server.template, "--gsd", "1", "--out", str(out)]
    code, stdout, err = _run([*args, "--cache", str(cache)], capsys)
    assert code == 0, err
    assert "wrote" in stdout and "zoom 17" in stdout and "0 cached" in stdout
    with rasterio.open(out) as ds:
        assert ds.crs.to_string() == "EPSG:3857" and ds.count == 3
        # The fence (about 46.9 N 8.55 E, 280 m x 180 m) plus 20 m each side at ~0.8 m/px.
        assert 320 / 0.9 < ds.width < 320 / 0.7 + 10
    n = tile_server.requests()
    code, stdout, err = _run([*args, "--cache", str(cache), "--offline"], capsys)
    assert code == 0, err
    assert f"{n} cached" in stdout and tile_server.requests() == n


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--max-tiles", "1"], "--max-tiles"),
        (["--offline"], "offline: "),
        (["--zoom", "30"], "zoom must be in"),
    ],
)
def test_tiles_errors_are_one_line(
    extra: list[str],
    needle: str,
    tile_server: TileServer,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    gsd = [] if "--zoom" in extra else ["--gsd", "0.3"]
    args = ["tiles", str(_plan(tmp_path)), "--url", tile_server.template, *gsd, *extra]
    code, _, err = _run([*args, "--out", str(tmp_path / "x.tif")], capsys)
    assert code == 2 and needle in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "x.tif").exists()


def test_the_mosaic_never_overwrites_the_plan(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan = _plan(tmp_path)
    text = plan.read_text()
    args = ["tiles", str(plan), "--provider", "esri", "--zoom", "17", "--offline"]
    code, _, err = _run([*args, "--allow-missing", "--out", str(plan)], capsys)
    assert code == 2 and "--out is the input" in err and len(err.strip().splitlines()) == 1, err
    assert plan.read_text() == text  # was a TIFF of blank tiles


def test_a_raster_file_given_as_tile_source_is_named(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    tif = tmp_path / "ortho.tif"
    tif.write_bytes(b"II*\x00")
    args = ["tiles", str(_plan(tmp_path)), "--url", str(tif), "--zoom", "17"]
    code, _, err = _run([*args, "--out", str(tmp_path / "x.tif")], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert "ortho.tif: a raster file is not a tile source" in err and "--imagery" in err


@pytest.mark.parametrize(
    "opts",
    [
        [],
        ["--provider", "esri", "--url", "http://h/{z}/{x}/{y}"],
        ["--provider", "esri", "--gsd", "1", "--zoom", "3"],
    ],
)
def test_tiles_usage(opts: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = _run(["tiles", str(_plan(tmp_path)), *opts, "--out", "x.tif"], capsys)
    assert code == 2 and "give" in err


def test_token_from_environment_stays_secret(
    tile_server: TileServer,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    secret = "tk.NEVERSHOWN"
    monkeypatch.setenv("LMPATH_TILE_TOKEN", secret)
    template = tile_server.template + "?token={token}"
    out, cache = tmp_path / "t.tif", tmp_path / "c"
    args = ["-v", "-v", "tiles", str(_plan(tmp_path)), "--url", template, "--gsd", "2"]
    code, stdout, err = _run([*args, "--out", str(out), "--cache", str(cache)], capsys)
    assert code == 0, err
    assert tile_server.queries[0]["token"] == [secret]
    assert secret not in stdout + err
    for f in [out, *cache.iterdir()]:
        assert secret.encode() not in f.read_bytes()


def test_mapbox_without_token(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("MAPBOX_ACCESS_TOKEN", raising=False)
    code, _, err = _run(
        ["tiles", str(_plan(tmp_path)), "--provider", "mapbox", "--gsd", "1", "--out", "x.tif"],
        capsys,
    )
    assert code == 2 and "MAPBOX_ACCESS_TOKEN" in err


def test_token_choice(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MAPBOX_ACCESS_TOKEN", "pk.m")
    monkeypatch.setenv("LMPATH_TILE_TOKEN", "t.o")
    assert tile_token_from_env("mapbox") == "pk.m"
    assert tile_token_from_env("https://api.mapbox.com/{z}/{x}/{y}?access_token={token}") == "pk.m"
    assert tile_token_from_env("https://h/{z}/{x}/{y}?k={token}") == "t.o"
    assert tile_token_from_env("esri") is None


def test_tiles_across_the_antimeridian_fetch_a_few_tiles(
    tile_server: TileServer, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan, out = write_antimeridian_plan(tmp_path), tmp_path / "am.tif"
    args = ["tiles", str(plan), "--url", tile_server.template, "--zoom", "17", "--out", str(out)]
    code, _, err = _run(args, capsys)
    assert code == 0, err
    xs = {x for (_, x, _) in tile_server.hits}
    # the last column west of 180 and the first east of it, nothing of the rest of the world
    assert xs == {(1 << 17) - 1, 0} and tile_server.requests() <= 12, sorted(tile_server.hits)
    with rasterio.open(out) as ds:
        # 440 m (the fence plus 20 m each side) at ~1.15 m/px; it runs past Mercator's east edge
        assert ds.width < 600 and ds.bounds.right > 20_037_508
