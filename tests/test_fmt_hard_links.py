"""``fmt`` of a hard-linked spec when the disk fills up (issue 21, item 5): the file is kept whole, never cut off.

A file with several hard links is rewritten in its own inode; a write that
fails half-way must leave the old text, not the first part of the new one.
"""

from __future__ import annotations

import errno
import os
import resource
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main

#: fmt lower-cases the keyword and puts two spaces before each comment: the text grows by three bytes
COMPACT = "sensor s #a\naction beep #b\nIF s then beep #c\n"
FORMATTED = "sensor s  #a\naction beep  #b\nif s then beep  #c\n"


@pytest.fixture
def linked(tmp_path):
    one, two = tmp_path / "one.spec", tmp_path / "two.spec"
    one.write_text(COMPACT, encoding="utf-8")
    os.link(one, two)
    return one, two


def _left_alone(one: Path, two: Path) -> None:
    assert one.read_text(encoding="utf-8") == COMPACT
    assert os.path.samefile(one, two)
    assert sorted(p.name for p in one.parent.iterdir()) == ["one.spec", "two.spec"]  # no backup or temporary file left


def _limited_to(size: int):
    """For a child process: files may grow to ``size`` bytes, a write past it fails with EFBIG (as a full disk does)."""

    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (size, size))

    return limit


def test_the_formatted_text_is_longer_than_the_file():
    from semplan.spec.format import format_text

    assert format_text(COMPACT) == FORMATTED and len(FORMATTED) > len(COMPACT)


def test_a_write_cut_off_by_the_kernel_leaves_the_old_text(linked):
    one, two = linked
    result = subprocess.run([sys.executable, "-m", "semplan", "fmt", str(one)], capture_output=True, text=True,
                            preexec_fn=_limited_to(len(COMPACT)), timeout=120)
    assert result.returncode == 2, result
    assert "Traceback" not in result.stderr and f"cannot write {one}" in result.stderr
    assert "unchanged" in result.stderr
    _left_alone(one, two)


def test_with_room_for_the_new_text_fmt_still_writes_in_place(linked):
    one, two = linked
    result = subprocess.run([sys.executable, "-m", "semplan", "fmt", str(one)], capture_output=True, text=True,
                            preexec_fn=_limited_to(len(FORMATTED)), timeout=120)
    assert result.returncode == 0, result
    assert os.path.samefile(one, two) and two.read_text(encoding="utf-8") == FORMATTED
    assert sorted(p.name for p in one.parent.iterdir()) == ["one.spec", "two.spec"]


class _FullDisk:
    """``os.write`` on a disk with ``free`` bytes left: a write may fill the blocks a file already has, then
    ``free`` more; past that it writes what fits and the next write fails with ENOSPC, as the kernel does."""

    def __init__(self, folder: Path, free: int):
        self.folder, self.free, self.real = folder, free, os.write
        self.sizes: dict[int, int] = {}

    def __call__(self, fd: int, data) -> int:
        try:
            path = Path(os.readlink(f"/proc/self/fd/{fd}"))
        except OSError:
            return self.real(fd, data)
        if path.parent != self.folder:
            return self.real(fd, data)
        info = os.fstat(fd)
        allocated = self.sizes.setdefault(info.st_ino, info.st_size)
        offset = os.lseek(fd, 0, os.SEEK_CUR)
        room = allocated + self.free - offset
        if room <= 0:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        written = self.real(fd, bytes(data)[:room])
        grown = max(0, offset + written - allocated)
        self.free -= grown
        self.sizes[info.st_ino] = allocated + grown
        return written


@pytest.mark.parametrize("free", [0, len(COMPACT), len(COMPACT) + 2])
def test_on_a_full_disk_the_hard_linked_file_keeps_its_text(linked, monkeypatch, free):
    """0 bytes: not even the backup fits; then room for the backup but not for the longer text."""
    one, two = linked
    monkeypatch.setattr(os, "write", _FullDisk(one.parent, free))
    result = CliRunner().invoke(main, ["fmt", str(one)])
    monkeypatch.undo()
    assert result.exit_code == 2, result.output
    assert "No space left on device" in result.output and "Traceback" not in result.output
    _left_alone(one, two)


def test_with_enough_room_the_simulated_disk_takes_the_new_text(linked, monkeypatch):
    one, two = linked
    monkeypatch.setattr(os, "write", _FullDisk(one.parent, len(COMPACT) + len(FORMATTED)))
    result = CliRunner().invoke(main, ["fmt", str(one)])
    monkeypatch.undo()
    assert result.exit_code == 0, result.output
    assert two.read_text(encoding="utf-8") == FORMATTED and os.path.samefile(one, two)


def test_when_even_restoring_fails_the_backup_is_kept_and_named(linked, monkeypatch):
    """An I/O error on every write into the file after its first bytes: the old text survives in the backup."""
    one, two = linked
    real_write, inode = os.write, one.stat().st_ino

    def failing(fd, data):
        if os.fstat(fd).st_ino == inode and os.lseek(fd, 0, os.SEEK_CUR) > 0:
            raise OSError(errno.EIO, os.strerror(errno.EIO))
        return real_write(fd, bytes(data)[:5] if os.fstat(fd).st_ino == inode else data)

    monkeypatch.setattr(os, "write", failing)
    result = CliRunner().invoke(main, ["fmt", str(one)])
    monkeypatch.undo()
    assert result.exit_code == 2 and "Traceback" not in result.output
    backups = list(one.parent.glob(".one.spec.*.bak"))
    assert len(backups) == 1 and backups[0].read_text(encoding="utf-8") == COMPACT
    assert str(backups[0]) in result.output.replace("\n", "")
