"""A static BDD variable order for compiled specs: hubs first, then the bits that meet in a clause side by side.

The compiler declares variables by kind: every door's state among the
inputs, every action among the outputs. ``after the robot opens d, d is
open`` then joins bits a hundred levels apart, and the conjunction of such
clauses over a building is exponential in that order. Dynamic reordering
repairs it, but sifting hundreds of variables while the clauses are
conjoined costs more than the whole fixpoint. This order puts the bits that
most clauses mention (the location) on top, where every other bit's clauses
can branch on it, and the rest in the order they first appear in the
transition clauses, so a door's state and its action end up neighbours.

A slugsin file keeps its own order: its author (and slugs) chose it, and
benchmarks against slugs compare like with like.
"""

from __future__ import annotations

from semplan.logic.expr import Var, children
from semplan.logic.gr1 import GR1Spec

#: the parts whose first appearances decide the order: the transition relations first, they are the big BDDs
ORDER_PARTS = ("env_safety", "sys_safety", "env_init", "sys_init", "env_liveness", "sys_liveness")
#: a bit mentioned in more than this share of the clauses that mention the most mentioned bit is a hub
HUB_SHARE = 0.5


def _first_appearances(formula) -> list[str]:
    """The variable names of ``formula`` in left-to-right order of first appearance."""
    seen: set[int] = set()
    names: dict[str, None] = {}
    stack = [formula]
    while stack:
        node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        if isinstance(node, Var):
            names.setdefault(node.name)
        stack.extend(reversed(tuple(children(node))))
    return list(names)


def static_order(spec: GR1Spec) -> list[str] | None:
    """The bits of a boolean ``spec`` in the order to declare them, or None to keep the declaration order."""
    if spec.metadata.get("format") == "slugsin":
        return None
    clauses = [c for part in ORDER_PARTS for c in spec.part(part)]
    first: dict[str, int] = {}
    count: dict[str, int] = {}
    for clause in clauses:
        for name in _first_appearances(clause.formula):
            first.setdefault(name, len(first))
            count[name] = count.get(name, 0) + 1
    hub = HUB_SHARE * max(count.values(), default=0)
    unused = len(first)
    names = [v.name for v in spec.variables]
    return sorted(names, key=lambda n: (count.get(n, 0) <= hub, first.get(n, unused)))
