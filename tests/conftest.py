"""Fixtures many test modules share: the shipped house and a roadmap on it."""

from pathlib import Path

import pytest

from semplan.motion.roadmap import Roadmap
from semplan.world.loader import load_floorplan

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def house():
    """maps/house.yaml, loaded once per module (modules may not share a mutated world)."""
    return load_floorplan(str(ROOT / "maps" / "house.yaml"))


@pytest.fixture(scope="module")
def roadmap(house):
    """A roadmap dense enough for the executor tests; modules that need another override it."""
    return Roadmap.build(house, samples=800, k=12, seed=0)
