"""``lmpath prior``: the exploration heatmap of an image for labels or a target word."""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from lmpath.atomic import check_output_dir, check_output_file
from lmpath.cli.app import cli, echo_warnings
from lmpath.errors import ConfigError, OutputError
from lmpath.params import Params
from lmpath.prior import as_rgb8, build_prior, segmenters, write_prior
from lmpath.prior.fusion import Fusion
from lmpath.progress import tqdm_progress
from lmpath.raster_io import read_geotiff
from lmpath.types import GeoRaster, Label, LabelSet


def parse_labels(text: str) -> LabelSet:
    """``"parking lot=0.9, road"`` -> a LabelSet (weight 1 where none is given).

    >>> parse_labels("parking lot=0.9, road").labels[0]
    Label(label='parking lot', weight=0.9, rationale='')
    """
    labels = []
    for part in (p.strip() for p in text.split(",")):
        if not part:
            continue
        name, _, weight = part.partition("=")
        try:
            labels.append(Label(name.strip(), float(weight) if weight.strip() else 1.0))
        except ValueError as exc:
            raise ConfigError(f"--labels: bad entry {part!r}: {exc}") from None
    if not labels:
        raise ConfigError(f"--labels: no label in {text!r}")
    return LabelSet(target="", labels=tuple(labels), source="cli")


def _target_labels(target: str, params: Params) -> LabelSet:
    from lmpath.labels import get_labels

    return get_labels(target, params.labels, progress=tqdm_progress)


def plan_mask(plan_path: Path, image: GeoRaster) -> np.ndarray:
    """Pixels of ``image`` inside the plan's fence and outside its no-fly zones."""
    import shapely
    from pyproj import Transformer

    from lmpath.geo.area import build_search_area
    from lmpath.geo.rasterize import area_mask
    from lmpath.mission import read_plan

    area = build_search_area(read_plan(plan_path))
    to_image = Transformer.from_crs(area.frame.crs, image.crs, always_xy=True)
    dense = shapely.segmentize(area.area, 5.0)  # metres: keeps edges right after reprojection
    geom = shapely.transform(
        dense, lambda xy: np.column_stack(to_image.transform(xy[:, 0], xy[:, 1]))
    )
    mask = area_mask(image, geom)
    if not mask.any():
        raise ConfigError("the plan's search area does not overlap the image", path=plan_path)
    return mask


@cli.command("prior")
@click.argument(
    "image", required=False, type=click.Path(exists=True, dir_okay=False, path_type=Path)
)
@click.option(
    "--labels",
    "labels_text",
    help='Comma-separated labels, optional weights: "parking lot=0.9,road".',
)
@click.option("--target", help="Target word; labels come from lmpath.labels (offline by default).")
@click.option("--segmenter", type=click.Choice(segmenters.names()), help="Segmentation backend.")
@click.option(
    "--model",
    help="Weights for sam3 or clipseg: a local folder or a hub id (facebook/sam3 is gated); "
    "for context and learned, the model file bench/train_context.py or "
    "bench/train_segmenter.py writes (none is packaged).",
)
@click.option("--window-m", type=float, help="Window side in ground metres (default 100).")
@click.option("--overlap", type=float, help="Window overlap in [0, 1) (default 0.75).")
@click.option("--fusion", type=click.Choice([f.value for f in Fusion]), help="Label fusion rule.")
@click.option("--workers", type=int, help="Processes for the default segmenter.")
@click.option("--target-evidence", type=float,
              help="Weight in [0, 1] of the target itself as evidence (default 0).")  # fmt: skip
@click.option("--context", help="Map context: osm (Overpass) or a .osm/.osm.pbf/.geojson/.gpkg file; "
              "without IMAGE the grid covers --plan's fence.")  # fmt: skip
@click.option("--context-weight", type=float,
              help="With IMAGE: fused = (1 - W) * image prior + W * map prior (default 0.5).")  # fmt: skip
@click.option("--plan", "plan_path", type=click.Path(exists=True, dir_okay=False, path_type=Path),
              help="QGC .plan: only its fence minus no-fly zones carries probability.")  # fmt: skip
@click.option("--config", "config_path", type=click.Path(exists=True, dir_okay=False, path_type=Path),
              help="TOML settings file ([prior], [labels] tables).")  # fmt: skip
@click.option("--out", "out_path", required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="Heatmap GeoTIFF to write (float32).")  # fmt: skip
@click.option("--per-label-dir", type=click.Path(file_okay=False, path_type=Path),
              help="Also write each label's mean mask here.")  # fmt: skip
@click.option("--overlay", "overlay_path", type=click.Path(dir_okay=False, path_type=Path),
              help="Also write an overlay PNG of the heatmap on the image.")  # fmt: skip
def prior_command(
    image: Path | None,
    labels_text: str | None,
    target: str | None,
    segmenter: str | None,
    model: str | None,
    window_m: float | None,
    overlap: float | None,
    fusion: str | None,
    workers: int | None,
    target_evidence: float | None,
    context: str | None,
    context_weight: float | None,
    plan_path: Path | None,
    config_path: Path | None,
    out_path: Path,
    per_label_dir: Path | None,
    overlay_path: Path | None,
) -> None:
    """Build the exploration heatmap of IMAGE and/or --context for --labels or a --target word."""
    if (labels_text is None) == (target is None):
        raise click.UsageError("give exactly one of --labels or --target")
    if image is None and context is None:
        raise click.UsageError("give an IMAGE, --context, or both")
    # every output location is checked before the (long) segmentation
    inputs = (image, plan_path, context, config_path)  # never overwritten by an output
    check_output_file(out_path, inputs=inputs)
    if overlay_path is not None:
        check_output_file(overlay_path, option="--overlay", inputs=inputs)
        if overlay_path.absolute().resolve() == out_path.absolute().resolve():
            raise OutputError("--overlay and --out are one file; give the PNG its own name",
                              path=overlay_path)  # fmt: skip
    if per_label_dir is not None:
        check_output_dir(per_label_dir, option="--per-label-dir")
    params = Params.from_toml(config_path) if config_path else Params()
    params = params.replace(
        "prior", segmenter=segmenter, model=model, window_m=window_m, overlap=overlap,
        fusion=fusion, workers=workers, target_evidence=target_evidence,
    )  # fmt: skip
    if context is not None:
        from lmpath.cli.commands_core import _user_cache

        params = params.replace(
            "context", weight=context_weight,
            cache_dir=params.context.cache_dir or str(_user_cache("osm")),
        )  # fmt: skip
    labels = (
        parse_labels(labels_text)
        if labels_text is not None
        else _target_labels(str(target), params)
    )
    echo_warnings(labels.warnings)
    if image is None:
        from lmpath.cli.context_prior import context_prior
        from lmpath.raster_io import write_geotiff

        heat, extra = context_prior(
            str(context), labels, params, plan_path=plan_path, image_heat=None, mask=None,
            per_label_dir=per_label_dir,
        )  # fmt: skip
        for p in [write_geotiff(out_path, heat, nodata=0.0), *extra]:
            click.echo(f"wrote {p}")
        return
    raster = as_rgb8(read_geotiff(image))
    if context is not None:
        from lmpath.cli.context_prior import metric_image

        raster = metric_image(raster)  # map features are drawn in metres
    mask = plan_mask(plan_path, raster) if plan_path is not None else None
    prior = build_prior(raster, labels, params.prior, mask=mask, progress=tqdm_progress)
    extra = []
    if context is not None:
        import dataclasses

        from lmpath.cli.context_prior import context_prior

        search = mask if mask is not None else raster.valid
        heat, extra = context_prior(
            context, labels, params, plan_path=plan_path, image_heat=prior.heatmap, mask=search,
            per_label_dir=per_label_dir,
        )  # fmt: skip
        prior = dataclasses.replace(prior, heatmap=heat)
    written = (
        write_prior(
            prior, out_path, per_label_dir=per_label_dir, overlay_png=overlay_path, image=raster
        )
        + extra
    )
    click.echo(f"labels: {', '.join(f'{k} ({v:g})' for k, v in prior.weights_used.items()) or '-'}")
    if prior.unsupported:
        click.echo(f"unsupported: {', '.join(prior.unsupported)}")
    click.echo(f"windows: {prior.n_windows}")
    for p in written:
        click.echo(f"wrote {p}")
