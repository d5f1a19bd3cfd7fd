"""Every file a command writes goes through here (docs/architecture.md, "Output files").

The rules, in one place so that every command keeps them:

- all the outputs of a command are checked before any is written (a bad
  ``--dot`` must not leave a fresh ``-o`` behind), and two options naming one
  file are an error;
- an input file (the spec, an include, the map, a scenario, a controller) is
  never written over, not through a symlink and not through a hard link;
- ``-`` is standard output; a device, a FIFO or a path under ``/dev`` or
  ``/proc`` is written through, never replaced by a regular file (``-o
  /dev/null`` stays a device, even for root); a directory is refused;
- a regular file is replaced atomically (a temporary file beside it, renamed
  over it), keeping the mode, owner and hard links of a file that is rewritten
  in place (``fmt``); the temporary files are removed whatever ends the
  process: an error, Ctrl-C, SIGTERM or SIGHUP;
- an OS error (read-only folder, a file where a folder should be, a name over
  255 bytes, a full disk) is a one-line SemplanError, exit code 2.
"""

from __future__ import annotations

import contextlib
import errno
import os
import signal
import stat
import sys
import tempfile
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import BinaryIO

from semplan.errors import SemplanError

STDOUT = "-"

#: the signals that end a process politely; a temporary file must not outlive any of them
_FATAL_SIGNALS = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP", "SIGQUIT") if hasattr(signal, name))

#: paths written through as they are: devices and the kernel's views of open files
_PASS_THROUGH_ROOTS = ("/dev/", "/proc/")


def _reason(exc: OSError) -> str:
    return exc.strerror or exc.__class__.__name__


def _long_part(path: str) -> str | None:
    """A component of ``path`` longer than the file system allows (255 bytes), if any."""
    return next((part for part in Path(path).parts if len(os.fsencode(part)) > 255), None)


def _shortened(text: str, keep: int = 40) -> str:
    return text if len(text) <= keep else text[:keep] + "..."


def _is_standard_output(info: os.stat_result) -> bool:
    """Whether ``info`` is the file behind this process's standard output (``-o /dev/stdout > out.txt``)."""
    try:
        ours = os.fstat(sys.stdout.fileno())
    except (OSError, ValueError):
        return False
    return (ours.st_dev, ours.st_ino) == (info.st_dev, info.st_ino)


def _umask() -> int:
    """The process umask (mkstemp creates files 0600; new outputs should get the usual mode)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _same_file(target: Path, other: str | Path) -> bool:
    try:
        return target.resolve() == Path(other).resolve() or (target.exists() and os.path.samefile(target, other))
    except OSError:
        return False


def _writable_folder(target: Path, named: str) -> None:
    """The folder ``target`` goes into exists and takes a new file, or a SemplanError; no folder is made.

    A mistyped `-o reslts/c.json` is an error, not a new folder tree.
    """
    folder = target.parent
    existing = folder
    while not existing.exists():
        if existing == existing.parent:
            break
        existing = existing.parent
    if not existing.is_dir():
        raise SemplanError(f"cannot write {named}: {existing} is a file, not a folder")
    if existing != folder:
        raise SemplanError(f"cannot write {named}: there is no folder {folder} (semplan makes none; create it first)")
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=f".{target.name[:200]}.", suffix=".tmp")
    except OSError as exc:
        raise SemplanError(f"cannot write {named}: {_reason(exc)} ({folder})") from None
    os.close(fd)
    os.unlink(probe)


class _Target:
    """One output as the user named it, and how it will be written."""

    def __init__(self, named: str):
        self.named = named
        self.path = Path(named)
        self.through = named == STDOUT or named.startswith(_PASS_THROUGH_ROOTS)
        #: a name for this process's own standard output (``-``, ``/dev/stdout``): written to file descriptor 1
        self.is_stdout = named == STDOUT
        part = _long_part(named)
        if part is not None:
            raise SemplanError(f"cannot write {_shortened(named)}: the name {_shortened(part)} is over 255 bytes")
        if named != STDOUT:
            try:
                info = self.path.stat()
            except FileNotFoundError:
                return
            except OSError as exc:
                if exc.errno == errno.ENOTDIR:
                    raise SemplanError(f"cannot write {named}: part of its folder is a file, not a folder") from None
                raise SemplanError(f"cannot write {named}: {_reason(exc)}") from None
            if stat.S_ISDIR(info.st_mode):
                raise SemplanError(f"cannot write {named}: it is a directory")
            self.is_stdout = _is_standard_output(info)
            self.through = self.through or self.is_stdout or not stat.S_ISREG(info.st_mode)

    def check(self) -> None:
        if self.is_stdout:
            return
        if self.through:
            with self._open_through():
                pass
        else:
            _writable_folder(self.path.resolve(), self.named)

    @contextlib.contextmanager
    def _open_through(self) -> Iterator[int]:
        """The target opened for writing as it is (a FIFO without a reader is an error, not a hang)."""
        if self.is_stdout:
            # not reopened: a second open file description would write over what the report prints
            sys.stdout.flush()
            yield sys.stdout.fileno()
            return
        try:
            fd = os.open(self.path, os.O_WRONLY | os.O_NONBLOCK)
        except OSError as exc:
            hint = ": no process reads that FIFO" if exc.errno == errno.ENXIO else ""
            raise SemplanError(f"cannot write {self.named}: {_reason(exc)}{hint}") from None
        try:
            os.set_blocking(fd, True)
            yield fd
        finally:
            os.close(fd)

    def write_through(self, data: bytes) -> None:
        with self._open_through() as fd:
            try:
                _write_all(fd, data)
            except OSError as exc:
                raise SemplanError(f"cannot write {self.named}: {_reason(exc)}") from None


class _TempFiles:
    """Temporary files that are removed however the process ends, unless they were renamed into place."""

    def __init__(self) -> None:
        self.paths: list[str] = []

    def create(self, beside: Path, suffix: str = ".tmp") -> tuple[int, str]:
        fd, tmp = tempfile.mkstemp(dir=beside.parent, prefix=f".{beside.name[:200]}.", suffix=suffix)
        self.paths.append(tmp)
        return fd, tmp

    def remove(self) -> None:
        for tmp in self.paths:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        self.paths.clear()

    @contextlib.contextmanager
    def guarded(self) -> Iterator["_TempFiles"]:
        """Turn the polite fatal signals into an exit that runs this cleanup (Ctrl-C already raises)."""

        def leave(signum, frame):
            raise SystemExit(128 + signum)

        previous = {}
        for signum in _FATAL_SIGNALS:
            with contextlib.suppress(ValueError, OSError):  # not the main thread: nothing to install
                previous[signum] = signal.signal(signum, leave)
        try:
            yield self
        finally:
            self.remove()
            for signum, handler in previous.items():
                signal.signal(signum, handler)


def _encoded(content: str | bytes) -> bytes:
    return content.encode("utf-8") if isinstance(content, str) else content


class OutputFiles:
    """The files one command will write, checked now (before the work), written together by :meth:`write`.

    ``named`` maps each option to the path the user gave (None when not given);
    ``protected`` are the inputs, which no output may replace.
    """

    def __init__(
        self, named: Mapping[str, str | os.PathLike | None], protected: Iterable[str | Path] = (), json_on_stdout: bool = False
    ):
        self.targets: dict[str, _Target] = {}
        given = {option: str(path) for option, path in named.items() if path is not None and str(path) != ""}
        seen: dict[str, str] = {}
        for option, path in given.items():
            target = _Target(path)
            key = "<stdout>" if target.is_stdout else str(target.path.resolve()) if not target.through else path
            if key in seen:
                raise SemplanError(f"{seen[key]} and {option} both name {path}: give each output its own file")
            seen[key] = option
            for p in protected:
                if path != STDOUT and _same_file(target.path, p):
                    raise SemplanError(f"refusing to write {path}: it is one of the input files")
            if target.is_stdout and json_on_stdout:
                raise SemplanError(f"{option} - and --json both write to standard output: name a file for {option}")
            target.check()
            self.targets[path] = target

    @property
    def uses_stdout(self) -> bool:
        """Whether an output goes to standard output (then the report belongs on standard error)."""
        return any(target.is_stdout for target in self.targets.values())

    def write(self, contents: Mapping[str, str | bytes]) -> list[str]:
        """Write each ``path -> content`` (paths as given to the constructor); return the paths written."""
        unknown = [path for path in contents if path not in self.targets]
        if unknown:
            raise ValueError(f"outputs not checked beforehand: {unknown}")
        temps = _TempFiles()
        with temps.guarded():
            staged: list[tuple[str, Path]] = []
            for path, content in contents.items():
                target = self.targets[path]
                if target.through:
                    continue
                real = target.path.resolve()
                try:
                    fd, tmp = temps.create(real)
                    with os.fdopen(fd, "wb") as fh:
                        fh.write(_encoded(content))
                    os.chmod(tmp, stat.S_IMODE(real.stat().st_mode) if real.exists() else 0o666 & ~_umask())
                except OSError as exc:
                    raise SemplanError(f"cannot write {path}: {_reason(exc)}") from None
                staged.append((tmp, real))
            for path, content in contents.items():
                if self.targets[path].through:
                    self.targets[path].write_through(_encoded(content))
            for tmp, real in staged:
                try:
                    os.replace(tmp, real)
                except OSError as exc:
                    raise SemplanError(f"cannot write {real}: {_reason(exc)}") from None
        return list(contents)


    def open_stream(self, path: str) -> BinaryIO:
        """One output opened for writing as the command goes (a recording), for a log that must outlive a kill.

        A regular file is created beside the target and renamed over it at
        once (a new inode, so the links of an earlier file keep their text;
        the mode an earlier file had, else the umask's), then written in
        place: a process killed half-way leaves what it wrote so far at the
        name the user gave. A device, FIFO or standard output is written through.
        """
        target = self.targets[path]
        try:
            if target.is_stdout:
                sys.stdout.flush()
                return os.fdopen(os.dup(sys.stdout.fileno()), "wb")
            if target.through:
                with target._open_through() as fd:
                    return os.fdopen(os.dup(fd), "wb")
            real = target.path.resolve()
            mode = stat.S_IMODE(real.stat().st_mode) if real.exists() else 0o666 & ~_umask()
            temps = _TempFiles()
            with temps.guarded():
                fd, tmp = temps.create(real)
                try:
                    os.chmod(tmp, mode)
                    os.replace(tmp, real)
                except OSError:
                    os.close(fd)
                    raise
                temps.paths.clear()
            return os.fdopen(fd, "wb")
        except OSError as exc:
            raise SemplanError(f"cannot write {path}: {_reason(exc)}") from None


def write_output(path: str | Path, content: str | bytes, protected: Iterable[str | Path] = ()) -> None:
    """Write one output file the user named, by the rules above."""
    OutputFiles({"output": path}, protected).write({str(path): content})


def rewrite_in_place(path: str | Path, content: str) -> None:
    """Replace the text of an input file the user asked to rewrite (``fmt``), keeping what the file is.

    A symlink is followed (the real file is rewritten, the link stays); mode and
    owner are kept; a file with several hard links is rewritten in its own
    inode (:func:`_rewrite_linked`), so the links keep sharing it.
    """
    real = Path(path).resolve()
    try:
        info = real.stat()
    except OSError as exc:
        raise SemplanError(f"cannot write {path}: {_reason(exc)}") from None
    data = _encoded(content)
    if info.st_nlink > 1:
        _rewrite_linked(real, str(path), data)
        return
    temps = _TempFiles()
    with temps.guarded():
        try:
            fd, tmp = temps.create(real)
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
            os.chmod(tmp, stat.S_IMODE(info.st_mode))
            if (info.st_uid, info.st_gid) != (os.getuid(), os.getgid()):
                with contextlib.suppress(PermissionError):
                    os.chown(tmp, info.st_uid, info.st_gid)
            os.replace(tmp, real)
        except OSError as exc:
            raise SemplanError(f"cannot write {path}: {_reason(exc)}") from None


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


#: the signals that would stop a process half-way through rewriting an inode; held back until it is whole again
_HELD_SIGNALS = {signal.SIGINT, *_FATAL_SIGNALS}


def _rewrite_linked(real: Path, named: str, data: bytes) -> None:
    """Write ``data`` into the inode of a hard-linked file, which has the old text or the new, never part of one.

    Renaming a new file over one name would cut it off from its other links,
    so the inode is overwritten, and an overwrite can fail half-way (a full
    disk, a quota, an I/O error). Before it, the old text goes to a backup
    beside the file and is synced, proving there is room for it; if the
    overwrite then fails, the old text is written back from memory: it fits in
    the blocks the file already had, so restoring needs no space the overwrite
    could not get. Only if that fails too is the backup kept, and the message
    names it. Ctrl-C, SIGTERM, SIGHUP and SIGQUIT are held back until the file
    is whole; after a SIGKILL or a crash mid-write the backup is still beside
    it (``.NAME.*.bak``). No full disk leaves a cut-off file.
    """
    temps = _TempFiles()
    with temps.guarded():
        try:
            target = os.open(real, os.O_RDWR | getattr(os, "O_CLOEXEC", 0))
        except OSError as exc:
            raise SemplanError(f"cannot write {named}: {_reason(exc)}") from None
        try:
            old = _read_all(target)
            try:
                fd, backup = temps.create(real, suffix=".bak")
                try:
                    _write_all(fd, old)
                    os.fsync(fd)
                finally:
                    os.close(fd)
            except OSError as exc:
                raise SemplanError(f"cannot write {named}: {_reason(exc)} (the file is unchanged)") from None
            held = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD_SIGNALS)
            try:
                _overwrite(target, data)
            except OSError as exc:
                try:
                    _overwrite(target, old)
                except OSError:
                    temps.paths.remove(backup)  # the one copy of the old text left: keep it
                    raise SemplanError(f"cannot write {named}: {_reason(exc)}; restoring it failed too,"
                                       f" its previous text is in {backup}") from None
                raise SemplanError(f"cannot write {named}: {_reason(exc)} (the file is unchanged)") from None
            finally:
                signal.pthread_sigmask(signal.SIG_SETMASK, held)
        finally:
            os.close(target)


def _read_all(fd: int) -> bytes:
    chunks = []
    while chunk := os.read(fd, 1 << 16):
        chunks.append(chunk)
    return b"".join(chunks)


def _overwrite(fd: int, data: bytes) -> None:
    os.lseek(fd, 0, os.SEEK_SET)
    _write_all(fd, data)
    os.ftruncate(fd, len(data))
    os.fsync(fd)
