"""Per-stage settings that compose into one :class:`Params`, loadable from a TOML file.

Each stage owns one small frozen dataclass that validates itself. A TOML file has one table per
stage (``[camera]``, ``[imagery]``, ...); every key is optional, unknown keys are an error.

Examples
--------
>>> p = Params.from_toml_text("[planner]\\nname = 'threshold'\\n")
>>> p.planner.name
'threshold'
>>> Params().planner.name
'min-time'
"""

from __future__ import annotations

import dataclasses
import tomllib
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lmpath.errors import ConfigError
from lmpath.params_check import build_section, type_problem
from lmpath.params_check import check as _check
from lmpath.params_search import (  # noqa: F401  (re-exported: lmpath.params is the one import)
    PLANNER_OPTIONS,
    PLANNERS_KNOWN,
    TSP_SOLVERS,
    FleetParams,
    PlannerParams,
)


@dataclass(frozen=True)
class SurveyParams:
    """Camera and flight geometry (QGC CameraCalc semantics)."""

    camera: str = "dji-mavic-3e"
    altitude_m: float = 40.0
    front_overlap: float = 0.0
    side_overlap: float = 0.0
    speed_m_s: float = 10.0
    cell_weighting: str = "paper"  # "paper": mean density of the Voronoi cell; "mass": its mass

    def __post_init__(self) -> None:
        _check(
            self.cell_weighting in ("paper", "mass"),
            "survey",
            "cell_weighting must be 'paper' or 'mass'",
        )
        _check(
            0 < self.altitude_m <= 1000,
            "survey",
            f"altitude_m must be in (0, 1000], got {self.altitude_m}",
        )
        _check(
            0 < self.speed_m_s <= 100,
            "survey",
            f"speed_m_s must be in (0, 100], got {self.speed_m_s}",
        )
        for name in ("front_overlap", "side_overlap"):
            v = getattr(self, name)
            _check(0 <= v < 1, "survey", f"{name} must be in [0, 1), got {v}")


@dataclass(frozen=True)
class ImageryParams:
    """Where the satellite image comes from."""

    source: str = ""  # a path, a provider name (esri, mapbox, google) or an XYZ URL template
    gsd_m: float | None = 0.5
    zoom: int | None = None
    cache_dir: str | None = None
    max_tiles: int = 2500
    offline: bool = False
    allow_missing: bool = False
    margin_m: float = 20.0
    tile_size: int | None = None  # None: the provider's (512 for @2x templates, else 256)
    concurrency: int = 16  # tile requests in flight
    timeout_s: float = 15.0  # per tile request
    retries: int = 4  # after the first attempt, on timeouts, 5xx, 429 and undecodable bodies
    backoff_s: float = 0.5  # first retry wait; doubles each retry, with jitter

    def __post_init__(self) -> None:
        _check(self.max_tiles > 0, "imagery", "max_tiles must be positive")
        _check(
            self.tile_size in (None, 256, 512),
            "imagery",
            f"tile_size must be 256 or 512, got {self.tile_size}",
        )
        _check(1 <= self.concurrency <= 64, "imagery", "concurrency must be in [1, 64]")
        _check(self.timeout_s > 0, "imagery", "timeout_s must be positive")
        _check(0 <= self.retries <= 20, "imagery", "retries must be in [0, 20]")
        _check(self.backoff_s >= 0, "imagery", "backoff_s must be >= 0")
        _check(self.gsd_m is None or self.gsd_m > 0, "imagery", "gsd_m must be positive")
        _check(self.zoom is None or 0 <= self.zoom <= 24, "imagery", "zoom must be in [0, 24]")
        _check(self.margin_m >= 0, "imagery", f"margin_m must be >= 0, got {self.margin_m}")


@dataclass(frozen=True)
class LabelParams:
    """How the target word becomes context labels."""

    llm: str = "offline"
    model: str = "gpt-4o-mini"
    base_url: str | None = None
    n_labels: int = 4
    override: tuple[str, ...] = ()
    cache_dir: str | None = None
    timeout_s: float = 30.0
    similarity: str = "auto"  # unseen targets in the offline table: "auto", "embedding", "string"
    retries: int = 3  # extra attempts on 429, 5xx, timeouts and dropped connections
    backoff_s: float = 1.0  # first retry delay; doubles each time (a Retry-After header wins)

    def __post_init__(self) -> None:
        _check(
            1 <= self.n_labels <= 12, "labels", f"n_labels must be in [1, 12], got {self.n_labels}"
        )
        _check(self.timeout_s > 0, "labels", f"timeout_s must be positive, got {self.timeout_s}")
        _check(
            self.similarity in ("auto", "embedding", "string"),
            "labels",
            f"similarity must be 'auto', 'embedding' or 'string', got {self.similarity!r}",
        )
        _check(0 <= self.retries <= 10, "labels", f"retries must be in [0, 10], got {self.retries}")
        _check(self.backoff_s >= 0, "labels", f"backoff_s must be >= 0, got {self.backoff_s}")


@dataclass(frozen=True)
class PriorParams:
    """Segmentation over sliding windows and fusion into the heatmap."""

    segmenter: str = "default"
    model: str | None = None
    window_m: float = 100.0
    overlap: float = 0.75
    fusion: str = "sum"
    score_threshold: float = 0.3
    mask_threshold: float = 0.5
    workers: int = 1
    batch_size: int = 4  # windows per model forward pass (learned segmenters)
    device: str | None = None  # "cuda", "cpu", ...; None: CUDA when present
    # share of the probability spread uniformly over the searchable area, for a prior that is not
    # fully trusted (SAR's "rest of area"); 0 uses the prior as it is
    uniform_share: float = 0.0
    # weight of the target itself as evidence (compact objects of its size, or the learned
    # backend's mask of the target word), for imagery taken just before the flight; 0: context only
    target_evidence: float = 0.0

    def __post_init__(self) -> None:
        _check(self.window_m > 0, "prior", "window_m must be positive")
        _check(
            0 <= self.target_evidence <= 1,
            "prior",
            f"target_evidence must be in [0, 1], got {self.target_evidence}",
        )
        _check(
            0 <= self.uniform_share < 1,
            "prior",
            f"uniform_share must be in [0, 1), got {self.uniform_share}",
        )
        for name in ("score_threshold", "mask_threshold"):
            v = getattr(self, name)
            _check(0 <= v <= 1, "prior", f"{name} must be in [0, 1], got {v}")
        _check(self.batch_size >= 1, "prior", "batch_size must be >= 1")
        _check(0 <= self.overlap < 1, "prior", f"overlap must be in [0, 1), got {self.overlap}")
        _check(self.workers >= 1, "prior", "workers must be >= 1")


@dataclass(frozen=True)
class ContextParams:
    """Map context (OpenStreetMap or a labelled vector file) and its fusion with the image prior."""

    source: str = ""  # "osm" (Overpass), a .osm/.osm.pbf/.osm.bz2 or .geojson/.gpkg path; "" none
    # fused = (1 - weight) * image prior + weight * map prior (both sum to 1); ignored without imagery
    weight: float = 0.5
    gsd_m: float = 1.0  # grid of the map prior when there is no imagery
    overpass_url: str = "https://overpass-api.de/api/interpreter"
    timeout_s: float = 60.0  # the Overpass [timeout:N]; the HTTP read waits 15 s longer
    cache_dir: str | None = None
    offline: bool = False  # Overpass: answer from the cache alone
    retries: int = 1  # after a 429/504, at most this many more requests
    min_wait_s: float = 30.0  # the least wait before a retry (Retry-After wins when longer)

    def __post_init__(self) -> None:
        _check(0 <= self.weight <= 1, "context", f"weight must be in [0, 1], got {self.weight}")
        _check(0 < self.gsd_m <= 50, "context", f"gsd_m must be in (0, 50], got {self.gsd_m}")
        _check(self.timeout_s > 0, "context", "timeout_s must be positive")
        _check(0 <= self.retries <= 3, "context", f"retries must be in [0, 3], got {self.retries}")
        _check(self.min_wait_s >= 0, "context", "min_wait_s must be >= 0")


@dataclass(frozen=True)
class MissionParams:
    """How the mission is written."""

    # "photo": a capture at each search waypoint, holding [planner] dwell_s there;
    # "distance": a distance trigger at the camera's trigger distance for the whole route.
    trigger: str = "photo"

    def __post_init__(self) -> None:
        _check(
            self.trigger in ("photo", "distance"),
            "mission",
            "trigger must be 'photo' or 'distance'",
        )


EXPORT_FORMATS = ("kmz", "waypoints", "kml", "geojson")
RC_LOST_ACTIONS = ("goBack", "hover", "landing")


@dataclass(frozen=True)
class ExportParams:
    """Extra mission files for other ground stations (``lmpath plan --export``, ``lmpath export``)."""

    formats: tuple[str, ...] = ()  # written beside mission.plan: kmz, waypoints, kml, geojson
    drone: str = "mavic-3e"  # DJI preset for kmz (lmpath.export.drones)
    rc_lost_action: str = "goBack"  # DJI action when the remote-control link is lost

    def __post_init__(self) -> None:
        _check(
            isinstance(self.formats, tuple) and all(isinstance(f, str) for f in self.formats),
            "export",
            'formats must be a list of format names, e.g. ["kmz", "kml"]',
        )
        bad = [f for f in self.formats if f not in EXPORT_FORMATS]
        _check(not bad, "export", f"unknown format(s) {bad}; choose from {list(EXPORT_FORMATS)}")
        _check(
            self.rc_lost_action in RC_LOST_ACTIONS,
            "export",
            f"rc_lost_action must be one of {list(RC_LOST_ACTIONS)}",
        )


@dataclass(frozen=True)
class SubjectParams:
    """Lost-person search (issue 16): the subject profile and the distance ring around the IPP.

    ``name`` "" means no subject unless the target word names one (``"lost hiker"``).
    """

    name: str = ""
    terrain: str = "flat"  # flat | mountainous (ISRID)
    eco: str = "temperate"  # temperate | dry | urban (ISRID eco-region domain)
    ipp: tuple[float, float] | None = None  # (lat, lon) of the IPP; None: the plan's launch point
    ring_model: str = "rings"  # rings (MapScore's) | lognormal (fitted to the percentiles)
    context_weight: float = 1.0  # H = ring x ((1 - w) + w x context / mean(context))
    # with a map (--context) the map wins over imagery and each find feature holds its ISRID
    # share of the finds (lmpath.subjects.find_context): shares (over the area, times the ring) |
    # ring-shares (in each distance ring) | weights: the share as a per-pixel label weight of the
    # image / map prior (the rule before issue 16's follow-up)
    context_rule: str = "shares"

    def __post_init__(self) -> None:
        _check(
            self.terrain in ("flat", "mountainous"),
            "subject",
            f"terrain must be flat or mountainous, got {self.terrain!r}",
        )
        _check(
            self.eco in ("temperate", "dry", "urban"),
            "subject",
            f"eco must be temperate, dry or urban, got {self.eco!r}",
        )
        _check(
            self.ring_model in ("rings", "lognormal"),
            "subject",
            f"ring_model must be rings or lognormal, got {self.ring_model!r}",
        )
        _check(
            0 <= self.context_weight <= 1,
            "subject",
            f"context_weight must be in [0, 1], got {self.context_weight}",
        )
        _check(
            self.context_rule in ("shares", "ring-shares", "weights"),
            "subject",
            f"context_rule must be shares, ring-shares or weights, got {self.context_rule!r}",
        )
        if self.ipp is not None:
            ok = len(self.ipp) == 2 and -90 <= self.ipp[0] <= 90 and -180 <= self.ipp[1] <= 180
            _check(ok, "subject", f"ipp must be [lat, lon] in degrees, got {self.ipp!r}")


@dataclass(frozen=True)
class Params:
    """All settings of one run."""

    survey: SurveyParams = field(default_factory=SurveyParams)
    imagery: ImageryParams = field(default_factory=ImageryParams)
    labels: LabelParams = field(default_factory=LabelParams)
    prior: PriorParams = field(default_factory=PriorParams)
    planner: PlannerParams = field(default_factory=PlannerParams)
    mission: MissionParams = field(default_factory=MissionParams)
    subject: SubjectParams = field(default_factory=SubjectParams)
    export: ExportParams = field(default_factory=ExportParams)
    context: ContextParams = field(default_factory=ContextParams)
    fleet: FleetParams = field(default_factory=FleetParams)

    @classmethod
    def from_toml_text(cls, text: str, *, source: str = "<toml>") -> Params:
        """Parse settings from TOML text."""
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"not valid TOML: {exc}", path=source) from None
        return cls.from_dict(data, source=source)

    @classmethod
    def from_toml(cls, path: str | Path) -> Params:
        """Load settings from a TOML file."""
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8")
        except OSError as exc:
            raise ConfigError(f"cannot read: {exc.strerror}", path=p) from None
        return cls.from_toml_text(text, source=str(p))

    @classmethod
    def from_dict(cls, data: dict[str, Any], *, source: str = "<dict>") -> Params:
        """Build from a dict of tables; unknown tables or keys raise :class:`ConfigError`."""
        kinds: dict[str, Any] = {f.name: f.default_factory for f in dataclasses.fields(cls)}
        unknown = set(data) - set(kinds)
        if unknown:
            raise ConfigError(
                f"unknown section(s) {sorted(unknown)}; known: {sorted(kinds)}", path=source
            )
        parts: dict[str, Any] = {
            name: build_section(kinds[name], data.get(name, {}), name, source) for name in kinds
        }
        return cls(**parts)

    def replace(self, section: str, **changes: Any) -> Params:
        """A copy with some fields of one section changed (None values are ignored)."""
        changes = {k: v for k, v in changes.items() if v is not None}
        if not changes:
            return self
        current = getattr(self, section)
        hints = typing.get_type_hints(type(current))
        for key, value in changes.items():
            problem = type_problem(value, hints.get(key, Any))
            if problem:
                raise ConfigError(f"[{section}] {key} must be {problem}, got {value!r}")
        try:
            new = dataclasses.replace(current, **changes)
        except TypeError as exc:
            raise ConfigError(f"[{section}] {exc}") from None
        return dataclasses.replace(self, **{section: new})
