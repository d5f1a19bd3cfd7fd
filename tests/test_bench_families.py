"""The literature families of bench/families: well-formed, written to slugsin faithfully, solved as the reference solves them."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from reference_gr1 import ExplicitGame, assert_same_winning_region

from semplan.logic.slugsin import read_slugsin
from semplan.synthesis.solver import Solver

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from families import families, write_instance  # noqa: E402

#: small enough for the explicit reference solver (at most 10 bits)
TINY = [("arbiter", 2), ("arbiter", 3), ("lift", 2), ("lift", 3), ("household", 2), ("evasion", 2)]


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
