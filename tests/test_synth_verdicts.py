"""Verdicts of the shipped slugs benchmarks (../shared/bench) must match slugs'."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from semplan.errors import SemplanError
from semplan.logic.slugsin import read_slugsin
from semplan.synthesis.solver import Solver

BENCH = Path(__file__).resolve().parents[1].parent / "shared" / "bench"
#: slugs flags that map onto our options; any other flag is a slugs-only feature
FLAG_SEMANTICS = {"--sysInitRoboticsSemantics": "robotics"}
SMALL_SECONDS = 1.0


def rows(folder: str) -> list:
    table = BENCH / folder / "VERDICTS.tsv"
    if not table.is_file():
        return [pytest.param(None, marks=pytest.mark.skip(reason=f"benchmark data {table} is absent"))]
    with table.open(encoding="utf-8") as fh:
        found = list(csv.DictReader(fh, delimiter="\t"))
    params = []
    for row in found:
        flags = row.get("slugs_flags", "").split()
        unsupported = [f for f in flags if f not in FLAG_SEMANTICS]
        marks = []
        if unsupported:
            marks.append(pytest.mark.skip(reason=f"slugs-only option {' '.join(unsupported)}"))
        elif row["verdict"] == "timeout" or float(row["slugs_seconds"]) > SMALL_SECONDS:
            marks.append(pytest.mark.skip(reason="large: run bench/synth.py"))
        params.append(pytest.param((folder, row), marks=marks, id=f"{row['path']}{' ' + ' '.join(flags) if flags else ''}"))
    return params


def semantics_of(row: dict) -> str:
    flags = row.get("slugs_flags", "").split()
    return next((FLAG_SEMANTICS[f] for f in flags if f in FLAG_SEMANTICS), "default")


@pytest.mark.parametrize("case", rows("slugs-examples") + rows("slugs-generated"))
def test_verdict_matches_slugs(case):
    folder, row = case
    path = BENCH / folder / row["path"]
    if row["verdict"] == "error":
        with pytest.raises(SemplanError) as info:
            read_slugsin(str(path))
        assert "OUTPUT_" in str(info.value), "the reader should name the unsupported section"
        return
    spec = read_slugsin(str(path))
    result = Solver(spec, semantics_of(row)).solve(strategy=False)
    assert result.semantics == semantics_of(row)
    assert ("realizable" if result.realizable else "unrealizable") == row["verdict"]
