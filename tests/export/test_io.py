"""The export edge: formats by suffix, one file per mission, nothing written when one refuses."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from lmpath.errors import ConfigError, ExportError
from lmpath.export import EXPORTERS, FlightMission, format_for, write_exports
from lmpath.params import EXPORT_FORMATS


def test_registry_holds_the_four_formats() -> None:
    assert EXPORTERS.names() == tuple(sorted(EXPORT_FORMATS))
    suffixes = {EXPORTERS.create(n).suffix for n in EXPORTERS}
    assert suffixes == {".kmz", ".waypoints", ".kml", ".geojson"}


def test_format_from_suffix_or_name(tmp_path: Path) -> None:
    assert format_for(tmp_path / "a.KMZ") == "kmz"
    assert format_for(tmp_path / "a.waypoints") == "waypoints"
    assert format_for(tmp_path / "a.txt", "kml") == "kml"
    with pytest.raises(ExportError, match="use --format"):
        format_for(tmp_path / "a.txt")
    with pytest.raises(ConfigError, match="unknown export format 'shp'"):
        format_for(tmp_path / "a.kmz", "shp")


def test_several_missions_one_file_each(field_mission: FlightMission, tmp_path: Path) -> None:
    second = dataclasses.replace(field_mission, name="sortie 2")
    paths = write_exports([field_mission, second], tmp_path, ["kmz", "waypoints"])
    assert [p.name for p in paths] == [
        "mission-1.kmz",
        "mission-1.waypoints",
        "mission-2.kmz",
        "mission-2.waypoints",
    ]
    assert [p.name for p in write_exports([field_mission], tmp_path / "one", ["kml"])] == [
        "mission.kml"
    ]


def test_nothing_written_when_a_format_refuses(
    field_mission: FlightMission, tmp_path: Path
) -> None:
    fast = dataclasses.replace(field_mission, speed_m_s=20.0)
    with pytest.raises(ExportError, match="speed 20 m/s"):
        write_exports([fast], tmp_path / "out", ["waypoints", "kml", "kmz"])
    assert not (tmp_path / "out").exists()
    with pytest.raises(ExportError, match="no mission"):
        write_exports([], tmp_path, ["kml"])


def test_export_settings_from_toml() -> None:
    from lmpath.params import Params

    p = Params.from_toml_text('[export]\nformats = ["kmz", "kml"]\ndrone = "m4t"\n')
    assert p.export.formats == ("kmz", "kml") and p.export.drone == "m4t"
    assert Params().export.formats == () and Params().export.rc_lost_action == "goBack"
    for bad, needle in (
        ('formats = "kmz"', "must be a list"),
        ('formats = ["shp"]', "unknown format"),
        ('rc_lost_action = "panic"', "rc_lost_action"),
    ):
        with pytest.raises(ConfigError, match=needle):
            Params.from_toml_text(f"[export]\n{bad}\n")
