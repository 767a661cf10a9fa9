"""Options shared by several commands, and the mapping from CLI values onto :class:`Params`."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import click

from lmpath.errors import ConfigError
from lmpath.params import TSP_SOLVERS, Params

F = TypeVar("F", bound=Callable[..., Any])


def config_option(f: F) -> F:
    """``--config PARAMS.toml``."""
    return click.option(
        "--config",
        "config_path",
        type=click.Path(dir_okay=False, path_type=Path),
        default=None,
        help="TOML file with settings (one table per stage); options given here override it.",
    )(f)


def planner_options(f: F) -> F:
    """The planner and travel-model options of issue 3."""
    opts = [
        click.option(
            "--planner",
            default=None,
            help="min-time (default), greedy, paper-ilp, exact, threshold, "
            "budget, lawnmower, coverage-tsp.",
        ),
        click.option(
            "--time-limit", "time_limit_s", type=float, default=None, help="Solver time limit (s)."
        ),
        click.option(
            "--seed", type=int, default=None, help="Random seed (same seed, same mission)."
        ),
        click.option(
            "--restarts",
            type=int,
            default=None,
            help="min-time: GILS-RVND restarts, the search effort (default 10).",
        ),
        click.option(
            "--threshold", type=float, default=None, help="threshold planner: drop p_i < RHO."
        ),
        click.option(
            "--keep-mass",
            type=float,
            default=None,
            help="threshold planner: keep the fewest waypoints holding this probability mass.",
        ),
        click.option(
            "--budget-m", type=float, default=None, help="budget planner: distance budget (m)."
        ),
        click.option(
            "--budget-s", type=float, default=None, help="budget planner: flight-time budget (s)."
        ),
        click.option(
            "--dwell-s", type=float, default=None, help="Hover time at each search waypoint (s)."
        ),
        click.option(
            "--tsp-solver",
            type=click.Choice(TSP_SOLVERS),
            default=None,
            help="coverage-tsp/threshold tours: lkh (reproducible, non-commercial licence), "
            "fast-tsp, or auto (lkh when installed).",
        ),
        *fleet_option_list(),
    ]
    for opt in reversed(opts):
        f = opt(f)
    return f


def fleet_option_list() -> list[Callable[[F], F]]:
    """``--uavs``, ``--battery-s``, ``--swap-s``, ``--p-detect`` (issue 14, the [fleet] table)."""
    return [
        click.option("--uavs", type=int, default=None, help="Drones flying at once (default 1)."),
        click.option(
            "--battery-s",
            type=float,
            default=None,
            help="Usable flight time per battery (s): plan sorties that fly home within it.",
        ),
        click.option(
            "--swap-s", type=float, default=None, help="Battery swap time on the ground (s, 120)."
        ),
        click.option(
            "--p-detect",
            "plan_p_detect",
            type=float,
            default=None,
            help="Plan for a photo finding the target with this probability (may look again).",
        ),
    ]


def apply_fleet_options(params: Params, values: dict[str, Any]) -> Params:
    """Overlay the :func:`fleet_option_list` values onto ``params``."""
    return params.replace(
        "fleet",
        uavs=values.get("uavs"),
        battery_s=values.get("battery_s"),
        swap_s=values.get("swap_s"),
        p_detect=values.get("plan_p_detect"),
    )


def subject_options(f: F) -> F:
    """The lost-person options of issue 16: ``--subject --terrain --eco --ipp --ring-model``."""
    opts = [
        click.option(
            "--subject",
            "subject_name",
            default=None,
            help="Lost-person profile (hiker, child, dementia, ...): H = distance ring x context.",
        ),
        click.option(
            "--terrain",
            type=click.Choice(["flat", "mountainous"]),
            default=None,
            help="ISRID terrain for --subject (default flat).",
        ),
        click.option(
            "--eco",
            type=click.Choice(["temperate", "dry", "urban"]),
            default=None,
            help="ISRID eco-region for --subject (default temperate).",
        ),
        click.option(
            "--ipp",
            default=None,
            help="Initial planning point LAT,LON (default: the plan's launch point).",
        ),
        click.option(
            "--ring-model",
            type=click.Choice(["rings", "lognormal"]),
            default=None,
            help="Distance ring: rings (MapScore's, default) or a lognormal fitted to them.",
        ),
    ]
    for opt in reversed(opts):
        f = opt(f)
    return f


def apply_subject_options(params: Params, values: dict[str, Any]) -> Params:
    """Overlay the :func:`subject_options` values onto ``params``."""
    ipp = parse_lat_lon(values.get("ipp"), option="--ipp")
    return params.replace(
        "subject",
        name=values.get("subject_name"),
        terrain=values.get("terrain"),
        eco=values.get("eco"),
        ring_model=values.get("ring_model"),
        ipp=None if ipp is None else (ipp[1], ipp[0]),
    )


def load_params(config_path: Path | None) -> Params:
    """Params from ``--config`` or the defaults."""
    return Params() if config_path is None else Params.from_toml(config_path)


def apply_planner_options(params: Params, values: dict[str, Any]) -> Params:
    """Overlay the :func:`planner_options` values onto ``params``."""
    keys = (
        "planner",
        "time_limit_s",
        "seed",
        "restarts",
        "threshold",
        "keep_mass",
        "budget_m",
        "budget_s",
        "dwell_s",
        "tsp_solver",
    )
    changes = {("name" if k == "planner" else k): values.get(k) for k in keys}
    return apply_fleet_options(params.replace("planner", **changes), values)


def apply_launch_options(
    params: Params, texts: tuple[str, ...]
) -> tuple[Params, tuple[float, float] | None]:
    """``--launch`` given once: the launch override (lon, lat); several times: ``[fleet] launches``.

    >>> p, ll = apply_launch_options(Params(), ("47.1,8.2", "47.2,8.3"))
    >>> p.fleet.launches, ll
    (((47.1, 8.2), (47.2, 8.3)), None)
    """
    if len(texts) <= 1:
        return params, parse_lat_lon(texts[0]) if texts else None
    pts = []
    for k, text in enumerate(texts):
        ll = parse_lat_lon(text, option=f"--launch #{k + 1}")
        assert ll is not None
        pts.append((ll[1], ll[0]))
    return params.replace("fleet", launches=tuple(pts)), None


def parse_lat_lon(text: str | None, *, option: str = "--launch") -> tuple[float, float] | None:
    """``"LAT,LON"`` -> (lon, lat)."""
    if text is None:
        return None
    try:
        lat_s, lon_s = text.split(",")
        lat, lon = float(lat_s), float(lon_s)
    except ValueError:
        raise ConfigError(f"{option} must be LAT,LON in degrees, got {text!r}") from None
    if not (-90 <= lat <= 90 and -180 <= lon <= 180):
        raise ConfigError(f"{option} out of range: {text!r}")
    return lon, lat


def split_labels(text: str | None) -> tuple[str, ...] | None:
    """``"parking lot, road"`` -> ("parking lot", "road")."""
    if text is None:
        return None
    labels = tuple(s.strip() for s in text.split(",") if s.strip())
    if not labels:
        raise ConfigError("--labels is empty")
    return labels


def env(name: str) -> str | None:
    """An environment variable, None when unset or empty (only the CLI reads the environment)."""
    return os.environ.get(name) or None
