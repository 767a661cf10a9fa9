"""Read the mission items of a QGroundControl ``.plan``: what the vehicle is told to do, in order.

:func:`~lmpath.mission.read_plan` reads the fence, home and vehicle and leaves ``mission.items``
uninterpreted (lmpath writes a new list). Exporting a mission needs the items themselves, so they
are read here, beside it, without changing what ``read_plan`` does.

Only QGC ``SimpleItem`` objects (one MAVLink ``MISSION_ITEM`` each, 7 params; mission version 1
files store params 1-4 and a ``coordinate`` ``[lat, lon, alt]``) are read. QGC's
``ComplexItem`` (survey, corridor scan, structure scan) holds its generated items under
``TransectStyleComplexItem.Items``; those are read in order too, so a survey plan exports as the
waypoints QGC would upload. Anything else is a :class:`~lmpath.errors.PlanFileError` naming the
item.

Examples
--------
>>> items = parse_mission_items({"mission": {"items": [
...     {"type": "SimpleItem", "command": 16, "frame": 3,
...      "params": [0, 0, 0, None, 47.0, 8.0, 50.0], "autoContinue": True, "doJumpId": 1}]}})
>>> items[0].command, items[0].lat, items[0].lon, items[0].alt
(16, 47.0, 8.0, 50.0)
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lmpath.errors import PlanFileError


@dataclass(frozen=True)
class MissionItem:
    """One MAVLink mission item as a ``.plan`` stores it.

    Attributes
    ----------
    command
        ``MAV_CMD`` number.
    frame
        ``MAV_FRAME`` number (2: no position, 3: altitude above home, 0: AMSL, ...).
    params
        The seven params; QGC's ``null`` (NaN: "leave unchanged") is ``math.nan``.
    autocontinue
        Whether the vehicle goes on to the next item by itself.
    """

    command: int
    frame: int
    params: tuple[float, float, float, float, float, float, float]
    autocontinue: bool = True

    @property
    def lat(self) -> float:
        """Param 5 (latitude for positioned items)."""
        return self.params[4]

    @property
    def lon(self) -> float:
        """Param 6 (longitude for positioned items)."""
        return self.params[5]

    @property
    def alt(self) -> float:
        """Param 7 (altitude for positioned items)."""
        return self.params[6]


def read_mission_items(path: str | Path) -> tuple[MissionItem, ...]:
    """The mission items of a ``.plan`` file, in flight order.

    Raises
    ------
    PlanFileError
        The file cannot be read, is not JSON, or an item is malformed (the message says which).
    """
    p = Path(path)
    try:
        obj = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise PlanFileError("no such file", path=p) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise PlanFileError(f"cannot read the file: {exc}", path=p) from exc
    except json.JSONDecodeError as exc:
        raise PlanFileError(f"not a JSON file: {exc.msg} at line {exc.lineno}", path=p) from None
    return parse_mission_items(obj, source=str(p))


def parse_mission_items(obj: object, *, source: str = "<plan>") -> tuple[MissionItem, ...]:
    """The items of a decoded ``.plan`` object (``mission.items``); see the module docstring."""
    if not isinstance(obj, dict) or not isinstance(obj.get("mission"), dict):
        raise PlanFileError("mission: missing (not a QGC .plan?)", path=source)
    raw = obj["mission"].get("items", [])
    if not isinstance(raw, list):
        raise PlanFileError("mission.items: must be a JSON array", path=source)
    out: list[MissionItem] = []
    for i, item in enumerate(raw):
        out.extend(_items(item, f"mission.items[{i}]", source))
    return tuple(out)


def _items(item: object, where: str, source: str) -> list[MissionItem]:
    if not isinstance(item, dict):
        raise PlanFileError(f"{where}: must be a JSON object", path=source)
    kind = item.get("type")
    if kind == "SimpleItem":
        return [_simple(item, where, source)]
    if kind == "ComplexItem":
        inner = item.get("TransectStyleComplexItem", {}).get("Items")
        if not isinstance(inner, list):
            name = item.get("complexItemType", "complex item")
            raise PlanFileError(
                f"{where}: a {name} without generated items; open and re-save the plan in QGC",
                path=source,
            )
        out: list[MissionItem] = []
        for j, sub in enumerate(inner):
            out.extend(_items(sub, f"{where}.TransectStyleComplexItem.Items[{j}]", source))
        return out
    raise PlanFileError(f"{where}: unknown item type {kind!r}", path=source)


def _simple(item: dict[str, Any], where: str, source: str) -> MissionItem:
    params = item.get("params")
    coordinate = item.get("coordinate")
    if isinstance(params, list) and len(params) == 4 and isinstance(coordinate, list):
        params = params + coordinate  # mission version 1: params 1-4, then [lat, lon, alt]
    if not isinstance(params, list) or len(params) != 7:
        raise PlanFileError(f"{where}.params: must be a list of 7 numbers", path=source)
    values = []
    for k, v in enumerate(params):
        if v is None:
            values.append(math.nan)
        elif isinstance(v, int | float) and not isinstance(v, bool):
            values.append(float(v))
        else:
            raise PlanFileError(f"{where}.params[{k}]: must be a number or null", path=source)
    command, frame = item.get("command"), item.get("frame")
    for name, value in (("command", command), ("frame", frame)):
        if isinstance(value, bool) or not isinstance(value, int):
            raise PlanFileError(f"{where}.{name}: must be an integer", path=source)
    assert isinstance(command, int) and isinstance(frame, int)
    return MissionItem(
        command=command,
        frame=frame,
        params=(values[0], values[1], values[2], values[3], values[4], values[5], values[6]),
        autocontinue=bool(item.get("autoContinue", True)),
    )
