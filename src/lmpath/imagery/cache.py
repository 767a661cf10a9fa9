"""Tile stores: a persistent SQLite cache (one file, WAL mode, safe for concurrent runs) and an
in-memory one for runs without a cache folder.

Rows are keyed by the provider id and z/x/y, never by URL text, so tokens never reach the disk.
Only tiles that decoded are stored, and each is committed as it arrives: an interrupted run keeps
what it fetched and the next run asks only for the rest.
"""

from __future__ import annotations

import sqlite3
import time
from collections.abc import Callable
from pathlib import Path
from typing import Protocol

from lmpath.errors import ImageryError
from lmpath.imagery.mercator import Tile

CACHE_FILE = "tiles.sqlite"


class TileStore(Protocol):
    """Where fetched tiles are kept, keyed by provider id and tile."""

    def get(self, provider: str, tile: Tile) -> bytes | None:
        """The stored bytes, or None."""
        ...

    def has(self, provider: str, tile: Tile) -> bool:
        """Whether the tile is stored."""
        ...

    def put(self, provider: str, tile: Tile, data: bytes) -> None:
        """Store (or replace) a tile."""
        ...

    def close(self) -> None:
        """Release resources."""
        ...


class MemoryTileStore:
    """A dict of tiles, for runs without a cache folder.

    >>> s = MemoryTileStore()
    >>> s.put("p", Tile(1, 0, 0), b"x")
    >>> s.get("p", Tile(1, 0, 0)), s.has("p", Tile(1, 1, 0))
    (b'x', False)
    """

    def __init__(self) -> None:
        self._tiles: dict[tuple[str, Tile], bytes] = {}

    def get(self, provider: str, tile: Tile) -> bytes | None:
        """The stored bytes, or None."""
        return self._tiles.get((provider, tile))

    def has(self, provider: str, tile: Tile) -> bool:
        """Whether the tile is stored."""
        return (provider, tile) in self._tiles

    def put(self, provider: str, tile: Tile, data: bytes) -> None:
        """Store a tile."""
        self._tiles[(provider, tile)] = data

    def close(self) -> None:
        """Drop the tiles."""
        self._tiles.clear()


class SqliteTileCache:
    """Tiles in ``<folder>/tiles.sqlite``; use from one thread (the fetch loop's), any number of
    processes.

    Parameters
    ----------
    folder
        The cache folder; created if absent.
    timeout_s
        How long to wait for another process's write lock.
    """

    def __init__(self, folder: str | Path, *, timeout_s: float = 30.0) -> None:
        self.folder = Path(folder).expanduser()
        self.path = self.folder / CACHE_FILE
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            self._db = sqlite3.connect(self.path, timeout=timeout_s, isolation_level=None)
            try:
                _retry_busy(self._open_schema, timeout_s)
            except sqlite3.Error:
                self._db.close()  # a failed opening keeps no file handle or lock behind
                raise
        except (OSError, sqlite3.Error) as exc:
            raise ImageryError(f"cannot open the tile cache: {exc}", path=self.path) from None

    def _open_schema(self) -> None:
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=NORMAL")
        self._db.execute(
            "CREATE TABLE IF NOT EXISTS tiles (provider TEXT NOT NULL, z INTEGER NOT NULL, "
            "x INTEGER NOT NULL, y INTEGER NOT NULL, data BLOB NOT NULL, fetched REAL NOT NULL, "
            "PRIMARY KEY (provider, z, x, y)) WITHOUT ROWID"
        )

    def get(self, provider: str, tile: Tile) -> bytes | None:
        """The stored bytes, or None."""
        row = self._query(
            "SELECT data FROM tiles WHERE provider=? AND z=? AND x=? AND y=?", provider, tile
        )
        return None if row is None else bytes(row[0])

    def has(self, provider: str, tile: Tile) -> bool:
        """Whether the tile is stored."""
        sql = "SELECT 1 FROM tiles WHERE provider=? AND z=? AND x=? AND y=?"
        return self._query(sql, provider, tile) is not None

    def put(self, provider: str, tile: Tile, data: bytes) -> None:
        """Store (or replace) a tile, committed at once."""
        try:
            self._db.execute(
                "INSERT OR REPLACE INTO tiles VALUES (?, ?, ?, ?, ?, ?)",
                (provider, tile.z, tile.x, tile.y, sqlite3.Binary(data), time.time()),
            )
        except sqlite3.Error as exc:
            raise ImageryError(f"cannot write the tile cache: {exc}", path=self.path) from None

    def count(self, provider: str | None = None) -> int:
        """How many tiles are stored (for one provider, or all)."""
        if provider is None:
            row = self._db.execute("SELECT COUNT(*) FROM tiles").fetchone()
        else:
            row = self._db.execute(
                "SELECT COUNT(*) FROM tiles WHERE provider=?", (provider,)
            ).fetchone()
        return int(row[0])

    def close(self) -> None:
        """Close the database."""
        self._db.close()

    def _query(self, sql: str, provider: str, tile: Tile) -> tuple[bytes] | None:
        try:
            row: tuple[bytes] | None = self._db.execute(
                sql, (provider, tile.z, tile.x, tile.y)
            ).fetchone()
        except sqlite3.Error as exc:
            raise ImageryError(f"cannot read the tile cache: {exc}", path=self.path) from None
        return row


def _retry_busy(step: Callable[[], None], timeout_s: float) -> None:
    """Run ``step`` again while SQLite says the file is locked, up to ``timeout_s`` seconds.

    SQLite's busy timeout does not cover every lock: switching a new file to WAL while another
    process holds its write lock (the first run creating the cache) fails at once with
    "database is locked" rather than waiting, to rule out a deadlock.
    """
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            step()
            return
        except sqlite3.OperationalError as exc:
            text = str(exc).lower()
            if ("locked" not in text and "busy" not in text) or time.monotonic() >= deadline:
                raise
            time.sleep(0.02)
