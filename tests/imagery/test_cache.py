from __future__ import annotations

import multiprocessing as mp
import sqlite3
import threading
import time
from pathlib import Path

import pytest

from lmpath.errors import ImageryError
from lmpath.imagery.cache import CACHE_FILE, MemoryTileStore, SqliteTileCache
from lmpath.imagery.mercator import Tile


def test_put_get_persist(tmp_path: Path) -> None:
    c = SqliteTileCache(tmp_path / "cache")
    t = Tile(12, 2000, 1500)
    assert c.get("esri", t) is None and not c.has("esri", t)
    c.put("esri", t, b"abc")
    c.put("esri", t, b"abcd")  # replaced, not duplicated
    c.put("other", t, b"x")
    c.close()
    again = SqliteTileCache(tmp_path / "cache")
    assert again.get("esri", t) == b"abcd" and again.has("other", t)
    assert again.count("esri") == 1 and again.count() == 2
    mode = sqlite3.connect(tmp_path / "cache" / CACHE_FILE).execute("PRAGMA journal_mode")
    assert mode.fetchone()[0] == "wal"
    again.close()


def _writer(folder: str, provider: str, n: int) -> None:
    c = SqliteTileCache(folder)
    for i in range(n):
        c.put(provider, Tile(10, i, i), bytes([i % 256]) * 100)
    c.close()


def test_two_processes_write_at_once(tmp_path: Path) -> None:
    ctx = mp.get_context("spawn")
    procs = [ctx.Process(target=_writer, args=(str(tmp_path), f"p{k}", 150)) for k in range(2)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
    assert [p.exitcode for p in procs] == [0, 0]
    c = SqliteTileCache(tmp_path)
    assert c.count("p0") == 150 and c.count("p1") == 150
    assert c.get("p1", Tile(10, 7, 7)) == bytes([7]) * 100
    c.close()


def test_unusable_folder(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(ImageryError, match="cannot open the tile cache"):
        SqliteTileCache(blocker)


def test_memory_store() -> None:
    m = MemoryTileStore()
    m.put("a", Tile(1, 1, 1), b"q")
    assert m.get("a", Tile(1, 1, 1)) == b"q" and m.get("b", Tile(1, 1, 1)) is None
    m.close()
    assert not m.has("a", Tile(1, 1, 1))


def test_opening_waits_for_another_process_write_lock(tmp_path: Path) -> None:
    """A new cache file another process is writing (rollback mode, its write lock held) must not
    fail at once: SQLite refuses the WAL switch without waiting there, so the opening retries."""
    path = tmp_path / CACHE_FILE
    other = sqlite3.connect(path, isolation_level=None, check_same_thread=False)
    other.execute("CREATE TABLE scratch (a)")
    other.execute("BEGIN IMMEDIATE")  # the write lock, as a process mid-write holds it
    other.execute("INSERT INTO scratch VALUES (1)")
    release = threading.Timer(0.3, lambda: other.execute("COMMIT"))
    release.start()
    try:
        t0 = time.monotonic()
        c = SqliteTileCache(tmp_path, timeout_s=10.0)
        waited = time.monotonic() - t0
        release.join()
        c.put("p", Tile(1, 0, 0), b"x")
        assert c.get("p", Tile(1, 0, 0)) == b"x"
        assert c._db.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        assert waited >= 0.25  # it waited for the lock rather than racing past it
        c.close()
    finally:
        release.cancel()
        other.close()


def test_opening_gives_up_after_its_timeout_and_closes_its_connection(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """An opening that gives up says why and closes its connection (no handle left to the GC)."""
    opened: list[_Recorder] = []

    class _Recorder:
        def __init__(self, db: sqlite3.Connection) -> None:
            self.db, self.closed = db, False

        def execute(self, *args: object) -> sqlite3.Cursor:
            return self.db.execute(*args)  # type: ignore[arg-type]

        def close(self) -> None:
            self.closed = True
            self.db.close()

    real_connect = sqlite3.connect

    def connect(*args: object, **kwargs: object) -> _Recorder:
        opened.append(_Recorder(real_connect(*args, **kwargs)))  # type: ignore[arg-type]
        return opened[-1]

    other = sqlite3.connect(tmp_path / CACHE_FILE, isolation_level=None)
    other.execute("CREATE TABLE scratch (a)")
    other.execute("BEGIN IMMEDIATE")
    monkeypatch.setattr("lmpath.imagery.cache.sqlite3.connect", connect)
    try:
        with pytest.raises(ImageryError, match="cannot open the tile cache: database is locked"):
            SqliteTileCache(tmp_path, timeout_s=0.3)
    finally:
        other.execute("ROLLBACK")
        other.close()
    assert len(opened) == 1 and opened[0].closed
