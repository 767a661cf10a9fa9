"""``lmpath replan``: plan the next mission(s) after part of a search was flown (issue 14)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from lmpath.cli.app import cli, echo_warnings
from lmpath.cli.options import (
    apply_launch_options,
    apply_planner_options,
    config_option,
    load_params,
    planner_options,
)


@cli.command("replan")
@click.argument("plan_path", metavar="PLAN", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--prior",
    "prior_path",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="The probability GeoTIFF the flown search was planned on (e.g. its heatmap.tif).",
)
@click.option(
    "--flown",
    "flown_path",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="What was flown: our mission .plan (with --reached), a GeoJSON of photo points, "
    "or a PX4 .ulg.",
)
@click.option(
    "--reached", type=int, default=None, help="With a .plan: index of the last item reached."
)
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False, path_type=Path))
@click.option(
    "--launch",
    multiple=True,
    help="Start of the next mission(s) LAT,LON; several times: one drone per launch point.",
)
@click.option("--altitude", "altitude_m", type=float, default=None, help="Flight altitude (m).")
@click.option("--speed", "speed_m_s", type=float, default=None, help="Cruise speed (m/s).")
@click.option("--camera", default=None, help="Camera preset.")
@planner_options
@config_option
def replan_cmd(
    plan_path: Path,
    prior_path: Path,
    flown_path: Path,
    reached: int | None,
    out_dir: Path,
    launch: tuple[str, ...],
    altitude_m: float | None,
    speed_m_s: float | None,
    camera: str | None,
    config_path: Path | None,
    **planner_values: Any,
) -> None:
    """Posterior of the prior after the FLOWN photos missed (x (1 - P) each), then plan on it."""
    from lmpath.replan.run import run_replan

    params = load_params(config_path)
    params = params.replace("survey", altitude_m=altitude_m, speed_m_s=speed_m_s, camera=camera)
    params = apply_planner_options(params, planner_values)
    params, launch_lonlat = apply_launch_options(params, launch)
    outcome, paths, n = run_replan(
        plan_path,
        prior_path,
        flown_path,
        params,
        out_dir,
        reached=reached,
        launch_lonlat=launch_lonlat,
    )
    echo_warnings(outcome.warnings)
    r = outcome.route
    click.echo(
        f"{n} flown photos, p_detect {params.fleet.p_detect}: posterior in posterior.tif; next "
        f"{r.planner}: expected time to find {r.expected_time_s:.0f} s (under the posterior)"
    )
    click.echo(f"outputs in {out_dir}/: " + ", ".join(p.name for p in paths.values()))
