"""Motion planning for the disc robot: a PRM roadmap built once per map, queried per move."""

from semplan.motion.path import Path
from semplan.motion.reasons import NarrowGap, NoPath
from semplan.motion.roadmap import ProblemDefinition, Roadmap
from semplan.motion.space import StateSpace, ValidityChecker

__all__ = ["NarrowGap", "NoPath", "Path", "ProblemDefinition", "Roadmap", "StateSpace", "ValidityChecker"]
