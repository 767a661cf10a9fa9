"""``lmpath export``: a mission ``.plan`` as DJI WPML (.kmz), Mission Planner .waypoints, KML or GeoJSON."""

from __future__ import annotations

import logging
from pathlib import Path

import click

from lmpath.cli.app import cli
from lmpath.cli.options import config_option, load_params
from lmpath.errors import ConfigError, ExportError
from lmpath.params import EXPORT_FORMATS, RC_LOST_ACTIONS, Params

log = logging.getLogger("lmpath")


def drone_option(f: click.decorators.FC) -> click.decorators.FC:
    """``--drone NAME``: the DJI preset of a kmz export."""
    from lmpath.export.drones import DRONES

    return click.option(
        "--drone",
        default=None,
        help="DJI preset for .kmz: " + ", ".join(sorted(DRONES)) + " (default mavic-3e).",
    )(f)


def split_formats(text: str | None) -> tuple[str, ...] | None:
    """``"kmz, waypoints"`` -> ("kmz", "waypoints"); unknown names are a :class:`ConfigError`."""
    if text is None:
        return None
    names = tuple(s.strip().lower() for s in text.split(",") if s.strip())
    bad = [n for n in names if n not in EXPORT_FORMATS]
    if bad or not names:
        raise ConfigError(
            f"--export {text!r}: choose from {', '.join(EXPORT_FORMATS)} (comma-separated)"
        )
    return names


def apply_export_options(params: Params, formats: str | None, drone: str | None) -> Params:
    """``--export`` / ``--drone`` onto ``params``; an unknown drone fails before any planning."""
    params = params.replace("export", formats=split_formats(formats), drone=drone)
    if "kmz" in params.export.formats:
        from lmpath.export import get_drone

        get_drone(params.export.drone)
    elif drone is not None:
        log.warning("--drone applies to --export kmz only; ignored")
    return params


@cli.command("export")
@click.argument(
    "plan_path", metavar="MISSION.plan", type=click.Path(dir_okay=False, path_type=Path)
)
@click.option(
    "--to",
    "target",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="Output file; its suffix (.kmz, .waypoints, .kml, .geojson) picks the format.",
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(EXPORT_FORMATS),
    default=None,
    help="Format (overrides the suffix).",
)
@drone_option
@click.option(
    "--rc-lost",
    "rc_lost_action",
    type=click.Choice(RC_LOST_ACTIONS),
    default=None,
    help=".kmz: what the drone does when the remote-control link is lost (default goBack).",
)
@click.option(
    "--waypoints",
    "waypoints_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="waypoints.geojson giving p and visit order (default: the one beside the plan, if any).",
)
@config_option
def export_cmd(
    plan_path: Path,
    target: Path,
    fmt: str | None,
    drone: str | None,
    rc_lost_action: str | None,
    waypoints_path: Path | None,
    config_path: Path | None,
) -> None:
    """Write the mission of MISSION.plan in another ground station's format."""
    from lmpath.atomic import check_output_file
    from lmpath.export import ExportOptions, export_file, format_for, load_mission
    from lmpath.export.io import WAYPOINTS_FILE

    params = load_params(config_path).replace("export", drone=drone, rc_lost_action=rc_lost_action)
    if target.resolve() == plan_path.resolve():
        raise ExportError(
            "refusing to overwrite the input plan; choose another --to path", path=target
        )
    beside = plan_path.with_name(WAYPOINTS_FILE)  # read for p when --waypoints is not given
    check_output_file(
        target, option="--to", inputs=(waypoints_path or beside, config_path)
    )  # a folder, or a path under a file, named plainly
    fmt = format_for(target, fmt)
    if fmt != "kmz" and (drone or rc_lost_action):
        log.warning("--drone and --rc-lost apply to .kmz only; ignored for %s", fmt)
    mission = load_mission(plan_path, waypoints_path=waypoints_path)
    options = ExportOptions(drone=params.export.drone, rc_lost_action=params.export.rc_lost_action)
    path = export_file(mission, target, fmt, options)
    extra = f" for {params.export.drone}" if fmt == "kmz" else ""
    note = (
        ""
        if mission.waypoints is not None or fmt not in ("kml", "geojson")
        else (" (no waypoints.geojson: visit order only, no probabilities)")
    )
    click.echo(
        f"{fmt}{extra}: {len(mission.points_lonlat)} waypoints, "
        f"{int(mission.is_photo.sum())} photo points -> {path}{note}"
    )
