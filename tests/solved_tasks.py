"""A shipped or written spec, solved once, with the floorplan it names and a roadmap on it: what a run needs."""

from __future__ import annotations

from pathlib import Path

from semplan.motion.roadmap import Roadmap
from semplan.spec import compile_file
from semplan.synthesis.solver import synthesize
from semplan.world.loader import load_floorplan


def solved_task(path: Path, samples: int = 800):
    """(spec, strategy, floorplan, roadmap) of a realizable spec."""
    spec = compile_file(str(path))
    result = synthesize(spec, counterstrategy=False)
    assert result.realizable, f"{path} must be realizable"
    floorplan = load_floorplan(spec.metadata["map"])
    return spec, result.strategy, floorplan, Roadmap.build(floorplan, samples=samples, k=12, seed=0)
