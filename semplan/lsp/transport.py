"""The server's side of stdio: capped message sizes, the end of stdin, and files named by URI.

pygls reads a header line, then ``stdin.read(Content-Length)``: a length of
1e12 makes that read preallocate the body and crash the server. The reader
here hands pygls a body only up to MAX_MESSAGE_BYTES; in place of a longer one
it hands over at once a notification the server answers with a JSON-RPC error,
and drops the body's bytes in small chunks before it reads the next header (so
the next message still starts where it should). At the end of stdin it calls ``on_close`` first, so running checks
stop and the server exits instead of waiting for them. On the way out, answers to a client that
has gone are dropped quietly.
"""

from __future__ import annotations

import json
import os
import stat
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

#: the largest JSON-RPC message body read (bytes); a buffer this size is far past what is analysed
MAX_MESSAGE_BYTES = 32 * 1024 * 1024
#: a header line longer than this is cut (headers are a few dozen bytes)
MAX_HEADER_LINE = 4096
#: the largest file the server reads for a document the editor has not opened (bytes)
MAX_FILE_BYTES = 2 * 1024 * 1024
#: the notification that stands in for a dropped message
OVERSIZED = "$/semplan/oversizedMessage"
_CHUNK = 64 * 1024


class CappedStdin:
    """A binary stdin for pygls' reader that never reads a body over ``limit`` into memory."""

    def __init__(self, stream: BinaryIO, on_close: Callable[[], None], limit: int = MAX_MESSAGE_BYTES):
        self.stream = stream
        self.on_close = on_close
        self.limit = limit
        #: bytes of a dropped body still to skip
        self.skipping = 0

    def readline(self) -> bytes:
        while self.skipping:
            chunk = self.stream.read(min(self.skipping, _CHUNK))
            if not chunk:
                self.on_close()
                return b""
            self.skipping -= len(chunk)
        line = self.stream.readline(MAX_HEADER_LINE)
        if not line:
            self.on_close()
        return line

    def read(self, size: int) -> bytes:
        if size <= self.limit:
            body = self.stream.read(size)
            if not body:
                self.on_close()
            return body
        self.skipping = size
        return json.dumps({"jsonrpc": "2.0", "method": OVERSIZED, "params": {"bytes": size, "limit": self.limit}}).encode()


class ClientStdout:
    """The server's stdout for pygls' writer: once the client has gone (a broken pipe) or the stream
    was closed (at ``exit``), answers are dropped instead of raised, since pygls would print a
    traceback for each. The first broken pipe calls ``on_lost``; the end of stdin ends the server."""

    def __init__(self, stream: BinaryIO, on_lost: Callable[[], None]):
        self.stream = stream
        self.on_lost = on_lost
        self.gone = False

    def write(self, data: bytes) -> None:
        self._while_there(self.stream.write, data)

    def flush(self) -> None:
        self._while_there(self.stream.flush)

    def close(self) -> None:
        self._while_there(self.stream.close)  # the close flushes what a broken pipe left in the buffer
        self.gone = True

    def _while_there(self, operation: Callable, *args) -> None:
        if self.gone:
            return
        try:
            operation(*args)
        except BrokenPipeError:
            self.gone = True
            self.on_lost()


class UnreadableDocument(Exception):
    """A URI names no file the server may read; the message says why."""


def readable_file(path: str, roots: list[str]) -> str:
    """The text of ``path`` if it is a regular UTF-8 file of at most MAX_FILE_BYTES under one of ``roots``.

    Only documents the editor has not opened are read this way; a FIFO, a device
    or a file outside the workspace is refused before anything is read.
    """
    try:
        resolved = Path(path).resolve()
        inside = any(resolved.is_relative_to(Path(root).resolve()) for root in roots)
    except (OSError, RuntimeError, ValueError) as exc:  # a symlink loop (RuntimeError), a NUL byte (ValueError)
        raise UnreadableDocument(f"{path!r} names no readable file: {exc}") from None
    if not inside:
        raise UnreadableDocument(f"{path} is not open in the editor and lies outside the workspace")
    return read_regular_file(resolved)


def read_regular_file(path: str | Path) -> str:
    """The text of a regular UTF-8 file of at most MAX_FILE_BYTES (an unopened document, an include)."""
    try:
        # non-blocking, so a FIFO cannot hang the open; the checks are on what was opened
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except FileNotFoundError:
        raise UnreadableDocument(f"{path}: no such file") from None
    except OSError as exc:
        raise UnreadableDocument(f"{path}: {exc.strerror}") from None
    except ValueError:  # a NUL byte, which no file name holds
        raise UnreadableDocument(f"{str(path)!r}: no such file") from None
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode):  # checked before fdopen, which refuses a directory with IsADirectoryError
        os.close(fd)
        raise UnreadableDocument(f"{path} is not a regular file")
    with os.fdopen(fd, "rb") as handle:
        if info.st_size > MAX_FILE_BYTES:
            raise UnreadableDocument(f"{path} is {info.st_size} bytes, over the {MAX_FILE_BYTES}-byte limit for unopened files")
        data = handle.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        raise UnreadableDocument(f"{path} grew past the {MAX_FILE_BYTES}-byte limit for unopened files")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise UnreadableDocument(f"{path} is not a UTF-8 text file") from None
