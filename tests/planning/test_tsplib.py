from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lmpath.errors import ConfigError
from lmpath.planning.tsplib import read_tsplib

FULL = np.array([[0, 3, 5, 7], [3, 0, 4, 6], [5, 4, 0, 2], [7, 6, 2, 0]], float)


def _write(tmp_path: Path, fmt: str, values: list[float]) -> Path:
    body = " ".join(str(int(v)) for v in values)
    p = tmp_path / f"{fmt}.tsp"
    p.write_text(
        f"NAME : t\nTYPE: TSP\nDIMENSION: 4\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
        f"EDGE_WEIGHT_FORMAT: {fmt}\nEDGE_WEIGHT_SECTION\n{body}\nEOF\n"
    )
    return p


@pytest.mark.parametrize(
    ("fmt", "idx"),
    [
        ("FULL_MATRIX", None),
        ("LOWER_DIAG_ROW", np.tril_indices(4)),
        ("UPPER_ROW", np.triu_indices(4, 1)),
        ("UPPER_DIAG_ROW", np.triu_indices(4)),
        ("LOWER_ROW", np.tril_indices(4, -1)),
    ],
)
def test_explicit_formats(tmp_path: Path, fmt: str, idx: tuple | None) -> None:
    vals = FULL.ravel() if idx is None else FULL[idx]
    assert np.array_equal(read_tsplib(_write(tmp_path, fmt, list(vals))), FULL)


def test_euc_2d_rounds_to_nearest(tmp_path: Path) -> None:
    p = tmp_path / "e.tsp"
    p.write_text(
        "DIMENSION: 2\nEDGE_WEIGHT_TYPE: EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 1.2 1.2\nEOF\n"
    )
    assert read_tsplib(p)[0, 1] == 2.0  # 1.697 -> 2


def test_att_rounds_up(tmp_path: Path) -> None:
    p = tmp_path / "a.tsp"
    p.write_text("DIMENSION: 2\nEDGE_WEIGHT_TYPE: ATT\nNODE_COORD_SECTION\n1 0 0\n2 10 0\nEOF\n")
    assert read_tsplib(p)[0, 1] == 4.0  # sqrt(10) = 3.16 -> 4


def test_burma14_geo_distance(shared_dir: Path) -> None:
    d = read_tsplib(shared_dir / "mlp" / "burma14.tsp")
    assert d.shape == (14, 14)
    assert d[0, 1] == 153  # TSPLIB's GEO distance between the first two cities


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("DIMENSION: 3\nNODE_COORD_SECTION\n1 0 0\n", "EDGE_WEIGHT_TYPE"),
        ("DIMENSION: 3\nEDGE_WEIGHT_TYPE: EUC_2D\nNODE_COORD_SECTION\n1 0 0\n", "has 1 nodes"),
        ("DIMENSION: 1\nEDGE_WEIGHT_TYPE: MAN_3D\nNODE_COORD_SECTION\n1 0 0\n", "unsupported"),
    ],
)
def test_bad_files_name_the_problem(tmp_path: Path, text: str, match: str) -> None:
    p = tmp_path / "bad.tsp"
    p.write_text(text)
    with pytest.raises(ConfigError, match=match) as err:
        read_tsplib(p)
    assert "bad.tsp" in str(err.value)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="cannot read"):
        read_tsplib(tmp_path / "nope.tsp")
