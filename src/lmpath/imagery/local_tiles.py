"""Local tile sets: an MBTiles file and a folder of ``z/x/y.ext`` tiles (XYZ rows, or TMS rows when
the folder holds gdal2tiles' ``tilemapresource.xml``).
"""

from __future__ import annotations

import sqlite3
from pathlib import Path
from typing import Protocol

from lmpath.errors import ImageryError
from lmpath.imagery.mercator import Tile, tms_y

_EXTS = (".png", ".jpg", ".jpeg", ".webp")


class LocalTiles(Protocol):
    """A read-only local tile set."""

    label: str
    attribution: str | None

    def zooms(self) -> tuple[int, ...]:
        """Zoom levels present, ascending."""
        ...

    def get(self, tile: Tile) -> bytes | None:
        """The tile's bytes, or None when absent."""
        ...

    def has(self, tile: Tile) -> bool:
        """Whether the tile is present."""
        ...

    def sample(self, z: int) -> bytes | None:
        """Any one tile of zoom ``z`` (to learn the tile size)."""
        ...

    def close(self) -> None:
        """Release resources."""
        ...


class MBTilesReader:
    """Tiles from an MBTiles 1.x file (rows stored TMS-style, flipped on read)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.label = str(self.path)
        try:
            self._db = sqlite3.connect(f"{self.path.resolve().as_uri()}?mode=ro", uri=True)
            meta = dict(self._db.execute("SELECT name, value FROM metadata").fetchall())
            rows = self._db.execute("SELECT DISTINCT zoom_level FROM tiles").fetchall()
        except sqlite3.Error as exc:
            raise ImageryError(f"not a readable MBTiles file: {exc}", path=self.path) from None
        self.attribution: str | None = meta.get("attribution") or None
        self._zooms = tuple(sorted(int(r[0]) for r in rows))
        if not self._zooms:
            raise ImageryError("MBTiles file holds no tiles", path=self.path)

    def zooms(self) -> tuple[int, ...]:
        """Zoom levels present."""
        return self._zooms

    def get(self, tile: Tile) -> bytes | None:
        """The tile's bytes, or None."""
        row = self._db.execute(
            "SELECT tile_data FROM tiles WHERE zoom_level=? AND tile_column=? AND tile_row=?",
            (tile.z, tile.x, tms_y(tile)),
        ).fetchone()
        return None if row is None else bytes(row[0])

    def has(self, tile: Tile) -> bool:
        """Whether the tile is present."""
        row = self._db.execute(
            "SELECT 1 FROM tiles WHERE zoom_level=? AND tile_column=? AND tile_row=?",
            (tile.z, tile.x, tms_y(tile)),
        ).fetchone()
        return row is not None

    def sample(self, z: int) -> bytes | None:
        """Any one tile of zoom ``z``."""
        row = self._db.execute(
            "SELECT tile_data FROM tiles WHERE zoom_level=? LIMIT 1", (z,)
        ).fetchone()
        return None if row is None else bytes(row[0])

    def close(self) -> None:
        """Close the file."""
        self._db.close()


class FolderTiles:
    """Tiles in ``<folder>/<z>/<x>/<y>.<ext>`` (png, jpg, jpeg or webp)."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        self.label = str(self.folder)
        self.attribution: str | None = None
        self.tms = (self.folder / "tilemapresource.xml").is_file()  # gdal2tiles' default layout
        self._zooms = tuple(
            sorted(int(p.name) for p in self.folder.iterdir() if p.is_dir() and p.name.isdigit())
        )
        self._ext = self._find_ext()

    def _first(self, zooms: tuple[int, ...]) -> Path | None:
        for z in zooms:
            for xdir in (self.folder / str(z)).iterdir():
                for f in xdir.iterdir() if xdir.is_dir() else ():
                    if f.suffix.lower() in _EXTS:
                        return f
        return None

    def _find_ext(self) -> str:
        first = self._first(self._zooms)
        if first is not None:
            return first.suffix
        raise ImageryError(
            "not a tile folder: expected <z>/<x>/<y>.png|jpg|jpeg|webp inside", path=self.folder
        )

    def zooms(self) -> tuple[int, ...]:
        """Zoom levels present."""
        return self._zooms

    def _path(self, tile: Tile) -> Path:
        y = tms_y(tile) if self.tms else tile.y
        return self.folder / str(tile.z) / str(tile.x) / f"{y}{self._ext}"

    def get(self, tile: Tile) -> bytes | None:
        """The tile's bytes, or None."""
        p = self._path(tile)
        try:
            return p.read_bytes()
        except FileNotFoundError:
            return None
        except OSError as exc:
            raise ImageryError(f"cannot read tile: {exc.strerror}", path=p) from None

    def has(self, tile: Tile) -> bool:
        """Whether the tile is present."""
        return self._path(tile).is_file()

    def sample(self, z: int) -> bytes | None:
        """Any one tile of zoom ``z``."""
        first = self._first((z,))
        return None if first is None else first.read_bytes()

    def close(self) -> None:
        """Nothing to release."""


def open_local_tiles(path: Path) -> LocalTiles:
    """An MBTiles file or a tile folder at ``path``."""
    if path.is_dir():
        return FolderTiles(path)
    return MBTilesReader(path)
