"""Grid evasion: the robot and obstacle game of semplan.synthesis.families.evasion, n x n cells."""

from __future__ import annotations

from semplan.synthesis.families import evasion as evasion_spec

from . import Family, Instance


def evasion(n: int) -> Instance:
    return Instance(evasion_spec(n))


FAMILY = Family(evasion, sizes=(16, 24, 32, 40, 48), quick_sizes=(4, 8))
