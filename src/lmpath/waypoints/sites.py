"""The waypoint stage on a real site: lattice cells, reachable photo points, area-weighted p_i.

:func:`search_waypoints` runs the three steps and keeps the books: every lattice cell's probability
mass (summing to 1 over the searchable area), which cells got photo points (moved or not, one or
more), the mass of the ground each photo point sees first (its waypoint's p), and the mass no
photo sees: the cells no reachable point sees, left out of the mission with one warning, and the
parts of the other cells no reachable photo sees. ``summary.json`` reports ``unreachable_cells``
and ``unreachable_mass`` (all the mass no photo sees); visited mass + unreachable mass = 1.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from shapely.geometry.base import BaseGeometry

from lmpath.errors import GeometryError
from lmpath.types import GeoRaster, Waypoints
from lmpath.waypoints.camera import Footprint
from lmpath.waypoints.lattice import LatticeCells, lattice_cells
from lmpath.waypoints.placement import Placement, place_photo_points
from lmpath.waypoints.voronoi import check_weighting, coarse_prior_warning, part_masses, weigh


@dataclass(frozen=True, eq=False)
class WaypointSet:
    """The search waypoints of one run and the accounting of the ground left out.

    Attributes
    ----------
    waypoints
        Photo points of the reachable cells (a cell may have several, see
        :mod:`lmpath.waypoints.placement`); ``p`` sums to 1 over them, ``ground`` is what each
        photo sees of its cell.
    cells, placement
        Every lattice cell and where it is photographed from.
    mass, sampled_m2
        (n_cells,) probability mass of each cell (sums to 1) and its sampled area.
    photo_mass, photo_sampled_m2
        (n_photos,) mass and sampled area of each photo point's ground (share of the whole).
    photo_index
        (m,) the placement photo of each waypoint.
    weighting
        How ``p`` is made from the masses (``paper`` or ``mass``).
    warnings
        What the stage has to say (a coarse prior).
    """

    waypoints: Waypoints
    cells: LatticeCells
    placement: Placement
    mass: np.ndarray
    sampled_m2: np.ndarray
    photo_mass: np.ndarray
    photo_sampled_m2: np.ndarray
    photo_index: np.ndarray
    weighting: str
    warnings: tuple[str, ...] = ()

    @property
    def cell_index(self) -> np.ndarray:
        """(m,) the cell of each waypoint (repeated for a cell with several photo points)."""
        return self.placement.photo_cell[self.photo_index]

    @property
    def unreachable_cells(self) -> int:
        """Cells with ground to search but no photo point."""
        return len(self.cells) - len(np.unique(self.cell_index))

    @property
    def unreachable_mass(self) -> float:
        """Probability mass no photo of the waypoints sees: the cells left out and the parts of
        the others no reachable photo sees (share of the whole searchable area's)."""
        return float(max(0.0, 1.0 - self.photo_mass[self.photo_index].sum()))

    @property
    def moved_cells(self) -> int:
        """Cells photographed whose first photo point is not their centre."""
        return int(self.placement.moved[np.unique(self.cell_index)].sum())

    @property
    def extra_photos(self) -> int:
        """Photo points beyond one per cell (to see what a moved photo misses)."""
        return len(self.photo_index) - len(np.unique(self.cell_index))

    def without(self, drop: np.ndarray) -> WaypointSet:
        """The set with waypoints ``drop`` (indices into ``waypoints``) left out as unreachable."""
        keep = np.setdiff1d(np.arange(len(self.photo_index)), np.asarray(drop, dtype=np.int64))
        idx = self.photo_index[keep]
        return replace(self, waypoints=self._waypoints(idx), photo_index=idx)

    def _waypoints(self, idx: np.ndarray) -> Waypoints:
        if not len(idx):
            raise GeometryError(
                "no part of the searchable area can be photographed from a point reachable from "
                "the launch point: lower the safety margin or move the launch"
            )
        pl = self.placement
        return Waypoints(
            xy=pl.photo_xy[idx],
            p=weigh(self.photo_mass[idx], self.photo_sampled_m2[idx], self.weighting),
            crs=self.waypoints.crs,
            cell_area_m2=self.photo_sampled_m2[idx],
            ground=pl.photo_ground[idx],
        )

    def unreachable_warning(self) -> str | None:
        """One warning naming the count of the cells left out and the mass lost, if any."""
        k = self.unreachable_cells
        if not k:
            return None
        return (
            f"{k} of {len(self.cells)} photo cell(s) cannot be photographed from any point "
            f"reachable from the launch (inside the fence and the safety margin, outside the "
            f"no-fly zones): left out; with the parts of other cells no reachable photo sees, "
            f"{100 * self.unreachable_mass:.2f} % of the probability"
        )


def search_waypoints(
    area: BaseGeometry,
    reach: BaseGeometry,
    fp: Footprint,
    heatmap: GeoRaster,
    mask: np.ndarray,
    *,
    weighting: str = "paper",
) -> WaypointSet:
    """Cells of the lattice over ``area``, photo points in ``reach``, p_i integrated by area.

    Parameters
    ----------
    area
        The searchable area (fence minus no-fly zones), local frame.
    reach
        Where photo points may sit (``TravelGraph.reachable_region``).
    fp
        The camera footprint: cells are trigger distance x line spacing, photos side x front.
    heatmap, mask
        The prior in the local frame and its searchable pixels.
    weighting
        ``paper`` or ``mass`` (see :mod:`lmpath.waypoints.voronoi`).

    Raises
    ------
    GeometryError
        Nothing reachable can be photographed, or the prior misses the area.
    """
    check_weighting(weighting)
    if mask.shape != (heatmap.height, heatmap.width):
        raise GeometryError("area mask and heatmap differ in shape")
    cells = lattice_cells(area, along_m=fp.trigger_distance_m, across_m=fp.line_spacing_m)
    placement = place_photo_points(cells, reach, (fp.side_m, fp.front_m))
    mass, sampled, pmass, psampled = part_masses(
        cells,
        placement.photo_cell,
        placement.photo_ground,
        placement.whole,
        heatmap,
        mask,
        area=area,
    )
    total = mass.sum()
    if not total > 0:
        if not sampled.sum() > 0:
            raise GeometryError("the searchable area covers no pixel of the heatmap")
        # no mass anywhere: uniform by area (the prior stage warned)
        mass, pmass = sampled.copy(), psampled.copy()
        total = mass.sum()
    mass, pmass = mass / total, pmass / total
    warn = coarse_prior_warning(heatmap, min(fp.trigger_distance_m, fp.line_spacing_m))
    idx = np.arange(len(placement.photo_cell))
    dummy = Waypoints(np.empty((0, 2)), np.empty(0), heatmap.crs)
    out = WaypointSet(
        waypoints=dummy,
        cells=cells,
        placement=placement,
        mass=mass,
        sampled_m2=sampled,
        photo_mass=pmass,
        photo_sampled_m2=psampled,
        photo_index=idx,
        weighting=weighting,
        warnings=() if warn is None else (warn,),
    )
    return replace(out, waypoints=out._waypoints(idx))
