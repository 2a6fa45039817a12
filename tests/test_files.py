"""ens3.files: every file is replaced whole or not at all, and what killed writers left is cleaned up."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from ens3.files import remove_stale_temporaries, replacing, temporary_beside, write_text


def test_a_write_replaces_the_file_and_leaves_nothing_else(tmp_path):
    path = tmp_path / "out.txt"
    write_text(path, "old\n")
    write_text(path, "new\n")
    assert path.read_text() == "new\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "out.txt"
    write_text(path, "old\n")
    with pytest.raises(RuntimeError, match="disk on fire"), replacing(path) as tmp:
        tmp.write_text("half")
        raise RuntimeError("disk on fire")
    assert path.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_a_system_error_names_the_target_not_the_temporary(tmp_path):
    """A full disk while writing: the error says which file could not be written (the CLI shows that line)."""
    path = tmp_path / "out.txt"
    write_text(path, "old\n")
    with pytest.raises(OSError) as failed, replacing(path) as tmp:
        tmp.write_text("half")
        raise OSError(28, "No space left on device")
    assert (failed.value.errno, failed.value.strerror, failed.value.filename) == (
        28,
        "No space left on device",
        str(path),
    )
    with pytest.raises(FileNotFoundError) as missing, replacing(tmp_path / "nowhere" / "x.txt") as tmp:
        tmp.write_text("x")  # the folder does not exist
    assert missing.value.filename == str(tmp_path / "nowhere" / "x.txt")
    assert path.read_text() == "old\n" and [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_a_figure_is_replaced_whole(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ens3.files import save_figure

    for name in ("f.png", "f.svg", "f"):  # the format from the suffix, as savefig; without one, PNG
        fig = plt.figure()
        save_figure(fig, tmp_path / name, dpi=20)
        assert not plt.fignum_exists(fig.number)  # closed
    assert (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG" and b"<svg" in (tmp_path / "f.svg").read_bytes()
    assert (tmp_path / "f").read_bytes()[:4] == b"\x89PNG"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f", "f.png", "f.svg"]
    fig = plt.figure()
    with pytest.raises(FileNotFoundError):
        save_figure(fig, tmp_path / "nowhere" / "f.png")
    assert not plt.fignum_exists(fig.number)  # closed when the save fails too


def test_temporary_names_say_whose_they_are(tmp_path):
    tmp = temporary_beside(tmp_path / "clip.mp4", keep_suffix=True)
    assert tmp.parent == tmp_path and tmp.name.startswith(f".clip.mp4.{os.getpid()}.") and tmp.suffix == ".mp4"
    assert temporary_beside(tmp_path / "clip.mp4") != temporary_beside(tmp_path / "clip.mp4")


def _dead_pid() -> int:
    """The PID of a process that has ended."""
    return int(subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True).stdout)


def test_only_the_temporaries_of_dead_processes_are_removed(tmp_path):
    pid = _dead_pid()
    stale = [tmp_path / f".checkpoint.h5.{pid}.0123abcd.tmp", tmp_path / f".video.gif.{pid}.89abcdef.tmp.gif"]
    mine = tmp_path / f".best.json.{os.getpid()}.0123abcd.tmp"  # a write going on now
    others = [tmp_path / "checkpoint.h5", tmp_path / ".notes.tmp", tmp_path / f".x.{pid}.tmp"]  # not ours
    for path in [*stale, mine, *others]:
        path.write_text("x")
    assert sorted(remove_stale_temporaries(tmp_path)) == sorted(stale)
    assert sorted(tmp_path.iterdir()) == sorted([mine, *others])


def test_a_temporary_that_cannot_be_removed_is_left_without_an_error(tmp_path, monkeypatch):
    stale = tmp_path / f".params.toml.{_dead_pid()}.0123abcd.tmp"
    stale.write_text("x")

    def refuse(self, missing_ok=False):
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(type(stale), "unlink", refuse)
    assert remove_stale_temporaries(tmp_path) == [] and stale.exists()
