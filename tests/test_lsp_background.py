"""The realizability check in a child process: answers, failures reported, not swallowed."""

from __future__ import annotations

import asyncio
from pathlib import Path

import pytest

from semplan.lsp.background import RealizabilityChecks
from semplan.spec import compile_text

SPEC = "regions a, b\na connects to b\nthe robot starts in a\nnever in b\nvisit b\n"


def compiled(tmp_path: Path):
    path = tmp_path / "conflict.spec"
    path.write_text(SPEC, encoding="utf-8")
    return compile_text(SPEC, str(path)), str(path)


def test_check_in_a_child_marks_the_core(tmp_path: Path) -> None:
    spec, filename = compiled(tmp_path)
    checks = RealizabilityChecks()
    found = asyncio.run(asyncio.wait_for(checks.run("doc", spec, filename, "default"), timeout=120))
    assert sorted(d.span.line for d in found) == [4, 5]  # never in b holds from the start too
    assert checks.running == {}


def test_failure_in_the_child_is_raised_in_the_server(tmp_path: Path) -> None:
    spec, filename = compiled(tmp_path)
    with pytest.raises(RuntimeError, match="unknown initial-condition semantics"):
        asyncio.run(asyncio.wait_for(RealizabilityChecks().run("doc", spec, filename, "no-such"), timeout=120))
