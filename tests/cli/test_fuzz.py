"""Fuzzing the CLI with bad input (issue 17 item 14): ``.plan`` JSON, prior rasters, TOML settings.

Every run goes through the in-process runner exactly as the console script does. The contract:
no traceback ever (an exception that is not an :class:`~lmpath.errors.LmpathError` escapes the
runner and fails the test), exit 0 or 2 (2 with one ``lmpath: error:`` line). Hypothesis runs
derandomized, so the suite is reproducible; the sizes keep it within a minute.
"""

from __future__ import annotations

import copy
import json
import math
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import rasterio
from affine import Affine
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lmpath.params import Params
from tests.cli.runner import run_cli
from tests.scenes import CRS, ORIGIN, field_plan, write_field

FUZZ = settings(
    max_examples=25,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
#: A quick run: few waypoints (60 m altitude), the greedy planner, a 1 s limit.
QUICK = ["--target", "car", "--planner", "greedy", "--time-limit", "1", "--altitude", "60"]


def _check(code: int, err: str) -> None:
    assert "Traceback" not in err, err
    assert code in (0, 2), (code, err)
    if code == 2:
        errors = [line for line in err.splitlines() if line.startswith("lmpath: error:")]
        assert len(errors) == 1, err


# --- .plan JSON ---------------------------------------------------------------------------------

json_leaf = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**12), 10**12),
    st.floats(allow_nan=False, allow_infinity=False),
    st.text(max_size=8),
)
json_value = st.recursive(
    json_leaf,
    lambda kids: (
        st.lists(kids, max_size=4) | st.dictionaries(st.text(max_size=6), kids, max_size=4)
    ),
    max_leaves=8,
)


def _paths(obj: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every key path into a JSON object."""
    out = [prefix]
    if isinstance(obj, dict):
        for k, v in obj.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out += _paths(v, (*prefix, i))
    return out


@st.composite
def broken_plans(draw: st.DrawFn) -> str:
    """A field plan with a few values replaced, removed or its vertices scrambled; or junk text."""
    kind = draw(st.sampled_from(["replace", "replace", "delete", "vertices", "text"]))
    if kind == "text":
        return draw(st.text(max_size=40))
    plan = copy.deepcopy(field_plan())
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p in _paths(plan) if p]
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = plan
        for k in path[:-1]:
            parent = parent[k]
        if kind == "delete":
            del parent[path[-1]]
        elif kind == "replace":
            parent[path[-1]] = draw(json_value)
        else:  # vertices: repeated, reversed, swapped, moved by up to a degree
            ring = plan["geoFence"]["polygons"][0]["polygon"]
            op = draw(st.sampled_from(["repeat", "reverse", "swap", "move", "drop"]))
            if op == "repeat":
                ring[:] = [ring[0]] * len(ring)
            elif op == "reverse":
                ring.reverse()
            elif op == "swap" and len(ring) > 2:
                ring[1], ring[2] = ring[2], ring[1]
            elif op == "move":
                i = draw(st.integers(0, len(ring) - 1))
                ring[i] = [ring[i][0] + draw(st.floats(-1, 1)), ring[i][1] + draw(st.floats(-1, 1))]
            elif op == "drop" and ring:
                ring.pop()
    return json.dumps(plan)


@FUZZ
@given(text=broken_plans())
def test_fuzzed_plans_never_crash(text: str, capsys: pytest.CaptureFixture[str]) -> None:
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        _, heat = write_field(tmp)
        plan = tmp / "fuzz.plan"
        plan.write_text(text, encoding="utf-8")
        code, _, err = run_cli(
            ["plan", str(plan), *QUICK, "--prior", str(heat), "--out", str(tmp / "o")], capsys
        )
        _check(code, err)


# --- prior rasters ------------------------------------------------------------------------------


@st.composite
def priors(draw: st.DrawFn) -> dict[str, Any]:
    """A prior over the field: odd values, dtypes, resolutions, rotations, bands or no CRS."""
    res = draw(st.sampled_from([1.0, 1.0, 7.0, 100.0, 800.0]))
    h, w = max(1, int(200 / res)), max(1, int(300 / res))
    base = draw(st.sampled_from(["random", "zero", "constant"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**16)))
    data = {"random": rng.random((h, w)), "zero": np.zeros((h, w)), "constant": np.ones((h, w))}[
        base
    ]
    for bad in draw(st.lists(st.sampled_from([np.nan, np.inf, -np.inf, -1.0, 1e30]), max_size=3)):
        data[rng.integers(0, h), rng.integers(0, w)] = bad
    if draw(st.booleans()) and h * w > 4:
        data[: h // 2] = np.nan
    return {
        "data": data,
        "dtype": draw(st.sampled_from(["float32", "float64", "uint8", "int16"])),
        "res": res,
        "rotation": draw(st.sampled_from([0.0, 0.0, 30.0])),
        "bands": draw(st.sampled_from([1, 1, 1, 2])),
        "crs": draw(st.sampled_from([CRS, CRS, "EPSG:4326", None])),
    }


def _write_prior(path: Path, spec: dict[str, Any]) -> None:
    data = spec["data"]
    dtype = np.dtype(spec["dtype"])
    if dtype.kind in "iu":  # integers cannot hold NaN or inf: they wrap as numpy casts them
        with np.errstate(invalid="ignore", over="ignore"):
            data = np.nan_to_num(data, nan=0, posinf=255, neginf=-1)
            data = np.clip(data, np.iinfo(dtype).min, np.iinfo(dtype).max)
    res, h = spec["res"], data.shape[0]
    if spec["crs"] == "EPSG:4326":  # the same field in degrees (about 46.9 N 8.5 E)
        t = Affine(res / 111_000, 0, 8.5, 0, -res / 76_000, 46.92)
    else:
        t = Affine(res, 0, ORIGIN[0], 0, -res, ORIGIN[1] + h * res)
    t = t @ Affine.rotation(spec["rotation"])
    profile = {"driver": "GTiff", "height": h, "width": data.shape[1], "dtype": dtype.name}
    profile |= {"count": spec["bands"], "transform": t}
    if spec["crs"] is not None:
        profile["crs"] = spec["crs"]
    with rasterio.open(path, "w", **profile) as ds:
        for b in range(1, spec["bands"] + 1):
            ds.write(data.astype(dtype), b)


@FUZZ
@given(spec=priors())
def test_fuzzed_priors_never_crash(
    spec: dict[str, Any], capsys: pytest.CaptureFixture[str]
) -> None:
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        plan, _ = write_field(tmp)
        prior = tmp / "fuzz.tif"
        _write_prior(prior, spec)
        code, _, err = run_cli(
            ["plan", str(plan), *QUICK, "--prior", str(prior), "--out", str(tmp / "o")], capsys
        )
        _check(code, err)


# --- TOML settings ------------------------------------------------------------------------------

_TABLES = {name: sorted(vars(getattr(Params(), name))) for name in vars(Params())}
toml_leaf = st.one_of(
    st.booleans(),
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(st.characters(exclude_categories=["Cs"]), max_size=10),  # no lone surrogates
)
#: Plausible numbers and flags get past the range checks, so that values of the wrong kind (a
#: float seed, a true altitude) reach the stages behind the loader.
near_valid = st.one_of(st.floats(0.01, 100), st.integers(0, 100), st.booleans())
toml_value = near_valid | near_valid | toml_leaf | st.lists(toml_leaf, max_size=3)


def _toml(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return (
            "nan"
            if math.isnan(value)
            else ("inf" if value > 0 else "-inf")
            if math.isinf(value)
            else repr(value)
        )
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string is JSON's string syntax for these
    return "[" + ", ".join(_toml(v) for v in value) + "]"


@st.composite
def configs(draw: st.DrawFn) -> str:
    """A TOML file setting a few known keys (now and then an unknown one) to random values."""
    lines: list[str] = []
    tables = st.lists(st.sampled_from(sorted(_TABLES)), min_size=1, max_size=3, unique=True)
    for table in draw(tables):
        lines.append(f"[{table}]")
        keys = draw(st.lists(st.sampled_from([*_TABLES[table], "bogus"]), max_size=3, unique=True))
        lines += [f"{k} = {_toml(draw(toml_value))}" for k in keys]
    return "\n".join(lines) + "\n"


@settings(FUZZ, max_examples=40)
@given(text=configs())
def test_fuzzed_configs_never_crash(text: str, capsys: pytest.CaptureFixture[str]) -> None:
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        plan, heat = write_field(tmp)
        config = tmp / "fuzz.toml"
        config.write_text(text, encoding="utf-8")
        # the quick options override the settings that could make a valid run long; min-time
        # (one restart) rather than greedy, so that the seed is used
        quick = [*QUICK[:2], "--planner", "min-time", "--restarts", "1", *QUICK[4:]]
        args = ["plan", str(plan), *quick, "--prior", str(heat), "--config", str(config)]
        code, _, err = run_cli([*args, "--out", str(tmp / "o")], capsys)
        _check(code, err)
