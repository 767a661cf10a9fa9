"""``lmpath prior --context``: the map prior alone over a plan's fence, or fused with an image's."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lmpath.demo import make_town, write_town
from lmpath.raster_io import read_geotiff
from tests.cli.runner import run_cli, run_ok


@pytest.fixture(scope="module")
def scene(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    return write_town(make_town(3, size_m=(240.0, 200.0), gsd_m=1.0), tmp_path_factory.mktemp("s"))


def test_map_prior_alone_over_the_plan(
    scene: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "heat.tif"
    args = [
        "prior",
        "--context",
        str(scene["map"]),
        "--plan",
        str(scene["plan"]),
        "--target",
        "car",
    ]
    text = run_ok([*args, "--out", str(out), "--per-label-dir", str(tmp_path / "labels")], capsys)
    heat = read_geotiff(out)
    assert heat.data.dtype == np.float32 and heat.crs == "EPSG:32632"
    assert float(heat.data.sum(dtype=np.float64)) == pytest.approx(1.0, abs=1e-4)
    assert "© OpenStreetMap contributors" in text and "parking lot" in text
    assert (tmp_path / "labels" / "map_parking_lot.tif").is_file()


def test_image_and_map_fused(
    scene: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    base = [
        "prior",
        str(scene["image"]),
        "--plan",
        str(scene["plan"]),
        "--labels",
        "parking lot,road",
    ]
    run_ok([*base, "--out", str(tmp_path / "img.tif")], capsys)
    run_ok(
        [
            *base,
            "--context",
            str(scene["map"]),
            "--context-weight",
            "1",
            "--out",
            str(tmp_path / "map.tif"),
        ],
        capsys,
    )
    text = run_ok(
        [
            *base,
            "--context",
            str(scene["map"]),
            "--context-weight",
            "0.5",
            "--out",
            str(tmp_path / "mix.tif"),
        ],
        capsys,
    )
    img, map_, mix = (read_geotiff(tmp_path / f"{n}.tif").data for n in ("img", "map", "mix"))
    assert "fused: 0.5 x image prior + 0.5 x map prior" in text
    np.testing.assert_allclose(mix, 0.5 * img + 0.5 * map_, atol=1e-7)
    assert not np.allclose(img, map_)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--target", "car"], "give an IMAGE, --context, or both"),
        (["--target", "car", "--context", "x.osm"], "needs --plan"),
    ],
)
def test_user_errors(
    args: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _, err = run_cli(["prior", *args, "--out", str(tmp_path / "h.tif")], capsys)
    assert code == 2 and message in err and "Traceback" not in err
