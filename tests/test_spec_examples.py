"""The shipped specs: every one compiles, and the solver agrees with its name about realizability."""

from __future__ import annotations

from pathlib import Path

import pytest

from semplan.logic.expr import variables_of
from semplan.spec import compile_file

ROOT = Path(__file__).resolve().parents[1]
SPECS = sorted((ROOT / "specs").glob("*.spec"))
HOUSE = ROOT / "maps" / "house.yaml"


def _needs_map(path: Path) -> bool:
    return 'map "' in path.read_text(encoding="utf-8")


@pytest.mark.parametrize("path", SPECS, ids=[p.name for p in SPECS])
def test_shipped_spec_compiles_with_consistent_variables(path):
    if _needs_map(path) and not HOUSE.is_file():
        pytest.skip("maps/house.yaml is not there")
    spec = compile_file(str(path))
    names = {v.name for v in spec.variables}
    for part in ("env_init", "sys_init", "env_safety", "sys_safety", "env_liveness", "sys_liveness"):
        for clause in spec.part(part):
            assert {n for n, _ in variables_of(clause.formula)} <= names
            assert clause.text
    assert spec.metadata["spec_file"] == str(path.resolve())


def test_beer_uses_the_house_map_and_the_shared_rules():
    if not HOUSE.is_file():
        pytest.skip("maps/house.yaml is not there")
    spec = compile_file(str(ROOT / "specs" / "beer.spec"))
    assert spec.metadata["map"] == str(HOUSE.resolve())
    assert spec.metadata["includes"] == [str((ROOT / "specs" / "house-rules.spec").resolve())]
    roles = {v.name: v.role for v in spec.variables}
    assert roles["location"] == "location" and roles["fridge_door_open"] == "openable"
    assert roles["grab_beer"] == "action" and roles["has_beer"] == "sensor"
    assert len(spec.env_liveness) == 1 and len(spec.sys_liveness) == 3


@pytest.mark.parametrize("path", SPECS, ids=[p.name for p in SPECS])
def test_realizability_matches_the_name(path):
    solver = pytest.importorskip("semplan.synthesis.solver")
    if _needs_map(path) and not HOUSE.is_file():
        pytest.skip("maps/house.yaml is not there")
    result = solver.check_realizable(compile_file(str(path)), "default")
    assert result.realizable == (not path.name.startswith("unrealizable"))
