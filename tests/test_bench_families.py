"""The literature families of bench/families: well-formed, written to slugsin faithfully, solved as the reference solves them."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from reference_gr1 import ExplicitGame, assert_same_winning_region

from semplan.logic.gr1 import PARTS
from semplan.logic.slugsin import read_slugsin
from semplan.synthesis.solver import Solver

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from families import families, write_instance  # noqa: E402

#: small enough for the explicit reference solver (at most 10 bits)
TINY = [("arbiter", 2), ("arbiter", 3), ("lift", 2), ("lift", 3), ("household", 2), ("evasion", 2), ("pursuit", 2),
        ("pursuit", 3)]


@pytest.mark.parametrize(("family", "n"), TINY)
def test_winning_region_matches_reference(family, n):
    spec = families()[family].generate(n).spec
    assert_same_winning_region(ExplicitGame(spec), Solver(spec))


@pytest.mark.parametrize("family", sorted(families()))
def test_written_instances_read_back_with_the_same_verdict(family, tmp_path):
    generator = families()[family]
    for n in generator.quick_sizes:
        instance = generator.generate(n)
        path = write_instance(instance, tmp_path)
        expected = Solver(instance.spec).solve(strategy=False).realizable
        assert expected, f"{instance.spec.name} is meant to be realizable"
        assert Solver(read_slugsin(str(path))).solve(strategy=False).realizable == expected
        if instance.source is not None:
            assert (tmp_path / f"{instance.spec.name}.spec").read_text(encoding="utf-8") == instance.source


def test_the_family_writer_does_not_overwrite(tmp_path):
    import subprocess

    script = Path(__file__).resolve().parents[1] / "bench" / "families"
    first = subprocess.run([sys.executable, str(script), "lift", "2", "-o", str(tmp_path)], capture_output=True, text=True)
    assert first.returncode == 0, first.stderr
    (tmp_path / "lift_2.slugsin").write_text("mine", encoding="utf-8")
    second = subprocess.run([sys.executable, str(script), "lift", "2", "-o", str(tmp_path)], capture_output=True, text=True)
    assert second.returncode == 2 and "not overwriting" in second.stderr
    assert (tmp_path / "lift_2.slugsin").read_text(encoding="utf-8") == "mine"


@pytest.mark.parametrize("n", [2, 3])
def test_the_flat_dnf_file_is_solved_as_the_reference_solves_it(n, tmp_path):
    """pursuit's file is flat cubes, every cell enumerated: read in one pass, and its game is the reference's."""
    from semplan.logic.slugsin import PrefixClause

    path = write_instance(families()["pursuit"].generate(n), tmp_path)
    lines = [line for line in path.read_text(encoding="utf-8").splitlines() if line[:1] in "&|!"]
    assert lines and not any("$" in line for line in lines)
    assert any(line.startswith("| " * 8) for line in lines)  # a disjunction of many cubes
    spec = read_slugsin(str(path))
    assert all(isinstance(c, PrefixClause) for part in PARTS for c in spec.part(part))
    assert_same_winning_region(ExplicitGame(spec), Solver(spec))
