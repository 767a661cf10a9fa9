"""Read TSPLIB ``.tsp`` files into a distance matrix (for benchmarks and library users).

Supported: EUC_2D, ATT, GEO (TSPLIB's formula, PI = 3.141592, RRR = 6378.388) and EXPLICIT with
FULL_MATRIX, LOWER_DIAG_ROW, UPPER_ROW, UPPER_DIAG_ROW or LOWER_ROW; headers ``KEY: v`` or ``KEY : v``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lmpath.errors import ConfigError


def _nint(x: np.ndarray) -> np.ndarray:
    return np.floor(x + 0.5)


def _geo(coords: np.ndarray) -> np.ndarray:
    deg = np.trunc(coords)
    rad = 3.141592 * (deg + 5.0 * (coords - deg) / 3.0) / 180.0
    lat, lon = rad[:, 0], rad[:, 1]
    q1 = np.cos(lon[:, None] - lon[None, :])
    q2 = np.cos(lat[:, None] - lat[None, :])
    q3 = np.cos(lat[:, None] + lat[None, :])
    arg = np.clip(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3), -1.0, 1.0)
    d = np.trunc(6378.388 * np.arccos(arg) + 1.0)
    np.fill_diagonal(d, 0.0)
    return d


def _explicit(fmt: str, values: np.ndarray, n: int, path: Path) -> np.ndarray:
    d = np.zeros((n, n))
    if fmt == "FULL_MATRIX":
        need = n * n
        if len(values) < need:
            raise ConfigError(
                f"EDGE_WEIGHT_SECTION holds {len(values)} values, need {need}", path=path
            )
        return values[:need].reshape(n, n).astype(float)
    tri = {
        "LOWER_DIAG_ROW": np.tril_indices(n),
        "UPPER_ROW": np.triu_indices(n, 1),
        "UPPER_DIAG_ROW": np.triu_indices(n),
        "LOWER_ROW": np.tril_indices(n, -1),
    }
    if fmt not in tri:
        raise ConfigError(f"unsupported EDGE_WEIGHT_FORMAT {fmt!r}", path=path)
    i, j = tri[fmt]  # numpy yields both triangles row by row, as TSPLIB lists them
    if len(values) < len(i):
        raise ConfigError(
            f"EDGE_WEIGHT_SECTION holds {len(values)} values, need {len(i)}", path=path
        )
    d[i, j] = values[: len(i)]
    d[j, i] = values[: len(i)]
    return d


def parse_tsplib(path: str | Path) -> tuple[dict[str, str], dict[str, list[list[str]]]]:
    """Header (``KEY: value``) and sections (``*_SECTION``, rows of tokens) of a TSPLIB-style file."""
    p = Path(path)
    try:
        lines = p.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError as exc:
        raise ConfigError(f"cannot read: {exc.strerror}", path=p) from None
    head: dict[str, str] = {}
    sections: dict[str, list[list[str]]] = {}
    current: list[list[str]] | None = None
    for raw in lines:
        line = raw.strip()
        if not line or line == "EOF":
            continue
        word = line.split(":", 1)[0].strip().upper()
        if word.endswith("_SECTION"):
            current = sections.setdefault(word, [])
            rest = line.split(":", 1)[1].split() if ":" in line else line.split()[1:]
            if rest:
                current.append(rest)
        elif current is None and ":" in line:
            head[word] = line.split(":", 1)[1].strip()
        elif current is not None:
            current.append(line.split())
    return head, sections


def read_tsplib(path: str | Path) -> np.ndarray:
    """The (n, n) distance matrix of a TSPLIB file, rounded as TSPLIB prescribes.

    Raises
    ------
    ConfigError
        An unreadable file, a missing section or an unsupported edge weight type.
    """
    p = Path(path)
    head, sections = parse_tsplib(p)
    try:
        n = int(head["DIMENSION"])
        kind = head["EDGE_WEIGHT_TYPE"].upper()
    except (KeyError, ValueError):
        raise ConfigError("missing or bad DIMENSION / EDGE_WEIGHT_TYPE header", path=p) from None
    if kind == "EXPLICIT":
        rows = sections.get("EDGE_WEIGHT_SECTION", [])
        vals = np.array([float(v) for r in rows for v in r])
        return _explicit(head.get("EDGE_WEIGHT_FORMAT", "").upper(), vals, n, p)
    rows = sections.get("NODE_COORD_SECTION", [])
    if len(rows) < n:
        raise ConfigError(f"NODE_COORD_SECTION has {len(rows)} nodes, DIMENSION says {n}", path=p)
    xy = np.array([[float(r[1]), float(r[2])] for r in rows[:n]])
    diff = xy[:, None, :] - xy[None, :, :]
    if kind == "EUC_2D":
        return _nint(np.sqrt((diff**2).sum(-1)))
    if kind == "ATT":
        r = np.sqrt((diff**2).sum(-1) / 10.0)
        t = _nint(r)
        return np.where(t < r, t + 1, t)
    if kind == "GEO":
        return _geo(xy)
    raise ConfigError(f"unsupported EDGE_WEIGHT_TYPE {kind!r}", path=p)
