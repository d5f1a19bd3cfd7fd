"""The results of a campaign as JSON Lines, written chunk by chunk as chunks finish.

The first line says which campaign the file belongs to; every other line is
one run, tagged with its chunk. A chunk's lines go out in one write and are
flushed to disk, so after a crash only the last chunk can be incomplete;
``--resume`` drops that torn tail and skips every complete chunk. A chunk that
arrives a second time (Dask recomputed it) is not written again.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from semplan.campaign.runner import Chunk
from semplan.errors import SemplanError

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
        if path is None:
            return
        target = Path(path)
        if target.exists() and not resume:
            raise SemplanError(f"{path} already exists; pass --resume to continue that campaign, or choose another --out")
        if target.exists() and target.stat().st_size:
            self._read_back(target)
        else:
            self._append([self.header()])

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
            with open(self.path, "a", encoding="utf-8") as fh:
                fh.write(text)
                fh.flush()
                os.fsync(fh.fileno())
        except OSError as exc:
            raise SemplanError(f"cannot write {self.path}: {exc.strerror}") from None

    def _read_back(self, target: Path) -> None:
        """Load a file of an interrupted run of this same campaign; cut off a chunk it did not finish."""
        raw = target.read_bytes()
        offset, good_end, line_no = 0, 0, 0
        pending: list[dict] = []
        for line in raw.splitlines(keepends=True):
            line_no += 1
            offset += len(line)
            try:
                data = json.loads(line) if line.endswith(b"\n") else None
            except (json.JSONDecodeError, UnicodeDecodeError):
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
            with open(target, "r+b") as fh:
                fh.truncate(good_end)

    def _check_header(self, data) -> None:
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise SemplanError(f"{self.path}: not a campaign results file; refusing to touch it")
        if data.get("campaign") != self.campaign:
            theirs = data.get("campaign") or {}
            differ = sorted(k for k in set(theirs) | set(self.campaign) if theirs.get(k) != self.campaign.get(k))
            raise SemplanError(
                f"{self.path} holds another campaign (it differs in {', '.join(differ)}); --resume continues only the same one"
            )
