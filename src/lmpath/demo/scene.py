"""The synthetic demo town: image, ground-truth classes and cars, and a matching QGC ``.plan``.

:func:`make_town` draws a layout (:mod:`lmpath.demo.layouts`), burns it into a class raster and an
overhead RGB image (:mod:`lmpath.demo.render`), places cars by the fixed rule of
:mod:`lmpath.demo.cars` and writes a plan (:mod:`lmpath.demo.plan`). The town lies in UTM zone 32N
(EPSG:32632) on the southern edge of Stuttgart; nothing is downloaded. Same seed and arguments, same
bytes.
"""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from affine import Affine

from lmpath.atomic import write_json, write_text
from lmpath.demo.blueprint import Blueprint
from lmpath.demo.cars import car_count, place_cars
from lmpath.demo.layouts import LAYOUTS
from lmpath.demo.plan import make_plan
from lmpath.demo.render import Grid, burn_classes, render_image
from lmpath.errors import ConfigError
from lmpath.geo.frame import LocalFrame
from lmpath.raster_io import write_geotiff
from lmpath.types import GeoRaster
from lmpath.vocabulary import SurfaceClass

#: CRS of the town and the UTM (easting, northing) of its image's south-west corner.
TOWN_CRS = "EPSG:32632"
TOWN_ORIGIN = (512_000.0, 5_400_000.0)
SIZE_RANGE_M = (200.0, 4000.0)
GSD_RANGE_M = (0.1, 2.0)
MAX_PIXELS = 40_000_000


@dataclass(frozen=True, eq=False)
class Town:
    """A synthetic town with its ground truth.

    Attributes
    ----------
    image
        RGB uint8 (H, W, 3), north up, in :data:`TOWN_CRS`.
    classes
        uint8 (H, W) :class:`~lmpath.vocabulary.SurfaceClass` ids on the same grid; every pixel classed.
    cars_xy
        (n, 2) car centres in the image CRS.
    car_context
        (n,) SurfaceClass id of the ground under each car's centre.
    plan
        A QGC ``.plan`` JSON object: inclusion fence, a no-fly polygon and a no-fly circle, launch.
    seed, layout
        What :func:`make_town` was called with.
    car_heading_deg
        (n,) car headings, degrees counter-clockwise from east.
    car_placement
        (n,) which rule placed each car: ``parking``, ``kerb``, ``driveway`` or ``other``.
    context_image
        With ``make_town(..., context_image=True)``: the same town rendered without its cars
        (same noise; differs from ``image`` only within a pixel or two of a car or its shadow),
        else None.
    """

    image: GeoRaster
    classes: GeoRaster
    cars_xy: np.ndarray
    car_context: np.ndarray
    plan: dict[str, Any]
    seed: int
    layout: str
    car_heading_deg: np.ndarray
    car_placement: np.ndarray
    blueprint: Blueprint | None = None  # the vector town, for its map (map.osm)
    context_image: GeoRaster | None = None

    @property
    def frame(self) -> LocalFrame:
        """The town's metric frame (its UTM zone)."""
        return LocalFrame(self.image.crs)


def _check_args(seed: int, size_m: tuple[float, float], gsd_m: float) -> tuple[float, float]:
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ConfigError(f"demo town seed must be a non-negative integer, got {seed!r}")
    try:
        w, h = (float(v) for v in size_m)
    except (TypeError, ValueError):
        raise ConfigError(
            f"demo town size_m must be (width, height) in metres, got {size_m!r}"
        ) from None
    lo, hi = SIZE_RANGE_M
    if not all(math.isfinite(v) and lo <= v <= hi for v in (w, h)):
        raise ConfigError(
            f"demo town size_m must be within [{lo:g}, {hi:g}] m each, got {size_m!r}"
        )
    glo, ghi = GSD_RANGE_M
    if not (isinstance(gsd_m, int | float) and math.isfinite(gsd_m) and glo <= gsd_m <= ghi):
        raise ConfigError(f"demo town gsd_m must be within [{glo:g}, {ghi:g}] m, got {gsd_m!r}")
    if (w / gsd_m) * (h / gsd_m) > MAX_PIXELS:
        raise ConfigError(
            f"demo town of {w:g} x {h:g} m at {gsd_m:g} m/px exceeds {MAX_PIXELS:,} pixels; "
            "raise gsd_m or shrink size_m"
        )
    return w, h


def make_town(
    seed: int = 0,
    *,
    layout: str = "grid",
    size_m: tuple[float, float] = (600.0, 400.0),
    gsd_m: float = 0.5,
    context_image: bool = False,
) -> Town:
    """Generate the synthetic town for ``seed`` and ``layout`` (deterministic, offline).

    Parameters
    ----------
    seed
        Non-negative integer; the same seed gives the same town, byte for byte.
    layout
        One of :data:`lmpath.demo.layouts.LAYOUTS` (``grid``, ``suburb``, ``industrial``).
    size_m
        (width, height) of the image in metres, each in [200, 4000].
    gsd_m
        Pixel size in metres, in [0.1, 2].
    context_image
        Also render the town without its cars (:attr:`Town.context_image`); ``image`` and the
        rest are the same bytes either way.

    Raises
    ------
    ConfigError
        Unknown layout (the message lists the choices) or an argument out of range.

    Examples
    --------
    >>> town = make_town(3, size_m=(300.0, 200.0), gsd_m=1.0)
    >>> town.image.data.shape, town.image.crs
    ((200, 300, 3), 'EPSG:32632')
    >>> len(town.cars_xy) == len(town.car_context) == 22
    True
    """
    factory = LAYOUTS.get(layout)
    w, h = _check_args(seed, size_m, gsd_m)
    rng_layout, rng_cars, rng_render, rng_plan = (
        np.random.default_rng(s) for s in np.random.SeedSequence(int(seed)).spawn(4)
    )
    wpx, hpx = round(w / gsd_m), round(h / gsd_m)
    bp = factory(rng_layout, wpx * gsd_m, hpx * gsd_m)
    grid = Grid.for_blueprint(bp, gsd_m)
    classes = burn_classes(bp, grid)
    cars = place_cars(bp, grid, classes, rng_cars, car_count(bp.width_m, bp.height_m))
    rng_context = copy.deepcopy(rng_render) if context_image else None
    rgb = render_image(bp, grid, classes, cars.xy, cars.heading, rng_render)
    frame = LocalFrame(TOWN_CRS)
    plan = make_plan(bp, grid, classes, frame, TOWN_ORIGIN, rng_plan)
    ox, oy = TOWN_ORIGIN
    transform = Affine(gsd_m, 0.0, ox, 0.0, -gsd_m, oy + hpx * gsd_m)
    empty = None
    if rng_context is not None:
        bare = render_image(bp, grid, classes, cars.xy, cars.heading, rng_context, draw_cars=False)
        empty = GeoRaster(bare, transform, TOWN_CRS)
    rows, cols = (
        np.floor((grid.height * gsd_m - cars.xy[:, 1]) / gsd_m).astype(int),
        np.floor(cars.xy[:, 0] / gsd_m).astype(int),
    )
    context = classes[rows, cols].astype(np.uint8)
    xy = cars.xy + np.array(TOWN_ORIGIN)
    for a in (xy, context, cars.heading, cars.placement):
        a.setflags(write=False)
    return Town(
        image=GeoRaster(rgb, transform, TOWN_CRS),
        classes=GeoRaster(classes, transform, TOWN_CRS),
        cars_xy=xy,
        car_context=context,
        plan=plan,
        seed=int(seed),
        layout=layout,
        car_heading_deg=cars.heading,
        car_placement=cars.placement,
        blueprint=bp,
        context_image=empty,
    )


def cars_geojson(town: Town) -> dict[str, Any]:
    """The town's cars as a GeoJSON FeatureCollection of WGS84 points (``context`` = class name)."""
    lonlat = town.frame.to_wgs84(town.cars_xy)
    features = []
    for i, ((lon, lat), ctx) in enumerate(zip(lonlat, town.car_context, strict=True)):
        features.append(
            {
                "type": "Feature",
                "geometry": {
                    "type": "Point",
                    "coordinates": [round(float(lon), 9), round(float(lat), 9)],
                },
                "properties": {
                    "id": i,
                    "context": SurfaceClass(int(ctx)).name.lower(),
                    "context_id": int(ctx),
                    "placement": str(town.car_placement[i]),
                    "heading_deg": round(float(town.car_heading_deg[i]), 2),
                },
            }
        )
    return {"type": "FeatureCollection", "features": features}


def _town_map(town: Town, out: Path) -> dict[str, Path]:
    if town.blueprint is None:
        return {}
    from lmpath.demo.osm_map import town_map
    from lmpath.demo.osm_writer import write_osm

    return {"map": write_osm(out / "map.osm", town_map(town.blueprint, town.frame, TOWN_ORIGIN))}


def write_town(town: Town, out_dir: str | Path) -> dict[str, Path]:
    """Write ``image.tif``, ``classes.tif``, ``cars.geojson``, ``demo.plan`` and the town's map
    ``map.osm`` (:mod:`lmpath.demo.osm_map`) into ``out_dir``, atomically.

    Returns the paths under the keys ``image``, ``classes``, ``cars``, ``plan`` and ``map``.
    """
    return write_scene_files(
        out_dir,
        town.image,
        town.classes,
        ("cars", cars_geojson(town)),
        town.plan,
        lambda out: _town_map(town, out),
    )


def write_scene_files(
    out_dir: str | Path,
    image: GeoRaster,
    classes: GeoRaster,
    targets: tuple[str, dict[str, Any]],
    plan: dict[str, Any],
    write_map: Callable[[Path], dict[str, Path]],
) -> dict[str, Path]:
    """Write a demo scene's ``image.tif``, ``classes.tif``, ``<targets>.geojson``, ``demo.plan``
    and its map (``write_map(out)``) into ``out_dir``, each atomically; a folder that cannot be
    written is a :class:`ConfigError` naming it."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ConfigError("demo output path exists and is not a folder", path=out)
    name, layer = targets
    try:
        out.mkdir(parents=True, exist_ok=True)
        return {
            "image": write_geotiff(out / "image.tif", image),
            "classes": write_geotiff(out / "classes.tif", classes),
            name: write_text(out / f"{name}.geojson", json.dumps(layer, indent=1) + "\n"),
            "plan": write_json(out / "demo.plan", plan, indent=4),
            **write_map(out),
        }
    except OSError as exc:
        raise ConfigError(
            f"cannot write the demo scene there: {exc.strerror or exc}", path=out
        ) from None
