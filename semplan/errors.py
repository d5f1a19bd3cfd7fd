"""Source positions and user-facing errors.

Every error a user can cause is a :class:`SemplanError` carrying the place it
was found, so the CLI can print it like a compiler (``file:line:col: error:``,
the source line and a caret) and exit with code 2 instead of a traceback.
"""

from __future__ import annotations

import os
import re
import stat
from dataclasses import dataclass, field
from pathlib import Path


#: characters an excerpt shows as U+FFFD (tabs are expanded before)
_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]")

#: control characters other than newline and tab: what :func:`printable` replaces
_CONTROL_BUT_LAYOUT = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f]")


def printable(text: str) -> str:
    """``text`` with every control character but newline and tab shown as U+FFFD.

    A name, a path or a message built from what a user wrote may hold an escape
    sequence (a title change, a screen clear); none may reach the terminal.
    """
    return _CONTROL_BUT_LAYOUT.sub("\ufffd", text)


#: source lines longer than this are shown as a window of this many columns around the caret
EXCERPT_WIDTH = 120


@dataclass(frozen=True)
class SourceSpan:
    """A place in a file the user wrote; lines and columns count from 1."""

    file: str
    line: int
    col: int
    end_line: int | None = None
    end_col: int | None = None

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"

    def to_json(self) -> dict:
        return {
            "file": self.file,
            "line": self.line,
            "col": self.col,
            "end_line": self.end_line,
            "end_col": self.end_col,
        }


@dataclass
class Diagnostic:
    """One message about one place; ``severity`` is ``error``, ``warning`` or ``note``."""

    message: str
    span: SourceSpan | None = None
    severity: str = "error"
    hint: str | None = None
    #: the text of the source file, when it is not (or no longer) on disk
    source_text: str | None = field(default=None, repr=False, compare=False)

    def render(self) -> str:
        """Format as ``file:line:col: severity: message``, the source line and a caret."""
        where = f"{self.span}: " if self.span else ""
        lines = [f"{where}{self.severity}: {self.message}"]
        excerpt = self._excerpt()
        if excerpt:
            lines.extend(excerpt)
        if self.hint:
            lines.append(f"  hint: {self.hint}")
        return printable("\n".join(lines))

    def _excerpt(self) -> list[str]:
        if self.span is None or self.span.line < 1:
            return []
        text = self.source_text
        if text is None:
            try:
                text = Path(self.span.file).read_text(encoding="utf-8-sig", errors="replace")
            except OSError:
                return []
        source_lines = text.splitlines()
        if self.span.line > len(source_lines):
            return []
        # control characters (an escape sequence, a binary file) must not reach the terminal
        line = _CONTROL.sub("\ufffd", source_lines[self.span.line - 1].expandtabs(1))
        col = max(self.span.col, 1)
        width = 1
        if self.span.end_line == self.span.line and self.span.end_col and self.span.end_col > col:
            width = self.span.end_col - col
        width = max(1, min(width, len(line) - col + 1))
        if len(line) > EXCERPT_WIDTH:
            # a generated or minified line: show the part around the caret, not thousands of columns
            start = max(0, min(col - 1 - EXCERPT_WIDTH // 4, len(line) - EXCERPT_WIDTH))
            shown = line[start:start + EXCERPT_WIDTH]
            line = ("..." if start else "") + shown + ("..." if start + EXCERPT_WIDTH < len(line) else "")
            col = col - start + (3 if start else 0)
            width = max(1, min(width, EXCERPT_WIDTH - (col - 1 - (3 if start else 0))))
        gutter = f"{self.span.line:>4} | "
        return [gutter + line, " " * (len(gutter) + col - 1) + "^" + "~" * (width - 1)]

    def to_json(self) -> dict:
        return {
            "severity": self.severity,
            "message": self.message,
            "span": self.span.to_json() if self.span else None,
            "hint": self.hint,
        }


class SemplanError(Exception):
    """An error in something the user gave us (a spec, a map, a scenario, a flag).

    Holds one or more diagnostics; the CLI renders them and exits with code 2.
    """

    def __init__(self, diagnostics: Diagnostic | list[Diagnostic] | str, span: SourceSpan | None = None):
        if isinstance(diagnostics, str):
            diagnostics = [Diagnostic(diagnostics, span)]
        elif isinstance(diagnostics, Diagnostic):
            diagnostics = [diagnostics]
        self.diagnostics: list[Diagnostic] = list(diagnostics)
        super().__init__("\n".join(d.render() for d in self.diagnostics))

    def render(self) -> str:
        return "\n".join(d.render() for d in self.diagnostics)


class QuotesItsText:
    """For a parsed input that keeps its ``text``: errors that quote the offending line under a caret."""

    text: str | None

    def error(self, span: SourceSpan | None, message: str, hint: str | None = None) -> SemplanError:
        return SemplanError(Diagnostic(message, span, hint=hint, source_text=self.text))


#: the largest file read as a spec, map, scenario or controller, unless the user raises it
DEFAULT_MAX_INPUT_MB = 50.0


def max_input_bytes() -> int:
    """The size cap on input files: ``SEMPLAN_MAX_INPUT_MB`` (``semplan --max-input-mb``) or 50 MB."""
    try:
        megabytes = float(os.environ.get("SEMPLAN_MAX_INPUT_MB", DEFAULT_MAX_INPUT_MB))
    except ValueError:
        megabytes = DEFAULT_MAX_INPUT_MB
    return int(megabytes * 1024 * 1024) if megabytes > 0 else int(DEFAULT_MAX_INPUT_MB * 1024 * 1024)


def show_outside_files() -> bool:
    """Whether errors may quote files outside a spec's folder that fail to parse (``semplan --show-outside-files``)."""
    return os.environ.get("SEMPLAN_SHOW_OUTSIDE_FILES") == "1"


def unquoted_outside(exc: SemplanError, file: Path, folder: Path, written: str, span: SourceSpan | None, kind: str,
                     source_text: str | None = None) -> SemplanError:
    """``exc`` (``file`` failed to parse as ``kind``) without ``file``'s text, when it lies outside ``folder``.

    ``file`` was named as ``written`` at ``span`` (an include or map line, whose
    text is ``source_text``): that line is what the caret shows, and only the
    position of the first problem is kept, so an `include "/etc/shadow"` shows
    nothing of it. ``semplan --show-outside-files`` keeps the original.
    """
    real = file.resolve()
    if real.is_relative_to(folder) or show_outside_files():
        return exc
    first = exc.diagnostics[0].span if exc.diagnostics else None
    at = f" (first problem at line {first.line}, column {first.col})" if first and first.file == str(file) else ""
    return SemplanError(Diagnostic(
        f"'{written}' is not {kind}{at}; its text is not shown because {real} is outside {folder}", span,
        hint="semplan --show-outside-files shows it", source_text=source_text,
    ))


def _file_kind(mode: int) -> str:
    for test, kind in ((stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return kind
    return "not a regular file"


def _over_cap(limit: int) -> str:
    return (f"it is larger than the limit of {limit / 2 ** 20:g} MB "
            "(raise it with semplan --max-input-mb or SEMPLAN_MAX_INPUT_MB)")


def input_file_problem(info: os.stat_result) -> str | None:
    """Why a file of this status is not read as input (a directory, device, FIFO or socket, or over the size cap), or None.

    The one rule for every file semplan reads back, whether by :func:`read_user_bytes` or through a
    descriptor it holds for other reasons (a campaign's locked ``--out``).
    """
    if stat.S_ISDIR(info.st_mode):
        return "it is a directory, not a file"
    if not stat.S_ISREG(info.st_mode):
        return f"it is {_file_kind(info.st_mode)}, not a regular file"
    limit = max_input_bytes()
    return _over_cap(limit) if info.st_size > limit else None


def read_user_bytes(path: str | Path, span: SourceSpan | None = None, kind: str = "") -> bytes:
    """The bytes of a file the user named: a regular file (symlinks followed) of at most :func:`max_input_bytes`.

    A device, FIFO or socket is refused before a byte is read (``/dev/zero``
    never ends, a FIFO without a writer never answers), so is a file over the cap.
    """
    named = f"{kind} {path}" if kind else str(path)
    limit = max_input_bytes()
    try:
        # O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused right after
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise SemplanError(f"cannot read {named}: no such file", span) from None
    except IsADirectoryError:
        raise SemplanError(f"cannot read {named}: it is a directory, not a file", span) from None
    except OSError as exc:
        raise SemplanError(f"cannot read {named}: {exc.strerror}", span) from None
    try:
        problem = input_file_problem(os.fstat(fd))
        if problem is not None:
            raise SemplanError(f"cannot read {named}: {problem}", span)
        os.set_blocking(fd, True)
        with os.fdopen(os.dup(fd), "rb") as fh:
            data = fh.read(limit + 1)
    except OSError as exc:
        raise SemplanError(f"cannot read {named}: {exc.strerror}", span) from None
    finally:
        os.close(fd)
    if len(data) > limit:  # it grew after fstat
        raise SemplanError(f"cannot read {named}: {_over_cap(limit)}", span)
    return data


def read_user_file(path: str | Path, span: SourceSpan | None = None, kind: str = "") -> str:
    """The text of a file the user named (a spec, map, slugsin or controller), or a SemplanError saying why not.

    Read by :func:`read_user_bytes`. A byte order mark is dropped; a file that
    is not UTF-8 is reported at its first bad byte. ``span`` is where the file
    was named (an include line), if anywhere; ``kind`` ("scenario") names what
    the file was meant to be.
    """
    data = read_user_bytes(path, span, kind)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        col = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        at = f" at line {line}, column {col}" if span else ""
        message = f"{path}: not a UTF-8 text file (byte 0x{data[exc.start]:02x}{at} is not UTF-8)"
        shown = data.decode("utf-8-sig", errors="replace")
        where = span or SourceSpan(str(path), line, col)
        raise SemplanError(Diagnostic(message, where, source_text=None if span else shown)) from None
