"""Mission I/O: read a QGroundControl ``.plan``, build and write the search mission as a ``.plan``."""

from lmpath.mission.model import PlanFile, Zone
from lmpath.mission.reader import parse_plan, read_plan
from lmpath.mission.writer import Trigger, build_mission, write_plan

__all__ = ["PlanFile", "Trigger", "Zone", "build_mission", "parse_plan", "read_plan", "write_plan"]
