"""Diagnosis of specs: why an unrealizable spec fails, in the user's words, and vacuous assumptions.

``classify`` names the kind of failure, ``unrealizable_core`` a minimal set of
the robot's rules that cannot be fulfilled, ``vacuity_problems`` the
assumptions that make a spec realizable for the wrong reason. docs/diagnosis.md
explains the output.
"""

from semplan.diagnosis.core import Core, Failure, classify, unrealizable_core
from semplan.diagnosis.explain import Explanation, explain
from semplan.diagnosis.vacuity import vacuity_problems

__all__ = ["Core", "Explanation", "Failure", "classify", "explain", "unrealizable_core", "vacuity_problems"]
