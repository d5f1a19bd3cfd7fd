"""GR(1) synthesis: BDD encoding, the fixpoints, strategies, controllers and the verifier.

The front door is :func:`synthesize` (verdict, strategy or counterstrategy) and
:func:`extract_explicit` (the explicit Mealy machine of a strategy).
"""

from semplan.synthesis.explicit import extract_explicit
from semplan.synthesis.solver import SEMANTICS, Solver, SynthesisResult, check_realizable, synthesize

__all__ = ["SEMANTICS", "Solver", "SynthesisResult", "check_realizable", "extract_explicit", "synthesize"]
