"""The scalable benchmark families are realizable at small sizes and their controllers verify."""

from __future__ import annotations

import pytest

from semplan.synthesis.explicit import extract_explicit
from semplan.synthesis.families import FAMILIES
from semplan.synthesis.solver import Solver, synthesize
from semplan.synthesis.verifier import verify


@pytest.mark.parametrize("family,n", [("arbiter", 3), ("lift", 3), ("evasion", 3)])
def test_family_controller_verifies(family, n):
    spec = FAMILIES[family](n)
    result = synthesize(spec)
    assert result.realizable
    assert verify(spec, extract_explicit(result.strategy)).ok


def test_evasion_without_the_centre_promise_is_unrealizable():
    # the obstacle may then sit in a goal corner forever
    spec = FAMILIES["evasion"](3).with_parts(env_liveness=())
    assert not Solver(spec).realizable()


@pytest.mark.parametrize("reorder", [True, False])
def test_reordering_does_not_change_verdicts(reorder):
    for family in FAMILIES.values():
        assert Solver(family(4), reorder=reorder).solve(strategy=False).realizable
