"""Evaluation scenarios: an area, its image, its ground truth and the targets to search for.

Two families:

- ``town``: the built-in synthetic town (:func:`lmpath.demo.make_town`, any seed and layout) with
  its ground-truth cars. Each trial's target is one car drawn at random from the town's cars (the
  paper's "randomly selected car"), by :func:`pick_targets`; the car-placement rule itself lives
  in the demo module and is not touched here.
- ``potsdam``: the 512 x 512 ISPRS Potsdam crop shipped as mmsegmentation test data (5 cm nominal,
  class 5 = car, 4 cars). It is not georeferenced, so it gets a synthetic one: 5 cm pixels, north
  up, its top-left corner at a fixed point in Potsdam (UTM 33N). The crop is 25.6 m x 25.6 m: at a
  normal survey altitude one photo covers it whole, so the scenario uses a low, small-footprint
  setup (``altitude_m`` below) to give the planners a lattice of photo points to order. Targets are
  the crop's cars, one per connected component of class 5 (see :mod:`lmpath.simulation.targets`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from affine import Affine

from lmpath.atomic import write_text
from lmpath.errors import SimulationError
from lmpath.geo.frame import LocalFrame
from lmpath.raster_io import write_geotiff
from lmpath.simulation.targets import sample_from_classes
from lmpath.types import GeoRaster

#: Where the Potsdam crop lies inside the shared data folder.
POTSDAM_CROP = "imagery/mmseg_testdata_isprs_loveda/pseudo_potsdam_dataset"
POTSDAM_NAME = "2_10_0_0_512_512.png"
POTSDAM_CAR_CLASS = 5
POTSDAM_IMPERVIOUS_CLASS = 1
#: Top-left corner of the synthetic georeference (lon, lat): Potsdam, where the tile was flown.
POTSDAM_ORIGIN_LONLAT = (13.0600, 52.4000)
POTSDAM_GSD_M = 0.05


@dataclass(frozen=True, eq=False)
class Scenario:
    """One search scenario, all geometry in the image's CRS.

    Attributes
    ----------
    name
        Short name, e.g. ``town-grid-s0`` or ``potsdam``.
    plan
        QGC ``.plan`` JSON object: fence, no-fly zones and launch.
    image
        RGB image of the area.
    classes
        Ground-truth class raster on the image's grid (or None).
    candidates_xy
        (k, 2) every ground-truth target (cars) the trials draw from.
    survey
        Camera settings the scenario is flown with (``camera``, ``altitude_m``, ``speed_m_s``).
    planner
        Planner settings the scenario needs (e.g. a safety margin that fits a small area).
    notes
        How the ground truth and the setup were chosen, for the report.
    """

    name: str
    plan: dict[str, Any]
    image: GeoRaster
    classes: GeoRaster | None
    candidates_xy: np.ndarray
    survey: dict[str, Any] = field(default_factory=dict)
    planner: dict[str, Any] = field(default_factory=dict)
    notes: str = ""


def pick_targets(
    candidates_xy: np.ndarray, n: int, *, rng: np.random.Generator | int
) -> np.ndarray:
    """``n`` targets drawn uniformly from the candidates: without replacement while they last.

    Examples
    --------
    >>> c = np.arange(10.0).reshape(5, 2)
    >>> len({tuple(p) for p in pick_targets(c, 5, rng=0).tolist()})
    5
    >>> pick_targets(c, 12, rng=0).shape
    (12, 2)
    """
    c = np.asarray(candidates_xy, dtype=np.float64)
    if c.ndim != 2 or c.shape[1] != 2 or len(c) == 0:
        raise SimulationError(f"no candidate targets to draw from (shape {c.shape})")
    if n < 1:
        raise SimulationError(f"number of targets must be >= 1, got {n}")
    gen = np.random.default_rng(rng)
    return c[gen.choice(len(c), size=n, replace=n > len(c))]


def _polygon_plan(
    frame: LocalFrame,
    fence_xy: np.ndarray,
    launch_xy: np.ndarray,
    no_fly_xy: tuple[np.ndarray, ...] = (),
) -> dict[str, Any]:
    """A minimal QGC ``.plan`` (geoFence v2) from local polygons."""

    def latlon(xy: np.ndarray) -> list[list[float]]:
        ll = frame.to_wgs84(xy)
        return [[float(lat), float(lon)] for lon, lat in ll]

    polys = [{"inclusion": True, "polygon": latlon(fence_xy), "version": 1}]
    polys += [{"inclusion": False, "polygon": latlon(nf), "version": 1} for nf in no_fly_xy]
    home = latlon(np.asarray(launch_xy).reshape(1, 2))[0]
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "lmpath",
        "geoFence": {"circles": [], "polygons": polys, "version": 2},
        "mission": {
            "cruiseSpeed": 5,
            "firmwareType": 12,
            "hoverSpeed": 3,
            "items": [],
            "plannedHomePosition": [home[0], home[1], 0],
            "vehicleType": 2,
            "version": 2,
        },
        "rallyPoints": {"points": [], "version": 2},
    }


def _read_png(path: Path) -> np.ndarray:
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as im:
            return np.asarray(im)
    except FileNotFoundError:
        raise SimulationError("no such image", path=path) from None
    except (OSError, UnidentifiedImageError) as exc:
        raise SimulationError(f"not a readable image: {exc}", path=path) from None


def potsdam_scenario(data_dir: str | Path, *, altitude_m: float = 4.0) -> Scenario:
    """The Potsdam crop under ``data_dir`` (the shared ``data`` folder), synthetically georeferenced.

    The default 4 m altitude with the ``dji-mavic-3e`` preset gives a 5.6 m x 4.2 m footprint,
    about 30 photo points over the crop: a stand-in for a zoomed or low-flying camera, chosen so
    that the planners have an order to choose, not because a real mission would fly there.
    """
    root = Path(data_dir) / POTSDAM_CROP
    rgb = _read_png(root / "img_dir" / POTSDAM_NAME)
    ann = _read_png(root / "ann_dir" / POTSDAM_NAME)
    if rgb.ndim != 3 or ann.shape != rgb.shape[:2]:
        raise SimulationError("image and annotation shapes differ", path=root)
    frame = LocalFrame.for_lonlat(*POTSDAM_ORIGIN_LONLAT)
    corner = np.round(frame.to_local([list(POTSDAM_ORIGIN_LONLAT)])[0])
    x0, y0 = float(corner[0]), float(corner[1])
    t = Affine(POTSDAM_GSD_M, 0, x0, 0, -POTSDAM_GSD_M, y0)
    image = GeoRaster(np.ascontiguousarray(rgb[:, :, :3]), t, frame.crs)
    classes = GeoRaster(np.ascontiguousarray(ann), t, frame.crs)
    size = rgb.shape[1] * POTSDAM_GSD_M, rgb.shape[0] * POTSDAM_GSD_M
    inset = 0.25
    fence = np.array(
        [
            [x0 + inset, y0 - size[1] + inset],
            [x0 + size[0] - inset, y0 - size[1] + inset],
            [x0 + size[0] - inset, y0 - inset],
            [x0 + inset, y0 - inset],
        ]
    )
    launch = np.array([x0 + 1.0, y0 - size[1] + 1.0])  # south-west corner
    n_cars = _component_count(ann == POTSDAM_CAR_CLASS)
    cars = sample_from_classes(classes, POTSDAM_CAR_CLASS, n_cars, per="object", rng=0)
    return Scenario(
        name="potsdam",
        plan=_polygon_plan(frame, fence, launch),
        image=image,
        classes=classes,
        candidates_xy=cars,
        survey={"camera": "dji-mavic-3e", "altitude_m": altitude_m, "speed_m_s": 2.0},
        planner={"safety_margin_m": 0.5},  # the default 5 m would eat most of a 25 m crop
        notes=(
            f"ISPRS Potsdam crop 2_10 (512 x 512 px, 5 cm nominal, {n_cars} cars), synthetic "
            f"georeference in {frame.crs}; flown at {altitude_m} m with the dji-mavic-3e preset "
            "(small footprint) at 2 m/s, 0.5 m safety margin; targets: the cars' centroids."
        ),
    )


def _component_count(mask: np.ndarray) -> int:
    from scipy import ndimage

    return int(ndimage.label(mask, structure=np.ones((3, 3), bool))[1])


def town_scenario(seed: int = 0, *, layout: str = "grid", **town_kwargs: Any) -> Scenario:
    """The demo's synthetic town for ``seed`` and ``layout``, with its ground-truth cars."""
    from lmpath.demo import make_town

    town = make_town(seed, layout=layout, **town_kwargs)
    return Scenario(
        name=f"town-{layout}-s{seed}",
        plan=town.plan,
        image=town.image,
        classes=town.classes,
        candidates_xy=np.asarray(town.cars_xy, dtype=np.float64),
        survey={},
        notes=(
            f"synthetic town, layout {layout}, seed {seed}: {len(town.cars_xy)} ground-truth cars "
            "placed by the demo's fixed rule; each trial's target is one of them at random."
        ),
    )


@dataclass(frozen=True)
class ScenarioFiles:
    """A scenario written to disk for the command line."""

    plan: Path
    image: Path
    classes: Path | None
    cars: Path


def write_scenario(scenario: Scenario, folder: str | Path) -> ScenarioFiles:
    """Write the plan, image, class raster and cars (GeoJSON, WGS84) of ``scenario`` to ``folder``."""
    out = Path(folder)
    plan = write_text(out / f"{scenario.name}.plan", json.dumps(scenario.plan, indent=2))
    image = write_geotiff(out / f"{scenario.name}-image.tif", scenario.image)
    classes = None
    if scenario.classes is not None:
        classes = write_geotiff(out / f"{scenario.name}-classes.tif", scenario.classes)
    ll = LocalFrame(scenario.image.crs).to_wgs84(scenario.candidates_xy)
    feats = [
        {
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [float(a), float(b)]},
            "properties": {"id": i},
        }
        for i, (a, b) in enumerate(ll)
    ]
    cars = write_text(
        out / f"{scenario.name}-cars.geojson",
        json.dumps({"type": "FeatureCollection", "features": feats}),
    )
    return ScenarioFiles(plan, image, classes, cars)
