"""The verbs that have a built-in primitive, as names only.

The command line checks the actions of a spec (``check syntax``, ``check
realizability``, ``compile``) before anything is simulated; importing the
primitives to learn their names would load numpy, shapely and the planner for
a syntax check. A test keeps this list equal to the registry's built-ins.
Every other verb runs as a timed action (``semplan.execution.primitives``).
"""

from __future__ import annotations

from collections.abc import Mapping

from semplan.errors import Diagnostic, SemplanError
from semplan.logic.gr1 import GR1Spec

BUILT_IN_VERBS = frozenset({"move", "open", "close", "grab", "drop", "put", "find", "clean", "stay"})
#: the built-in verbs whose primitive acts on something: a bare ``action drop`` names nothing to drop
TARGETED_VERBS = {"open": "a door or container", "close": "a door or container", "grab": "an object",
                  "drop": "an object", "put": "an object and its place", "find": "an object", "clean": "a region"}


def check_bare_verbs(spec: GR1Spec, timed: Mapping[str, float] | None = None) -> None:
    """Refuse, at its declaration, an action of a built-in verb that needs a target and has none, unless the
    map declares it among its timed ``actions:`` (then it is one of those, not the built-in)."""
    timed = timed or {}
    problems = [
        Diagnostic(f"'action {v.verb}' names nothing to {v.verb}: the built-in {v.verb} acts on {TARGETED_VERBS[v.verb]}",
                   v.origin,
                   hint=f"say what, e.g. 'action {v.verb} cup'; or declare '{v.verb}' under the map's actions: "
                        f"(e.g. '{v.verb}: {{seconds: 1}}') to make it a timed action of its own")
        for v in spec.variables
        if v.role == "action" and v.target is None and v.verb in TARGETED_VERBS and v.verb not in timed
    ]
    if problems:
        raise SemplanError(problems)


def bare_verbs(spec: GR1Spec) -> list[str]:
    """The verbs of the spec's actions that need a target and have none (the map may still declare them)."""
    return [v.verb for v in spec.variables if v.role == "action" and v.target is None and v.verb in TARGETED_VERBS]


def check_declared_actions(spec: GR1Spec) -> None:
    """:func:`check_bare_verbs` with the timed actions of the spec's map, read only when a bare verb needs them."""
    if not bare_verbs(spec):
        return
    timed: Mapping[str, float] = {}
    if spec.metadata.get("map"):
        from semplan.world.loader import load_floorplan

        timed = load_floorplan(spec.metadata["map"]).action_seconds
    check_bare_verbs(spec, timed)
