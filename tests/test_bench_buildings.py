"""The grid buildings of bench/families/buildings.py: their layouts, their seed, and verdicts as the reference finds them."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from reference_gr1 import ExplicitGame, assert_same_winning_region

from semplan.spec import compile_text
from semplan.synthesis.solver import Solver

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from families import families  # noqa: E402
from families.buildings import building_source, layout  # noqa: E402

#: buildings within the reference solver's 10 bits (rows, cols)
TINY = {"doors": [(1, 3), (1, 4), (2, 2)], "spine": [(2, 2), (2, 3)], "tree": [(1, 4), (2, 2)]}


def walls_of(source: str) -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    """(doors, passages) as the spec declares them."""
    doors = [(w[3], w[5]) for w in (line.split() for line in source.splitlines()) if w[:1] == ["door"]]
    passages = [(w[0], w[3]) for w in (line.split() for line in source.splitlines()) if w[1:3] == ["connects", "to"]]
    return doors, passages


@pytest.mark.parametrize(("kind", "rows", "cols"), [(k, r, c) for k, sizes in TINY.items() for r, c in sizes])
@pytest.mark.parametrize("fair", [True, False])
def test_winning_region_and_verdict_match_the_reference(kind, rows, cols, fair):
    spec = compile_text(building_source(kind, rows, cols, fair=fair), f"{kind}.spec")
    assert_same_winning_region(ExplicitGame(spec), Solver(spec))


def test_both_verdicts_are_among_the_cross_checked_buildings():
    verdicts = {Solver(compile_text(building_source(kind, 2, 2, fair=fair), "b.spec")).solve(strategy=False).realizable
                for kind in TINY for fair in (True, False)}
    assert verdicts == {True, False}


@pytest.mark.parametrize(("kind", "doors"), [("doors", 2 * 20 * 20 - 20 - 20), ("spine", 20 * 20 - 20)])
def test_door_counts_of_the_regular_layouts(kind, doors):
    found, _ = walls_of(building_source(kind, 20, 20))
    assert len(found) == doors


def test_every_room_is_reachable_and_the_tree_has_its_spanning_doors():
    for kind in ("doors", "spine", "tree"):
        source = building_source(kind, 12, 12)
        doors, passages = walls_of(source)
        neighbours: dict[str, set[str]] = {}
        for a, b in doors + passages:
            neighbours.setdefault(a, set()).add(b)
            neighbours.setdefault(b, set()).add(a)
        seen, todo = {"r0_0"}, ["r0_0"]
        while todo:
            for other in neighbours.get(todo.pop(), ()):
                if other not in seen:
                    seen.add(other)
                    todo.append(other)
        assert len(seen) == 144, kind
    tree_doors, _ = walls_of(building_source("tree", 12, 12))
    rest = len(layout("doors", 12, 12, None)[0]) - 143
    assert len(tree_doors) == 143 + round(0.1 * rest)


def test_the_seed_decides_the_building():
    assert building_source("tree", 10, 10, seed=1) == building_source("tree", 10, 10, seed=1)
    assert building_source("tree", 10, 10, seed=1) != building_source("tree", 10, 10, seed=2)


def test_the_families_span_100_to_400_rooms_in_three_layouts():
    known = families()
    sizes = {name: known[name].sizes for name in known if name.startswith("building-")}
    assert set(sizes) == {"building-doors", "building-spine", "building-tree"}
    assert min(min(s) for s in sizes.values()) ** 2 == 100 and max(max(s) for s in sizes.values()) ** 2 == 400


def test_the_rules_of_a_400_room_building_fit_the_frozen_start():
    """A door in every wall of 20 x 20 rooms: 1,527 bits whose rules take 780,000 nodes in the structural order,
    which outgrew a cap of a fixed 20 MB beside the variables' tables and started over, sifting."""
    from semplan.logic.bitblast import bitblast
    from semplan.synthesis import encoding
    from semplan.synthesis.encoding import SymbolicGame

    if encoding.BACKEND != "cudd":
        return
    spec = bitblast(families()["building-doors"].generate(20).spec)[0]
    game = SymbolicGame(spec)  # raised FrozenStartAbandoned("memory cap")
    assert game.on_trial and len(game.bdd) > 500_000


def test_bench_synth_runs_a_building_through_its_spec_and_its_slugsin(tmp_path):
    import synth

    groups = [g for g in synth.family_rows(tmp_path, quick=True) if g[0]["name"].startswith("building-spine")]
    slugsin_row, spec_row = groups[0][:2]
    assert spec_row["name"] == slugsin_row["name"] + " (.spec)" and spec_row["path"].endswith(".spec")
    assert spec_row["slugs_path"] == slugsin_row["path"]  # slugs reads the file the .spec compiles to
    verdicts = {synth.semplan_run(row["path"], "default", timeout=120)["verdict"] for row in (slugsin_row, spec_row)}
    assert verdicts == {"realizable"}
