"""The embedded demo: a deterministic synthetic town ("PolyCity") with its ground truth and a ``.plan``.

Examples
--------
>>> from lmpath.demo import make_town
>>> town = make_town(0, size_m=(300.0, 200.0), gsd_m=1.0)
>>> town.plan["fileType"], town.image.data.dtype.name
('Plan', 'uint8')
"""

from lmpath.demo.layouts import LAYOUTS
from lmpath.demo.scene import TOWN_CRS, Town, cars_geojson, make_town, write_town

__all__ = ["LAYOUTS", "TOWN_CRS", "Town", "cars_geojson", "make_town", "write_town"]
