"""semplan: reactive task planning for household robots.

Pipeline: spec (grammar, AST, checks) -> logic (GR(1) formulas) -> synthesis
(symbolic fixpoints, strategy) -> world (floorplan, regions, abstraction) ->
motion (PRM) -> execution (interpreter, simulator) -> cli and rendering.
"""

__version__ = "0.1.0"
