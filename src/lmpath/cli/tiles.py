"""``lmpath tiles``: fetch, cache and stitch the web map tiles over a plan's fence into a GeoTIFF."""

from __future__ import annotations

from pathlib import Path
from urllib.parse import urlsplit

import click

from lmpath.atomic import check_output_file
from lmpath.cli.app import cli
from lmpath.cli.options import config_option, env, load_params
from lmpath.progress import tqdm_progress


def tile_token_from_env(source: str) -> str | None:
    """The access token for ``source``: ``MAPBOX_ACCESS_TOKEN`` for Mapbox (the provider or a
    template on api.mapbox.com), ``LMPATH_TILE_TOKEN`` for other templates with ``{token}``.
    """
    if source == "mapbox" or (urlsplit(source).hostname or "").endswith("mapbox.com"):
        return env("MAPBOX_ACCESS_TOKEN")
    return env("LMPATH_TILE_TOKEN") if "{token}" in source else None


@cli.command("tiles")
@click.argument("plan_path", metavar="PLAN", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--provider", default=None, help="Tile provider: esri, mapbox (MAPBOX_ACCESS_TOKEN) or google."
)
@click.option(
    "--url",
    "template",
    default=None,
    help="XYZ URL template with {z} {x} {y}, {-y} (TMS) or {q} (quadkey), and {token} "
    "(LMPATH_TILE_TOKEN); or a local .mbtiles file or z/x/y tile folder.",
)
@click.option("--gsd", "gsd_m", type=float, default=None, help="Ground resolution wanted (m/px).")
@click.option("--zoom", type=int, default=None, help="Tile zoom level (instead of --gsd).")
@click.option("--out", "out_path", required=True, type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--cache",
    "cache_dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Tile cache folder (one SQLite file); reruns fetch only what it lacks.",
)
@click.option("--max-tiles", type=int, default=None, help="Refuse mosaics needing more tiles.")
@click.option("--margin", "margin_m", type=float, default=None, help="Margin around the fence (m).")
@click.option("--offline", is_flag=True, default=None, help="Use the cache alone.")
@click.option(
    "--allow-missing", is_flag=True, default=None, help="Leave unfetchable tiles as nodata."
)
@config_option
def tiles_cmd(
    plan_path: Path,
    provider: str | None,
    template: str | None,
    gsd_m: float | None,
    zoom: int | None,
    out_path: Path,
    cache_dir: Path | None,
    max_tiles: int | None,
    margin_m: float | None,
    offline: bool | None,
    allow_missing: bool | None,
    config_path: Path | None,
) -> None:
    """Write the satellite mosaic of PLAN's fence (plus a margin) as an EPSG:3857 GeoTIFF."""
    from lmpath.geo.area import build_search_area
    from lmpath.imagery import write_mosaic
    from lmpath.imagery.mercator import ground_resolution
    from lmpath.mission import read_plan
    from lmpath.pipeline import fence_bounds_lonlat

    if (provider is None) == (template is None):
        raise click.UsageError("give exactly one of --provider NAME or --url TEMPLATE")
    if gsd_m is not None and zoom is not None:
        raise click.UsageError("give --gsd or --zoom, not both")
    source = provider if provider is not None else str(template)
    # before any tile is fetched; never over the plan (or a local tile source)
    check_output_file(out_path, inputs=(plan_path, template, config_path))
    params = load_params(config_path).replace(
        "imagery",
        source=source,
        zoom=zoom,
        gsd_m=gsd_m,
        cache_dir=None if cache_dir is None else str(cache_dir),
        max_tiles=max_tiles,
        margin_m=margin_m,
        offline=offline or None,
        allow_missing=allow_missing or None,
    )
    bounds = fence_bounds_lonlat(build_search_area(read_plan(plan_path)))
    summary = write_mosaic(
        source,
        bounds,
        params.imagery,
        out_path,
        token=tile_token_from_env(source),
        progress=tqdm_progress,
    )
    gsd = ground_resolution((bounds[1] + bounds[3]) / 2, summary.zoom, summary.tile_size)
    click.echo(
        f"wrote {summary.path}: {summary.width} x {summary.height} px, zoom {summary.zoom} "
        f"({gsd:.3f} m/px on the ground), {summary.n_tiles} tiles ({summary.cached} cached, "
        f"{summary.fetched} fetched, {summary.bytes / 1e6:.1f} MB), "
        f"{100 * summary.missing_fraction:.1f} % nodata"
    )
    if summary.attribution:
        click.echo(f"imagery: {summary.attribution}")
