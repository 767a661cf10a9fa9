"""Town layouts: each draws a :class:`~lmpath.demo.blueprint.Blueprint` from a seeded generator.

Layouts are registered in :data:`LAYOUTS` under the name ``make_town(layout=...)`` accepts:

- ``grid``: downtown blocks on a street grid rotated by up to 25 degrees (perimeter blocks of
  gabled and flat roofs, car parks, parks with ponds, a school, a hospital with a roof helipad);
- ``suburb``: curving residential streets, houses with driveways and gardens, a school, a shopping
  centre with a car park and a clinic with a roof helipad, a park with a pond;
- ``industrial``: wide streets, big flat roofs, truck yards with loading bays, staff car parks,
  storage yards, tanks, a retention pond and a company helipad.

Examples
--------
>>> LAYOUTS.names()
('grid', 'industrial', 'suburb')
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from lmpath.demo.blueprint import Blueprint
from lmpath.demo.grid import grid
from lmpath.demo.industrial import industrial
from lmpath.demo.suburb import suburb
from lmpath.registry import Registry

#: A layout: (rng, width_m, height_m) -> Blueprint.
LayoutFn = Callable[[np.random.Generator, float, float], Blueprint]

LAYOUTS: Registry[Blueprint] = Registry("town layout")
LAYOUTS.register("grid")(grid)
LAYOUTS.register("suburb")(suburb)
LAYOUTS.register("industrial")(industrial)

__all__ = ["LAYOUTS", "LayoutFn"]
