"""The held-out families of bench/families (loadbalancer, traffic, philosophers): solved as the reference solves them, written faithfully.

They are the evidence that tuning the solver on the other families did not
overfit it, so a mistake in them would hide exactly what they are for: their
winning regions are checked state by state against the explicit reference
solver, their controllers against the verifier, and each assumption that
makes them realizable is shown to matter.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from reference_gr1 import ExplicitGame, assert_same_winning_region, reference_realizable

from semplan.logic.bitblast import bitblast
from semplan.logic.slugsin import read_slugsin
from semplan.synthesis.encoding import SymbolicGame
from semplan.synthesis.explicit import extract_explicit
from semplan.synthesis.solver import Solver, synthesize
from semplan.synthesis.verifier import verify

BENCH = Path(__file__).resolve().parents[1] / "bench"
sys.path.insert(0, str(BENCH))
from families import families  # noqa: E402
from families.loadbalancer import loadbalancer  # noqa: E402
from families.philosophers import philosophers  # noqa: E402
from families.traffic import traffic  # noqa: E402

HELD_OUT = ("loadbalancer", "traffic", "philosophers")
#: (clients, servers), (approaches, capacity) and philosophers small enough for the explicit reference solver
TINY = [loadbalancer(1, 2), loadbalancer(2, 2), loadbalancer(2, 3), loadbalancer(3, 2),
        traffic(2, 1), traffic(2, 3), traffic(3, 2), philosophers(2), philosophers(3)]


@pytest.mark.parametrize("instance", TINY, ids=lambda instance: instance.spec.name)
def test_winning_region_matches_reference(instance):
    assert reference_realizable(instance.spec)
    assert_same_winning_region(ExplicitGame(instance.spec), Solver(instance.spec))


def _without(spec, part: str, text_start: str):
    kept = tuple(c for c in spec.part(part) if not c.text.startswith(text_start))
    assert len(kept) < len(spec.part(part)), f"no clause of {part} starts with {text_start!r}"
    return spec.with_parts(**{part: kept})


@pytest.mark.parametrize(("spec", "why"), [
    # after one grant per server every server is busy for good and the next request waits forever
    (_without(loadbalancer(1, 2).spec, "env_liveness", "server"), "servers never finish"),
    # a long emergency fills both lanes to 2, then emergencies every other step undo each green step
    (_without(traffic(2, 2).spec, "env_safety", "nobody joins"), "cars join during emergencies"),
    # an emergency forever keeps every light red
    (_without(traffic(2, 1).spec, "env_liveness", "emergencies end"), "emergencies never end"),
    # a philosopher who eats for ever keeps both forks, and his neighbour starves
    (_without(philosophers(3).spec, "env_liveness", "philosopher 0"), "philosopher 0 is never full"),
], ids=lambda value: value if isinstance(value, str) else "")
def test_each_assumption_the_families_rely_on_matters(spec, why):
    assert not reference_realizable(spec), why
    assert_same_winning_region(ExplicitGame(spec), Solver(spec))
    assert not Solver(spec).solve(strategy=False).realizable


#: explicit controllers stay small here (the traffic light's quick size 3 has 4,096 states and takes minutes)
CONTROLLED = [loadbalancer(2), loadbalancer(4), traffic(2), traffic(3, 3), philosophers(3), philosophers(4)]


@pytest.mark.parametrize("instance", CONTROLLED, ids=lambda instance: instance.spec.name)
def test_controllers_the_verifier_accepts(instance):
    result = synthesize(instance.spec)
    assert result.realizable
    report = verify(instance.spec, extract_explicit(result.strategy))
    assert report.ok, report


@pytest.mark.parametrize("family", HELD_OUT)
def test_the_written_slugsin_reads_back_to_the_same_game(family, tmp_path):
    """bench/families writes the file slugs and semplan are timed on; read back, it is the same game part by part."""
    n = families()[family].quick_sizes[-1]
    written = subprocess.run([sys.executable, str(BENCH / "families"), family, str(n), "-o", str(tmp_path)],
                             capture_output=True, text=True)
    assert written.returncode == 0, written.stderr
    ours = SymbolicGame(bitblast(families()[family].generate(n).spec)[0])
    theirs = SymbolicGame(read_slugsin(written.stdout.strip()), bdd=ours.bdd)
    for part in ("env_init", "sys_init", "env_trans", "sys_trans", "env_live", "sys_live"):
        assert getattr(theirs, part) == getattr(ours, part), part
    assert ours.env_trans != ours.bdd.true and ours.sys_live != [ours.bdd.true]


def test_the_held_out_families_are_registered():
    """bench/synth.py --family takes its choices from families(), so these are the names a run can ask for."""
    assert set(HELD_OUT) <= set(families())
    for family in HELD_OUT:
        generated = families()[family]
        assert generated.quick_sizes and generated.sizes and max(generated.quick_sizes) < min(generated.sizes)
