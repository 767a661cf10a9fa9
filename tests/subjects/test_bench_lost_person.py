"""bench/lost_person.py on a tiny authored CSV: R near 1 for a find by the IPP, 0 for uniform."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from types import ModuleType

import pytest

BENCH = Path(__file__).resolve().parents[2] / "bench" / "lost_person.py"
CSV = """case,ipp_lat,ipp_lon,find_lat,find_lon,watershed,subject_category,eco_region,terrain,distance_mi
near,31.0,-110.0,31.001,-110.0,0,Hiker,Dry,Flat,0.07
far,31.0,-110.0,31.11,-110.0,0,Dementia,Dry,Flat,7.6
gone,31.0,-110.0,31.5,-110.0,0,Hiker,Dry,Flat,34.5
"""


def _bench() -> ModuleType:
    spec = importlib.util.spec_from_file_location("lost_person_bench", BENCH)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_bench_scores_ring_and_uniform(tmp_path: Path) -> None:
    cases = tmp_path / "cases.csv"
    cases.write_text(CSV)
    out = tmp_path / "out.json"
    _bench().main(["--cases", str(cases), "--cell-m", "50", "--json", str(out), "--expected"])
    res = json.loads(out.read_text())
    ring = {r["case"]: r for r in res["models"]["ring"]["records"]}
    assert ring["near"]["R"] > 0.95 and ring["near"]["ring"] == 1
    assert (
        ring["far"]["R"] < 0
        and ring["far"]["ring"] == 5
        and ring["far"]["row"] == "dementia/dry/flat"
    )
    assert ring["gone"]["R"] is None  # outside the 25 km box: listed, not scored
    assert res["models"]["ring"]["n_scored"] == 2
    assert res["models"]["uniform"]["mean_R"] == pytest.approx(0.0)
    assert 0.5 < res["models"]["ring"]["mean_R_if_table_holds"] < 1.0


def test_ring_decomposition_reproduces_the_scored_mean(tmp_path: Path) -> None:
    # the split by ring is exact: sum_k share_k R_k equals the mean of the cases' R, and the
    # "table held" figure equals the one --expected gives
    cases = tmp_path / "cases.csv"
    cases.write_text(CSV)
    out = tmp_path / "out.json"
    args = ["--cases", str(cases), "--model", "ring", "--cell-m", "50", "--json", str(out)]
    _bench().main([*args, "--expected", "--by-ring"])
    res = json.loads(out.read_text())
    dec = res["ring_decomposition"]
    assert dec["n_scored"] == res["models"]["ring"]["n_scored"] == 2
    assert dec["mean_R_found"] == pytest.approx(res["models"]["ring"]["mean_R"], abs=2e-4)
    assert dec["mean_R_if_table_holds"] == pytest.approx(
        res["models"]["ring"]["mean_R_if_table_holds"], abs=2e-4
    )
    gap = dec["mean_R_found"] - dec["mean_R_if_table_holds"]
    assert sum(dec["gap_by_ring"]) == pytest.approx(gap, abs=1e-3)
    assert dec["rows"]["hiker/dry/flat"]["found_share"][0] == 1.0  # "near" lies in ring 1
