"""The written mission loads in MAVSDK's QGroundControl importer (``MissionRaw``).

MAVSDK (PyPI ``mavsdk`` >= 4, the native binding: no ``mavsdk_server`` process) only hands out a
``MissionRaw`` plugin for a connected system, so a second ``Mavsdk`` instance configured as an
autopilot sends heartbeats over loopback UDP to the ground-station instance. Nothing leaves the
machine.
"""

from __future__ import annotations

import json
import socket
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from lmpath.mission import PlanFile, build_mission, parse_plan, read_plan, write_plan

from .conftest import HOME

mavsdk = pytest.importorskip("mavsdk", reason="MAVSDK (pip install 'mavsdk>=4') is not installed")
if not hasattr(mavsdk, "Configuration"):
    pytest.skip("needs the native MAVSDK binding, mavsdk >= 4", allow_module_level=True)

from mavsdk.plugins.mission_raw import MissionRaw  # noqa: E402

pytestmark = pytest.mark.timeout(30)

HOME_LONLAT = np.array([HOME[1], HOME[0]])
PATH = np.array([HOME_LONLAT, [8.5460, 47.3975], [8.5470, 47.3977], [8.5485, 47.3986], HOME_LONLAT])
FLAGS = np.array([False, True, False, True, False])


def _free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


@pytest.fixture(scope="module")
def importer() -> Iterator[tuple[Any, bool]]:
    """MAVSDK's MissionRaw on a system emulated by a second Mavsdk instance; (plugin, is_ardupilot)."""
    log: list[str] = []

    def quiet(level: Any, message: str, file: str | None, line: int) -> bool:
        log.append(f"{level.name}: {message}")
        return True  # keep MAVSDK's own printing off the test output

    mavsdk.log_subscribe(quiet)
    port = _free_udp_port()
    ground = mavsdk.Mavsdk(
        mavsdk.Configuration.create_with_component_type(mavsdk.ComponentType.GROUND_STATION)
    )
    vehicle = mavsdk.Mavsdk(
        mavsdk.Configuration.create_with_component_type(mavsdk.ComponentType.AUTOPILOT)
    )
    try:
        assert int(ground.add_any_connection(f"udpin://127.0.0.1:{port}")) == 0, log
        assert int(vehicle.add_any_connection(f"udpout://127.0.0.1:{port}")) == 0, log
        system = ground.first_autopilot(10.0)
        assert system is not None, f"no autopilot heartbeat on udp port {port}: {log}"
        is_ardupilot = system.autopilot_type() == mavsdk.Autopilot.ARDUPILOT
        yield MissionRaw(system), is_ardupilot
    finally:
        ground.destroy()
        vehicle.destroy()
        mavsdk.log_unsubscribe()


def _check_import(importer: tuple[Any, bool], path: Path, mission: dict[str, Any]) -> None:
    plugin, is_ardupilot = importer
    data = plugin.import_qgroundcontrol_mission(str(path))
    items = mission["mission"]["items"]
    imported = data.mission_items[1:] if is_ardupilot else data.mission_items  # AP: home first
    assert len(imported) == len(items)
    for seq, (got, want) in enumerate(zip(imported, items, strict=True)):
        assert (got.command, got.frame) == (want["command"], want["frame"]), seq
        params = [np.nan if v is None else v for v in want["params"]]
        np.testing.assert_allclose(
            [got.param1, got.param2, got.param3, got.param4], params[:4], rtol=1e-6
        )
        if want["frame"] == 3:  # lat/lon in 1e-7 degrees
            assert (got.x, got.y) == (round(params[4] * 1e7), round(params[5] * 1e7)), seq
            assert got.z == pytest.approx(params[6])
    fence = mission["geoFence"]
    n_fence = sum(len(p["polygon"]) for p in fence["polygons"]) + len(fence["circles"])
    assert len(data.geofence_items) == n_fence
    assert len(data.rally_items) == len(mission["rallyPoints"]["points"])


@pytest.fixture
def plan(small_plan_obj: dict[str, Any]) -> PlanFile:
    return parse_plan(small_plan_obj)


def test_photo_mission_imports(importer: tuple[Any, bool], plan: PlanFile, tmp_path: Path) -> None:
    m = build_mission(plan, PATH, FLAGS, altitude_m=40.0, speed_m_s=6.0, photo_dwell_s=1.5)
    path = write_plan(tmp_path / "mission.plan", m)
    _check_import(importer, path, m)
    plugin, is_ardupilot = importer
    data = plugin.import_qgroundcontrol_mission(str(path))
    waypoints = [it for it in data.mission_items if it.command == 16][int(is_ardupilot) :]
    lat_lon = np.array([[it.x, it.y] for it in waypoints]) / 1e7
    np.testing.assert_allclose(lat_lon, PATH[1:-1, ::-1], atol=1e-7)


def test_distance_mission_imports(
    importer: tuple[Any, bool], small_plan_obj: dict[str, Any], tmp_path: Path
) -> None:
    small_plan_obj["mission"]["firmwareType"] = 3  # ArduPilot
    m = build_mission(
        parse_plan(small_plan_obj),
        PATH,
        FLAGS,
        altitude_m=50.0,
        speed_m_s=9.0,
        trigger="distance",
        trigger_distance_m=20.0,
    )
    _check_import(importer, write_plan(tmp_path / "mission.plan", m), m)


def test_missions_from_every_shared_plan_import(
    importer: tuple[Any, bool], shared_dir: Path, tmp_path: Path
) -> None:
    for f in sorted((shared_dir / "plans").glob("*.plan")):
        plan = read_plan(f)
        path = np.array([plan.home_lonlat, plan.home_lonlat + 2e-4, plan.home_lonlat])
        m = build_mission(plan, path, np.array([False, True, False]), altitude_m=30, speed_m_s=5)
        out = write_plan(tmp_path / f.name, m, input_path=f)
        assert json.loads(out.read_text()) == m
        _check_import(importer, out, m)


def test_every_fleet_mission_imports(
    importer: tuple[Any, bool], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 14: each ``missions/uav<k>_sortie<j>.plan`` of a 2-drone sortie plan imports."""
    from tests.cli.runner import run_ok

    out = tmp_path / "fleet"
    args = ["demo", "--size", "300x220", "--time-limit", "3", "--restarts", "2"]
    run_ok([*args, "--uavs", "2", "--battery-s", "90", "--out", str(out)], capsys)
    files = sorted((out / "missions").glob("uav*_sortie*.plan"))
    assert len(files) >= 3
    for f in files:
        _check_import(importer, f, json.loads(f.read_text()))


def test_every_mission_of_a_two_launch_fleet_imports(
    importer: tuple[Any, bool], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 14: two ``--launch`` points, sorties: each drone's missions import, from its home."""
    from tests.cli.runner import run_ok
    from tests.cli.test_fleet_cmd import _two_launch_args

    out = tmp_path / "two"
    run_ok([*_two_launch_args(tmp_path), "--battery-s", "150", "--out", str(out)], capsys)
    files = sorted((out / "missions").glob("uav*_sortie*.plan"))
    homes = set()
    for f in files:
        m = json.loads(f.read_text())
        homes.add(tuple(round(x, 6) for x in m["mission"]["plannedHomePosition"][:2]))
        _check_import(importer, f, m)
    assert {f.name[:4] for f in files} == {"uav1", "uav2"} and len(homes) == 2
