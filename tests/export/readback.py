"""Read exported files back with their real parsers and compare them with the ``mission.plan``.

Used by the tests and runnable on any ``lmpath plan`` / ``lmpath demo`` output folder:
``python -m tests.export.readback OUT_DIR`` prints what each parser read and the largest
position error against ``mission.plan``.
"""

from __future__ import annotations

import io
import json
import sys
import zipfile
from pathlib import Path
from typing import Any

from tests.export.helpers import metres, plan_waypoints
from tests.export.wpml_spec import check_kmz


def readback(out: Path) -> dict[str, dict[str, Any]]:
    """Per format: number of waypoints read and the largest error (m); raises on any mismatch."""
    from fastkml import kml
    from pymavlink import mavwp

    items = json.loads((out / "mission.plan").read_text())["mission"]["items"]
    expected = plan_waypoints(items)
    report: dict[str, dict[str, Any]] = {}

    def compare(name: str, got: list[tuple[float, float]]) -> None:
        if len(got) != len(expected):
            raise AssertionError(f"{name}: {len(got)} waypoints, the plan has {len(expected)}")
        err = max((metres(g, e[:2]) for g, e in zip(got, expected, strict=True)), default=0.0)
        if err >= 0.1:
            raise AssertionError(
                f"{name}: a waypoint is {err:.3f} m off (>= 0.1 m) or out of order"
            )
        report[name] = {"waypoints": len(got), "max_error_m": err}

    loader = mavwp.MAVWPLoader()
    loader.load(str(out / "mission.waypoints"))
    rows = [loader.wp(i) for i in range(1, loader.count())]
    commands = [w.command for w in rows]
    if commands != [it["command"] for it in items]:
        raise AssertionError("waypoints: pymavlink read other commands than the plan's")
    compare("waypoints", [(w.y, w.x) for w in rows if w.command == 16])

    doc = kml.KML.from_string((out / "mission.kml").read_bytes()).features[0]
    folders = {f.name: f for f in doc.features}
    compare("kml", [pm.geometry.coords[0][:2] for pm in folders["Waypoints"].features])

    problems, read = check_kmz((out / "mission.kmz").read_bytes())
    if problems:
        raise AssertionError("kmz: " + "; ".join(problems))
    for name in ("wpmz/template.kml", "wpmz/waylines.wpml"):
        compare(f"kmz {name}", list(read[name]["points"]))  # type: ignore[arg-type]
    with zipfile.ZipFile(io.BytesIO((out / "mission.kmz").read_bytes())) as zf:
        report["kmz wpmz/waylines.wpml"]["bytes"] = len(zf.read("wpmz/waylines.wpml"))

    gj = json.loads((out / "mission.geojson").read_text())
    compare("geojson", [tuple(f["geometry"]["coordinates"]) for f in gj["features"][1:]])
    return report


if __name__ == "__main__":
    for fmt, row in readback(Path(sys.argv[1])).items():
        print(
            f"{fmt:24s} "
            + "  ".join(
                f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items()
            )
        )
