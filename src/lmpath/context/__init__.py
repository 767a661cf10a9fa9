"""Map context: a prior from mapped features (OpenStreetMap, a user's GIS layer), no GPU needed.

``map_prior(spec, labels, params, area=...)`` loads the features a ``--context`` value names (the
Overpass API, a ``.osm``/``.osm.pbf`` file, a ``.geojson``/``.gpkg`` with a ``label`` property),
draws each label's mask by its rule (:mod:`lmpath.context.rules`) and returns the normalised map
prior; :func:`fuse_priors` mixes it with an image prior.
"""

from lmpath.context import osm_file, overpass_http, vector_file  # registers the sources
from lmpath.context.base import (
    OSM_ATTRIBUTION,
    ContextSource,
    MapFeatures,
    context_sources,
    source_kind,
)
from lmpath.context.load import fence_grid, map_prior, open_source
from lmpath.context.raster import MapPrior, build_map_prior, fuse_priors, label_masks
from lmpath.context.rules import RULES, LabelRule, line_width_m, rule_for

__all__ = [
    "OSM_ATTRIBUTION",
    "RULES",
    "ContextSource",
    "LabelRule",
    "MapFeatures",
    "MapPrior",
    "build_map_prior",
    "context_sources",
    "fence_grid",
    "fuse_priors",
    "label_masks",
    "line_width_m",
    "map_prior",
    "open_source",
    "osm_file",
    "overpass_http",
    "rule_for",
    "source_kind",
    "vector_file",
]
