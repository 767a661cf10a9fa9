"""Atomic output: a file is written beside its target and renamed over it; a set of outputs is
staged in a folder beside ``--out`` and swapped in (:func:`output_set`). Output locations are
checked before any work (:func:`check_output_dir`, :func:`check_output_file`).
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import tempfile
import threading
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

from lmpath.errors import OutputError


@contextlib.contextmanager
def atomic_path(target: str | Path) -> Iterator[Path]:
    """Yield a temporary path in the target's folder; rename it onto ``target`` on success.

    On an exception the temporary file is removed and ``target`` is left as it was.
    """
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; outputs get the usual permissions
    try:
        yield tmp
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(target: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``target`` atomically."""
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(target)


def write_bytes(target: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``target`` atomically."""
    with atomic_path(target) as tmp:
        tmp.write_bytes(data)
    return Path(target)


def write_json(target: str | Path, obj: Any, *, indent: int = 2) -> Path:
    """Write ``obj`` as JSON to ``target`` atomically (NaN is refused: it is not JSON)."""
    return write_text(target, json.dumps(obj, indent=indent, allow_nan=False) + "\n")


# --- output locations, checked before any work -------------------------------------------------


def _nearest_existing(path: Path, option: str, target: Path) -> Path:
    """The first existing folder at or above ``path``; a file on the way is an error."""
    for p in (path, *path.parents):
        if p.exists():
            if not p.is_dir():
                raise OutputError(f"{option}: {p} is a file, not a folder", path=target)
            return p
    return Path(path.anchor)  # pragma: no cover - the root always exists


def _probe(folder: Path, option: str, target: Path) -> None:
    """Create and remove a folder in ``folder``: the only honest test of write access (root
    passes ``os.access`` on read-only mounts and pseudo file systems)."""
    try:
        probe = tempfile.mkdtemp(prefix=".lmpath-probe-", dir=folder)
        os.rmdir(probe)
    except OSError as exc:
        raise OutputError(
            f"{option}: cannot write in {folder}: {exc.strerror or exc}", path=target
        ) from None


#: Inputs a command names (a path, or None / an unused option); strings that are not existing
#: files (a provider name, a URL) are skipped.
Inputs = Iterable[str | Path | None]


def _existing(inputs: Inputs) -> list[Path]:
    return [Path(p) for p in inputs if p is not None and Path(p).is_file()]


def _same(a: Path, b: Path) -> bool:
    if a.absolute().resolve() == b.absolute().resolve():
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:  # the output does not exist yet
        return False


def check_output_dir(target: str | Path, *, option: str = "--out", inputs: Inputs = ()) -> Path:
    """Raise :class:`~lmpath.errors.OutputError` unless ``target`` is, or can be made, a
    writable folder (nothing is left behind) whose output set holds none of ``inputs``.

    A run replaces the set in ``target`` whole (:func:`output_set`): an input inside it (the
    ``heatmap.tif`` or ``mission.plan`` of an earlier run given back as ``--prior`` or
    ``--flown`` with the same ``--out``) would be replaced or removed.

    >>> import tempfile
    >>> check_output_dir(Path(tempfile.gettempdir()) / "lmpath-doc" / "out").name
    'out'
    """
    target = Path(target)
    if target.exists() and not target.is_dir():
        raise OutputError(f"{option} must be a folder, but it is a file", path=target)
    # the set is staged beside the target, so its parent folder must take new entries
    _probe(_nearest_existing(target.absolute().parent, option, target), option, target)
    if target.is_dir():
        _probe(target, option, target)
        root, owned = target.absolute().resolve(), _old_set(target)
        for inp in _existing(inputs):
            rel = inp.absolute().resolve()
            if rel.is_relative_to(root) and rel.relative_to(root).parts[0] in owned:
                raise OutputError(
                    f"{option}: the input {inp} is part of the output set this run replaces; "
                    f"choose another {option} (or copy the input out of it first)",
                    path=target,
                )
    return target


def check_output_file(target: str | Path, *, option: str = "--out", inputs: Inputs = ()) -> Path:
    """Raise :class:`~lmpath.errors.OutputError` unless ``target`` can be written as a file
    that is none of ``inputs``."""
    target = Path(target)
    if target.is_dir():
        raise OutputError(f"{option} must be a file, but it is a folder", path=target)
    _probe(_nearest_existing(target.absolute().parent, option, target), option, target)
    for inp in _existing(inputs):
        if _same(target, inp):
            raise OutputError(
                f"{option} is the input {inp}: refusing to overwrite it; choose another {option}",
                path=target,
            )
    return target


# --- a set of outputs that appears all at once -------------------------------------------------

#: The file naming the entries of an output set, so that a rerun removes the old set's files.
MANIFEST = ".lmpath-outputs"
#: Output names of sets written before the manifest existed (dropped on a rerun as well).
LEGACY_OUTPUTS = frozenset(
    {
        "mission.plan",
        "heatmap.tif",
        "waypoints.geojson",
        "route.geojson",
        "overview.png",
        "summary.json",
        "report.html",
        "simulation.json",
    }
)


@contextlib.contextmanager
def output_set(target: str | Path) -> Iterator[Path]:
    """Yield an empty staging folder beside ``target``; on success it becomes ``target``.

    The old set in ``target`` (the entries its manifest names) is replaced as a whole, so a
    reader never sees one run's files beside another's; other entries (the user's own files) are
    kept. Concurrent swaps into one parent folder are serialised by a lock.
    On an exception the staging folder is removed and ``target`` is left as it was.
    """
    target = Path(target)
    parent = target.absolute().parent
    parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".partial", dir=parent))
    os.chmod(staging, 0o777 & ~_umask())
    try:
        yield staging
        names = sorted(p.name for p in staging.iterdir())
        (staging / MANIFEST).write_text("".join(f"{n}\n" for n in names), encoding="utf-8")
        with _locked(parent), _signals_deferred():
            _swap_in(staging, target.absolute(), set(names))
    finally:
        if staging.exists():
            shutil.rmtree(staging, ignore_errors=True)


@contextlib.contextmanager
def _signals_deferred() -> Iterator[None]:
    """Hold Ctrl-C and SIGTERM until the block ends, then deliver them.

    The swap moves the old set aside and the new one in with two renames; an interrupt between
    them would leave neither at ``target`` (and the staging folder removed). Python runs signal
    handlers in the main thread only, so elsewhere there is nothing to hold.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []
    held = (signal.SIGINT, signal.SIGTERM)
    previous = {s: signal.signal(s, lambda signum, frame: pending.append(signum)) for s in held}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        for signum in pending:
            signal.raise_signal(signum)


def _old_set(folder: Path) -> set[str]:
    try:
        text = (folder / MANIFEST).read_text(encoding="utf-8")
    except OSError:
        text = ""
    return {line for line in text.splitlines() if line} | set(LEGACY_OUTPUTS) | {MANIFEST}


def _swap_in(staging: Path, target: Path, names: set[str]) -> None:
    if not target.exists():
        os.rename(staging, target)
        return
    old = _old_set(target)
    if Path.cwd().resolve().is_relative_to(target.resolve()):
        # renaming the working folder away would strand the shell in a deleted folder:
        # replace entry by entry instead (still under the lock, old set removed first)
        for name in old - names:
            _remove(target / name)
        for name in sorted(names, key=lambda n: n == "summary.json"):  # the record last
            os.replace(staging / name, target / name)
        os.replace(staging / MANIFEST, target / MANIFEST)
        return
    aside = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old", dir=target.parent))
    os.rmdir(aside)
    os.rename(target, aside)
    try:
        os.rename(staging, target)
    except BaseException:
        os.rename(aside, target)
        raise
    for entry in aside.iterdir():  # carry the entries that are not part of the old set
        if entry.name not in old and entry.name not in names:
            os.rename(entry, target / entry.name)
    shutil.rmtree(aside, ignore_errors=True)


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink(missing_ok=True)


@contextlib.contextmanager
def _locked(folder: Path) -> Iterator[None]:
    """An exclusive ``flock`` on ``folder`` (POSIX; elsewhere no lock)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        yield
        return
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)
