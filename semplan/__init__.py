"""semplan: reactive task planning for household robots.

Pipeline: spec (grammar, AST, checks) -> logic (GR(1) formulas) -> synthesis
(symbolic fixpoints, strategy) -> world (floorplan, regions, abstraction) ->
motion (PRM) -> runtime (the loop that runs a controller on a robot) with its
robots, the simulated house (execution) being one -> cli and rendering
(docs/architecture.md, "Layout").

As a library (docs/api.md): ``semplan.load``, ``semplan.synthesize``,
``semplan.simulate`` and the rest of :mod:`semplan.api`, imported on first use
so that ``import semplan`` (and the command line's start) loads none of them.
"""

from semplan.lazy import lazy_exports

__version__ = "0.1.0"

_HOME = dict.fromkeys(
    ["check_realizable", "compile_text", "extract", "load", "load_floorplan", "load_scenario", "parse_slugsin",
     "simulate", "synthesize", "to_slugsin", "verify"],
    "api",
)

__all__ = sorted(_HOME)

__getattr__ = lazy_exports(__name__, _HOME)
