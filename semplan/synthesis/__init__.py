"""GR(1) synthesis: BDD encoding, the fixpoints, strategies, controllers and the verifier.

The front door is :func:`synthesize` (verdict, strategy or counterstrategy) and
:func:`extract_explicit` (the explicit Mealy machine of a strategy). The names
are imported on first use, so that a command that only needs a constant of
``semplan.synthesis.controller`` does not load dd and CUDD.
"""

from semplan.lazy import lazy_exports

_HOME = {
    "extract_explicit": "explicit",
    "SEMANTICS": "solver",
    "Solver": "solver",
    "SynthesisResult": "solver",
    "check_realizable": "solver",
    "synthesize": "solver",
}

__all__ = sorted(_HOME)

__getattr__ = lazy_exports(__name__, _HOME)
