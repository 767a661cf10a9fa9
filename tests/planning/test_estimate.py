from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lmpath.errors import ConfigError, PlanningError, ResourceLimitError
from lmpath.params import Params, PlannerParams
from lmpath.planning import build_problem
from lmpath.planning.estimate import (
    FIXED_BYTES,
    FLOAT32_ABOVE,
    LAZY_ABOVE,
    LAZY_BYTES_PER_NODE,
    available_bytes,
    check_memory,
    entries_per_second,
    matrix_bytes,
    setup_seconds,
)
from lmpath.types import SearchArea

from .conftest import grid_waypoints


def test_bytes_follow_the_matrices_each_planner_holds() -> None:
    assert matrix_bytes(1000, "min-time") == 9 * 1001**2 + FIXED_BYTES
    assert matrix_bytes(FLOAT32_ABOVE + 1, "min-time") == 5 * (FLOAT32_ABOVE + 2) ** 2 + FIXED_BYTES
    assert matrix_bytes(1000, "budget") == (2 * 8 + 32) * 1001**2 + FIXED_BYTES
    assert matrix_bytes(5000, "coverage-tsp") > 5 * matrix_bytes(5000, "min-time")
    assert setup_seconds(2000) > 3 * setup_seconds(1000) > 0
    # on demand above LAZY_ABOVE: linear in m, for min-time and greedy only
    for name in ("min-time", "greedy"):
        assert matrix_bytes(20_000, name) == LAZY_BYTES_PER_NODE * 20_001 + FIXED_BYTES
        assert matrix_bytes(LAZY_ABOVE, name) == 5 * (LAZY_ABOVE + 1) ** 2 + FIXED_BYTES
    assert matrix_bytes(20_000, "min-time") < 0.3 * matrix_bytes(20_000, "lawnmower")
    # the fleet builds the matrices whatever the size: priced dense
    assert matrix_bytes(20_000, "min-time", dense=True) == 5 * 20_001**2 + FIXED_BYTES
    lazy, dense = setup_seconds(20_000, rate=1e7), setup_seconds(20_000, "lawnmower", rate=1e7)
    assert 0 < lazy < 0.01 * dense
    assert setup_seconds(20_000, rate=2e7) == pytest.approx(lazy / 2)
    assert entries_per_second() > 1e5 and entries_per_second() == entries_per_second()


def test_refusal_names_the_estimate_the_limit_and_what_to_change() -> None:
    with pytest.raises(ResourceLimitError) as info:
        check_memory(10_591, PlannerParams(name="lawnmower"), available=1_000_000_000)
    msg = str(info.value)
    assert "~10,591 waypoints need ~0.8 GB" in msg and "--planner min-time" in msg
    assert "70 % of the 1.0 GB available" in msg and "memory_fraction" in msg
    assert "--altitude" in msg and "split the fence" in msg
    assert isinstance(info.value, PlanningError)
    # a planner that needs more is pointed at one that fits
    with pytest.raises(ResourceLimitError, match="--planner min-time"):
        check_memory(5000, PlannerParams(name="coverage-tsp"), available=1_000_000_000)
    assert check_memory(5000, PlannerParams(), available=1_000_000_000) == matrix_bytes(
        5000, "min-time"
    )


def test_memory_fraction_is_a_checked_setting() -> None:
    assert Params().planner.memory_fraction == 0.7
    for bad in (0.0, 1.5):
        with pytest.raises(ConfigError, match="memory_fraction"):
            PlannerParams(memory_fraction=bad)
    tight = PlannerParams(memory_fraction=1e-9)
    with pytest.raises(ResourceLimitError):
        check_memory(100, tight)


def test_available_memory_respects_an_address_space_cap() -> None:
    import resource

    assert available_bytes() > 0
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    with open("/proc/self/statm") as f:
        used = int(f.read().split()[0]) * resource.getpagesize()
    cap = used + 300 * 2**20
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    try:
        assert available_bytes() <= 300 * 2**20
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def test_build_problem_refuses_before_building(square_area: SearchArea) -> None:
    wp = grid_waypoints(square_area, 30.0)
    with pytest.raises(ResourceLimitError, match=f"~{len(wp)} waypoints"):
        build_problem(
            wp,
            square_area,
            PlannerParams(memory_fraction=1e-9),
            speed_m_s=5.0,
            line_spacing_m=30.0,
            footprint_m=(30.0, 20.0),
        )
    assert np.isfinite(matrix_bytes(len(wp), "min-time"))


def test_plan_refused_up_front_one_line_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from tests.cli.runner import run_cli
    from tests.scenes import write_field

    plan, heat = write_field(tmp_path)
    cfg = tmp_path / "tight.toml"
    cfg.write_text("[planner]\nmemory_fraction = 1e-9\n")
    out = tmp_path / "o"
    args = ["plan", str(plan), "--target", "car", "--prior", str(heat), "--config", str(cfg)]
    code, _, err = run_cli([*args, "--out", str(out)], capsys)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1, err
    assert "waypoints need" in lines[0] and "memory_fraction" in lines[0]
    assert not (out / "mission.plan").exists()


def test_pipeline_refuses_before_the_voronoi_cells(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import lmpath.pipeline as pipeline
    from tests.scenes import write_field

    plan, heat = write_field(tmp_path)

    def never(*a: object, **kw: object) -> None:
        raise AssertionError("the Voronoi cells were computed")

    monkeypatch.setattr(pipeline, "search_waypoints", never)  # the cells' probabilities
    params = Params().replace("planner", memory_fraction=1e-9)
    with pytest.raises(ResourceLimitError):
        pipeline.run_plan(plan, "car", params, prior=heat)


def test_a_time_limit_the_setup_cannot_meet_is_refused_at_the_machines_speed(
    caplog: pytest.LogCaptureFixture,
) -> None:
    import logging

    fast, slow = 1e9, 2e5  # matrix entries a second
    with caplog.at_level(logging.WARNING, logger="lmpath"):
        check_memory(100, PlannerParams(time_limit_s=10), available=10**12, rate=slow)
        check_memory(19_200, PlannerParams(time_limit_s=10), available=10**12, rate=fast)
        lawn = PlannerParams(name="lawnmower", time_limit_s=10)
        check_memory(4_000, lawn, available=10**12, rate=fast)
        assert not caplog.records
        # between half the limit and the limit: a warning, no refusal
        rate = setup_seconds(4_000, "lawnmower", rate=1.0) / 7.5  # 7.5 s at this rate
        check_memory(4_000, lawn, available=10**12, rate=rate)
    assert "to set up the route search of the 10 s time limit" in caplog.text
    need = setup_seconds(19_200, "lawnmower", rate=1e7)
    with pytest.raises(ResourceLimitError) as info:
        check_memory(19_200, PlannerParams(name="lawnmower"), available=10**12, rate=1e7)
    msg = str(info.value)
    assert f"~19,200 waypoints need ~{need:.0f} s before planner lawnmower" in msg
    assert "raise --time-limit to" in msg and "--altitude" in msg and "--planner min-time" in msg
    # on demand the same machine sets up min-time in well under the limit
    assert check_memory(19_200, PlannerParams(), available=10**12, rate=1e7) > 0
    # a machine 1000x slower refuses min-time too, naming the option to change
    with pytest.raises(ResourceLimitError, match="raise --time-limit to"):
        check_memory(19_200, PlannerParams(), available=10**12, rate=1e4)
    # estimates under REFUSE_ABOVE_S are never refused
    assert check_memory(500, PlannerParams(time_limit_s=0.01), available=10**12, rate=1e7) > 0


def test_zones_and_concave_fences_price_the_leg_tests(
    square_area: SearchArea, l_area: SearchArea
) -> None:
    from shapely.geometry import box

    from lmpath.planning.estimate import PAIR_WORK, every_pair_tested

    from .conftest import make_area

    convex = make_area(box(0, 0, 300, 300), (), (0.0, 0.0))
    assert every_pair_tested(square_area) and every_pair_tested(l_area)
    assert not every_pair_tested(convex)
    plain = setup_seconds(19_200, rate=1e7)
    zoned = setup_seconds(19_200, rate=1e7, every_pair=True)
    assert zoned == pytest.approx(plain + PAIR_WORK * 19_200 * 19_201 / 2 / 1e7)
    # on demand, a zone's leg tests alone can exceed the limit: refused, the time named
    params = PlannerParams(time_limit_s=10)
    assert check_memory(19_200, params, available=10**12, rate=1e7) > 0
    with pytest.raises(ResourceLimitError, match=f"need ~{zoned:.0f} s"):
        check_memory(19_200, params, available=10**12, rate=1e7, every_pair=True)


def test_plan_refuses_a_time_limit_too_short_for_this_machine_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import lmpath.planning.estimate as estimate
    from tests.cli.runner import run_cli
    from tests.scenes import write_field

    plan, heat = write_field(tmp_path)
    monkeypatch.setattr(estimate, "entries_per_second", lambda: 1.0)  # a very slow machine
    out = tmp_path / "o"
    args = ["plan", str(plan), "--target", "car", "--prior", str(heat), "--time-limit", "5"]
    code, _, err = run_cli([*args, "--out", str(out)], capsys)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1, err
    assert "more than the 5 s time limit" in lines[0] and "raise --time-limit to" in lines[0]
    assert not (out / "mission.plan").exists()
