"""The results of a campaign as JSON Lines, written chunk by chunk as chunks finish.

The first line says which campaign the file belongs to; every other line is
one run, tagged with its chunk. A chunk's lines go out in one write and are
flushed to disk, so after a crash only the last chunk can be incomplete;
``--resume`` drops that torn tail and skips every complete chunk. A chunk that
arrives a second time (Dask recomputed it) is not written again. The file
is locked (``flock``) from the moment it is opened until the campaign ends,
so a second campaign on the same ``--out`` is refused instead of appending
the same runs again.
"""

from __future__ import annotations

import errno
import fcntl
import json
import os

from semplan.campaign.runner import Chunk
from semplan.errors import Diagnostic, SemplanError, input_file_problem

FORMAT = "semplan-campaign-results"
VERSION = 1


class ResultStore:
    """Every run record of a campaign, in memory and (when ``path`` is given) in a JSON Lines file."""

    def __init__(self, campaign: dict, chunks: list[Chunk], path: str | None = None, resume: bool = False):
        self.campaign = campaign
        self.sizes = {c.id: len(c.runs) for c in chunks}
        self.path = path
        self.records: list[dict] = []
        self.done: set[int] = set()
        self.duplicates = 0
        self._file = None
        if path is None:
            return
        self._file = _locked(path, resume)
        try:
            if os.fstat(self._file.fileno()).st_size:
                self._read_back()
            else:
                self._append([self.header()])
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        """Release the file (and its lock); the records stay in memory."""
        if self._file is not None:
            self._file.close()
            self._file = None

    def __enter__(self) -> "ResultStore":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def header(self) -> dict:
        return {"format": FORMAT, "version": VERSION, "campaign": self.campaign}

    def add(self, chunk: Chunk, records: list[dict]) -> bool:
        """Keep a finished chunk; False (and nothing written) when it was already kept."""
        if chunk.id in self.done:
            self.duplicates += 1
            return False
        if len(records) != self.sizes[chunk.id]:
            raise SemplanError(f"chunk {chunk.id} came back with {len(records)} runs instead of {self.sizes[chunk.id]}")
        if self.path is not None:
            self._append(records)
        self.done.add(chunk.id)
        self.records.extend(records)
        return True

    def _append(self, lines: list[dict]) -> None:
        text = "".join(json.dumps(line, sort_keys=True, allow_nan=False) + "\n" for line in lines)
        try:
            self._file.write(text.encode("utf-8"))
            self._file.flush()
            os.fsync(self._file.fileno())
        except OSError as exc:
            raise SemplanError(f"cannot write {self.path}: {exc.strerror}") from None

    def _read_back(self) -> None:
        """Load a file of an interrupted run of this same campaign; cut off a chunk it did not finish."""
        raw = self._file.read()
        offset, good_end, line_no = 0, 0, 0
        pending: list[dict] = []
        for line in raw.splitlines(keepends=True):
            line_no += 1
            offset += len(line)
            try:
                data = json.loads(line) if line.endswith(b"\n") else None
            except (ValueError, UnicodeDecodeError):  # ValueError: also a number over Python's 4,300 digits
                data = None
            if line_no == 1:
                self._check_header(data)
                good_end = offset
                continue
            if data is None or not isinstance(data, dict) or "chunk" not in data:
                if offset < len(raw):
                    raise SemplanError(f"{self.path}:{line_no}: not a run record; the file is damaged")
                break  # a line torn by a crash
            if pending and pending[0]["chunk"] != data["chunk"]:
                raise SemplanError(f"{self.path}:{line_no}: chunk {pending[0]['chunk']} is incomplete; the file is damaged")
            pending.append(data)
            chunk = data["chunk"]
            if chunk in self.done or chunk not in self.sizes:
                raise SemplanError(f"{self.path}:{line_no}: chunk {chunk} is not one of this campaign's or appears twice")
            if len(pending) == self.sizes[chunk]:
                self.done.add(chunk)
                self.records.extend(pending)
                pending = []
                good_end = offset
        if good_end < len(raw):
            self._file.truncate(good_end)

    def _check_header(self, data) -> None:
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise SemplanError(f"{self.path}: not a campaign results file; refusing to touch it")
        if data.get("campaign") != self.campaign:
            theirs = data.get("campaign") or {}
            differ = sorted(k for k in set(theirs) | set(self.campaign) if theirs.get(k) != self.campaign.get(k))
            raise SemplanError(
                f"{self.path} holds another campaign (it differs in {', '.join(differ)}); --resume continues only the same one"
            )


def _locked(path: str, resume: bool):
    """``path`` opened for appending and locked against every other campaign, or a SemplanError saying why not."""
    try:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_APPEND | os.O_CLOEXEC, 0o666)
        except FileExistsError:
            if not resume:
                raise SemplanError(f"{path} already exists; pass --resume to continue that campaign, or choose another --out") from None
            fd = os.open(path, os.O_RDWR | os.O_APPEND | os.O_CLOEXEC)
    except OSError as exc:
        raise SemplanError(f"cannot write {path}: {exc.strerror}") from None
    problem = input_file_problem(os.fstat(fd))
    if problem is not None:
        os.close(fd)
        raise SemplanError(f"cannot use {path} for --out, which --resume reads back: {problem}")
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as exc:
        os.close(fd)
        if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN):
            raise SemplanError(Diagnostic(
                f"{path} is being written by another campaign that is still running",
                hint="wait for it to end (then --resume continues it), or give this one another --out",
            )) from None
        raise SemplanError(f"cannot lock {path}: {exc.strerror}") from None
    return os.fdopen(fd, "r+b")
