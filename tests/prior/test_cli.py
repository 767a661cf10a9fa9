from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from lmpath.cli import cli, main
from lmpath.raster_io import read_geotiff, write_geotiff

from .helpers import utm_image
from .scenes import GSD_M, mini_town


@pytest.fixture()
def town_tif(tmp_path: Path) -> Path:
    img, _ = mini_town()
    raster = utm_image(*img.shape[:2], gsd=GSD_M).with_data(img)
    return write_geotiff(tmp_path / "town.tif", raster)


def test_prior_with_labels_writes_heatmap_labels_and_overlay(
    town_tif: Path, tmp_path: Path
) -> None:
    out = tmp_path / "out" / "heat.tif"
    res = CliRunner().invoke(
        cli,
        [
            "prior", str(town_tif), "--labels", "parking lot=0.9,grass,volcano", "--window-m", "40",
            "--fusion", "weighted", "--out", str(out), "--per-label-dir", str(tmp_path / "lab"),
            "--overlay", str(tmp_path / "o.png"),
        ],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    assert "unsupported: volcano" in res.output
    assert "parking lot (0.9)" in res.output
    heat = read_geotiff(out)
    assert heat.data.dtype == np.float32
    assert float(heat.data.sum(dtype=np.float64)) == pytest.approx(1.0, abs=1e-4)
    assert sorted(p.name for p in (tmp_path / "lab").iterdir()) == ["grass.tif", "parking_lot.tif"]
    assert (tmp_path / "o.png").is_file()


def test_usage_and_user_errors_are_one_line_exit_2(
    town_tif: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = str(tmp_path / "h.tif")
    for argv in (
        ["prior", str(town_tif), "--out", out],
        ["prior", str(town_tif), "--labels", "road", "--target", "car", "--out", out],
        ["prior", str(town_tif), "--labels", "road=2", "--out", out],
        ["prior", str(town_tif), "--labels", "road", "--overlap", "1.5", "--out", out],
        ["prior", str(town_tif), "--target", "car", "--segmenter", "context", "--out", out],
        ["prior", str(town_tif), "--target", "car", "--segmenter", "context",
         "--model", str(tmp_path / "missing.npz"), "--out", out],
        ["prior", str(town_tif), "--target", "car", "--segmenter", "learned", "--out", out],
        # an output over the input image (was overwritten: the user's orthophoto lost)
        ["prior", str(town_tif), "--target", "car", "--out", str(town_tif)],
        ["prior", str(town_tif), "--target", "car", "--out", out, "--overlay", str(town_tif)],
        ["prior", str(town_tif), "--target", "car", "--out", out, "--overlay", out],
    ):  # fmt: skip
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
        err = capsys.readouterr().err
        assert err.startswith("lmpath: error:") and err.count("\n") == 1, err
    assert not Path(out).exists()
    assert read_geotiff(town_tif).data.dtype == np.uint8  # still the image


def test_both_segmenters_are_offered() -> None:
    res = CliRunner().invoke(cli, ["prior", "--help"])
    assert res.exit_code == 0
    assert "default" in res.output and "sam3" in res.output


def test_prior_with_target_uses_the_offline_labels(town_tif: Path, tmp_path: Path) -> None:
    res = CliRunner().invoke(
        cli,
        [
            "prior",
            str(town_tif),
            "--target",
            "car",
            "--window-m",
            "40",
            "--out",
            str(tmp_path / "h.tif"),
        ],
    )
    assert res.exit_code == 0, res.output
    assert "labels:" in res.output and (tmp_path / "h.tif").is_file()


def test_prior_with_plan_puts_no_mass_outside_the_fence(tmp_path: Path) -> None:
    from lmpath.demo import make_town
    from lmpath.geo.area import build_search_area
    from lmpath.geo.rasterize import area_mask
    from lmpath.mission import read_plan

    town = make_town(1, size_m=(300.0, 200.0), gsd_m=1.0)
    tif = write_geotiff(tmp_path / "town.tif", town.image)
    plan = tmp_path / "town.plan"
    plan.write_text(json.dumps(town.plan), encoding="utf-8")
    out = tmp_path / "heat.tif"
    res = CliRunner().invoke(
        cli,
        ["prior", str(tif), "--labels", "parking lot,road", "--plan", str(plan), "--out", str(out)],
    )
    assert res.exit_code == 0, res.output
    heat = read_geotiff(out).data
    area = build_search_area(read_plan(plan))  # the town is in its own UTM frame already
    inside = area_mask(town.image, area.area)
    assert 0 < inside.sum() < inside.size
    assert float(heat[~inside].sum()) == 0.0
    assert float(heat[inside].sum(dtype=np.float64)) == pytest.approx(1.0, abs=1e-4)
