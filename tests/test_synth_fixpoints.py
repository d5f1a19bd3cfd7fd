"""The fixpoint shortcuts save work (the answers are cross-checked against the reference solver elsewhere)."""

from __future__ import annotations

import sys
from pathlib import Path

from semplan.synthesis.fixpoints import Fixpoints
from semplan.synthesis.solver import Solver

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from families import families  # noqa: E402


def test_x_fixpoints_inside_their_lower_bound_need_no_confirming_step(monkeypatch):
    # an X fixpoint computed from above takes one step plus one that confirms it, unless its
    # first iterate already lies inside the lower bound (cpre(reach) and the previous rank's X);
    # the household family has many assumptions and mostly such X fixpoints
    calls = []
    original = Fixpoints.x_fixpoint

    def counted(self, *args):
        calls.append(1)
        return original(self, *args)

    monkeypatch.setattr(Fixpoints, "x_fixpoint", counted)
    solver = Solver(families()["household"].generate(4).spec)
    assert solver.realizable()
    assert 0 < solver.fixpoints.iterations["x"] < 2 * len(calls)
