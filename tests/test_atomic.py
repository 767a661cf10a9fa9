from __future__ import annotations

import os
import signal
import stat
import threading
from pathlib import Path

import pytest

from lmpath import atomic
from lmpath.atomic import (
    MANIFEST,
    atomic_path,
    check_output_dir,
    check_output_file,
    output_set,
    write_json,
    write_text,
)
from lmpath.errors import OutputError


def test_write_is_atomic_and_keeps_old_on_error(tmp_path: Path) -> None:
    f = write_text(tmp_path / "a.txt", "old")
    with pytest.raises(RuntimeError), atomic_path(f) as tmp:
        tmp.write_text("half")
        raise RuntimeError("boom")
    assert f.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_outputs_get_umask_permissions(tmp_path: Path) -> None:
    old = os.umask(0o022)
    try:
        f = write_json(tmp_path / "x.json", {"a": 1})
    finally:
        os.umask(old)
    assert stat.S_IMODE(f.stat().st_mode) == 0o644


def test_nan_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError):
        write_json(tmp_path / "n.json", {"a": float("nan")})
    assert not (tmp_path / "n.json").exists()


# --- output locations and output sets (issue 17 items 1 and 3) ---------------------------------

needs_proc = pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux /proc")


@needs_proc
def test_an_unwritable_output_folder_is_refused(tmp_path: Path) -> None:
    with pytest.raises(OutputError, match="cannot write in /proc"):
        check_output_dir("/proc/x")
    with pytest.raises(OutputError, match="cannot write in /proc"):
        check_output_file("/proc/x/y.tif")


def test_an_output_under_a_file_is_refused(tmp_path: Path) -> None:
    f = write_text(tmp_path / "afile", "")
    with pytest.raises(OutputError, match="is a file, not a folder"):
        check_output_dir(f / "sub")
    with pytest.raises(OutputError, match="must be a folder"):
        check_output_dir(f)
    with pytest.raises(OutputError, match="must be a file"):
        check_output_file(tmp_path)
    # a writable location passes and nothing is left behind
    assert check_output_dir(tmp_path / "a" / "b") == tmp_path / "a" / "b"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def _write_set(folder: Path, run: str, names: tuple[str, ...]) -> None:
    for name in names:
        (folder / name).write_text(run)


def test_a_rerun_replaces_the_whole_set_and_keeps_other_files(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with output_set(out) as d:
        _write_set(d, "one", ("mission.plan", "summary.json", "report.html"))
    (out / "notes.txt").write_text("mine")
    with output_set(out) as d:
        _write_set(d, "two", ("mission.plan", "summary.json"))
    # the old report.html belonged to the old set: it goes with it; the user's file stays
    assert sorted(p.name for p in out.iterdir()) == [
        MANIFEST,
        "mission.plan",
        "notes.txt",
        "summary.json",
    ]
    assert {(out / n).read_text() for n in ("mission.plan", "summary.json")} == {"two"}
    assert [p.name for p in tmp_path.iterdir()] == ["out"]  # no staging or old folder left


def test_an_interrupted_set_leaves_the_old_one(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with output_set(out) as d:
        _write_set(d, "one", ("mission.plan", "summary.json"))
    with pytest.raises(KeyboardInterrupt), output_set(out) as d:
        (d / "mission.plan").write_text("two")
        raise KeyboardInterrupt
    assert {(out / n).read_text() for n in ("mission.plan", "summary.json")} == {"one"}
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_during_the_swap_waits_until_the_new_set_is_in(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, signum: int
) -> None:
    """The signal lands right after the old set is moved aside: before, neither set was left at
    ``out``; now the swap finishes and the signal is delivered after it."""
    out = tmp_path / "out"
    with output_set(out) as d:
        _write_set(d, "one", ("mission.plan", "summary.json"))
    (out / "notes.txt").write_text("mine")
    real_rename = os.rename

    def rename_then_signal(src: os.PathLike[str] | str, dst: os.PathLike[str] | str) -> None:
        real_rename(src, dst)
        if Path(src) == out.absolute():  # the old set just went aside
            os.kill(os.getpid(), signum)

    class Stop(BaseException):
        pass

    def stop(signum: int, frame: object) -> None:
        raise Stop

    previous = signal.signal(signal.SIGTERM, stop)
    monkeypatch.setattr(atomic.os, "rename", rename_then_signal)
    try:
        with pytest.raises((KeyboardInterrupt, Stop)), output_set(out) as d:
            _write_set(d, "two", ("mission.plan", "summary.json"))
    finally:
        signal.signal(signal.SIGTERM, previous)
    monkeypatch.undo()
    assert {(out / n).read_text() for n in ("mission.plan", "summary.json")} == {"two"}
    assert (out / "notes.txt").read_text() == "mine"
    assert [p.name for p in tmp_path.iterdir()] == ["out"]  # no staging or old folder left
    assert signal.getsignal(signal.SIGTERM) is previous


def test_concurrent_sets_never_mix(tmp_path: Path) -> None:
    out = tmp_path / "out"
    names = (*(f"f{i}.json" for i in range(6)), "summary.json")
    barrier = threading.Barrier(4)

    def run(tag: str) -> None:
        with output_set(out) as d:
            barrier.wait()
            _write_set(d, tag, names)

    for _ in range(5):
        threads = [threading.Thread(target=run, args=(f"run{k}",)) for k in range(4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert len({(out / n).read_text() for n in names}) == 1
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


def test_a_set_into_the_working_folder_is_replaced_in_place(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    with output_set(Path(".")) as d:
        _write_set(d, "one", ("summary.json", "report.html"))
    with output_set(Path(".")) as d:
        _write_set(d, "two", ("summary.json",))
    assert Path.cwd() == tmp_path and sorted(p.name for p in tmp_path.iterdir()) == [
        MANIFEST,
        "summary.json",
    ]
    assert (tmp_path / "summary.json").read_text() == "two"


def test_an_input_inside_the_output_set_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "run"
    with output_set(out) as d:
        (d / "heatmap.tif").write_bytes(b"prior")
        (d / "missions").mkdir()
        (d / "missions" / "uav1.plan").write_text("{}")
    (out / "ortho.tif").write_bytes(b"mine")  # the user's own file: not part of the set
    for inp in (out / "heatmap.tif", out / "missions" / "uav1.plan"):
        with pytest.raises(OutputError, match="is part of the output set this run replaces"):
            check_output_dir(out, inputs=[None, "esri", inp])
    assert check_output_dir(out, inputs=[out / "ortho.tif", tmp_path / "elsewhere.tif"]) == out
    assert check_output_dir(tmp_path / "new", inputs=[out / "heatmap.tif"]) == tmp_path / "new"


def test_an_output_file_that_is_an_input_is_refused(tmp_path: Path) -> None:
    image = tmp_path / "ortho.tif"
    image.write_bytes(b"mine")
    os.link(image, tmp_path / "same.tif")  # another name, one file
    for target in (image, tmp_path / "." / "ortho.tif", tmp_path / "same.tif"):
        with pytest.raises(OutputError, match=r"is the input .*refusing to overwrite it"):
            check_output_file(target, inputs=[None, image])
    assert check_output_file(tmp_path / "h.tif", inputs=[image]) == tmp_path / "h.tif"
    assert image.read_bytes() == b"mine"
