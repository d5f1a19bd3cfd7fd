"""A static BDD variable order from the formulas: hubs first, then shared state, then the bits that meet side by side.

The compiler declares variables by kind: every door's state among the
inputs, every action among the outputs. ``after the robot opens d, d is
open`` then joins bits a hundred levels apart, and the conjunction of such
clauses over a building is exponential in that order. Dynamic reordering
repairs it, but sifting hundreds of variables while the clauses are
conjoined costs more than the whole fixpoint. This order puts the bits that
most clauses mention (the location) on top, where every other bit's clauses
can branch on it, and the rest in the order they first appear in the
transition clauses, so a door's state and its action end up neighbours.

Between the two go the variables outside any numbered family. A spec of n
like components (GenBuf's senders ``stob_req0``.. with their acks, AMBA's
masters) names each component's bits with its number, and the bits without
one are the state the components share (GenBuf's FIFO and receiver
handshake). Every component's rules read that state, as they read a hub,
but each shared bit is in few clauses, so counts do not find it. Below the
components, every path through them ends in its own copy of the shared
part; on top, the components see it decided: the fixpoint of GenBuf n=12
does 2.6 million lookups instead of 6.0, AMBA n=3 2.7 instead of 7.0, and
the specs without numbered families keep their order.

Slugsin files get the same order. Their declaration order is by kind too
(inputs, then outputs), and with it the solver needed CUDD's sifting from
the first conjunction on, which was most of its time (factory assembly 5x5:
0.62 of 0.66 s of encoding); in this order most families of bench/families
need no sifting at all. Where it does not suit a spec (the shipped
Cinderella and moving-obstacle files, whose authors ordered them with care),
the solver's frozen start gives up on it and starts over, in the order one
sifting pass gives the rules or in ``declared_order`` (encoding.py).
"""

from __future__ import annotations

import re

from semplan.logic.expr import Var, children
from semplan.logic.gr1 import Clause, GR1Spec
from semplan.logic.slugsin import PrefixClause

#: the parts whose first appearances decide the order: the transition relations first, they are the big BDDs
ORDER_PARTS = ("env_safety", "sys_safety", "env_init", "sys_init", "env_liveness", "sys_liveness")
#: a variable mentioned in more than this share of the clauses that mention the most mentioned one is a hub
HUB_SHARE = 0.75
#: hubs are a few variables that meet all others (a location, a turn); when more than this share of the
#: variables qualify, the counts come from pairwise rules such as mutual exclusion
#: (every grant of an arbiter), and no bit is put on top
MAX_HUB_SHARE = 0.25


def _first_appearances(clause: Clause) -> tuple[str, ...] | list[str]:
    """The variable names of a clause in left-to-right order of first appearance.

    A slugsin line without buffers has them already: the reader took them
    from its tokens, which are that order (slugsin.py); other clauses are walked.
    """
    if isinstance(clause, PrefixClause):
        return clause.names
    seen: set[int] = set()
    names: dict[str, None] = {}
    stack = [clause.formula]
    while stack:
        node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        if isinstance(node, Var):
            names.setdefault(node.name)
        stack.extend(reversed(tuple(children(node))))
    return list(names)


def _variable(bit: str) -> str:
    """The variable a bit belongs to: bit-blasting names an integer's bits ``x@0.low.high``, ``x@1``, ..."""
    return bit.split("@", 1)[0]


def _indexed(variables) -> set[str]:
    """The variables that are one of a numbered family (``req3`` of ``req0``..``req11``, ``door2_open``).

    A family is two or more names that differ only in their numbers.
    """
    pattern = {x: re.sub(r"\d+", "#", x) for x in variables}
    size: dict[str, int] = {}
    for shape in pattern.values():
        size[shape] = size.get(shape, 0) + 1
    return {x for x, shape in pattern.items() if "#" in shape and size[shape] > 1}


def static_order(spec: GR1Spec) -> list[str]:
    """The bits of a boolean ``spec`` in the order to declare them: the variables ordered, each one's bits together.

    Hubs first, then the variables of no numbered family, then the rest;
    within each, by first appearance (module doc).

    An integer's bits stay side by side, least significant first, as they were
    declared: the rules compare and count with the whole number, and a hub
    among its bits would tear it apart.
    """
    bits: dict[str, list[str]] = {}
    for v in spec.variables:
        bits.setdefault(_variable(v.name), []).append(v.name)
    first: dict[str, int] = {}
    count: dict[str, int] = {}
    for clause in (c for part in ORDER_PARTS for c in spec.part(part)):
        for variable in dict.fromkeys(_variable(name) for name in _first_appearances(clause)):
            first.setdefault(variable, len(first))
            count[variable] = count.get(variable, 0) + 1
    hub = HUB_SHARE * max(count.values(), default=0)
    hubs = {x for x in bits if count.get(x, 0) > hub}
    if len(hubs) > MAX_HUB_SHARE * len(bits):
        hubs = set()
    indexed = _indexed(bits)
    unused = len(first)
    ordered = sorted(bits, key=lambda x: (x not in hubs, x in indexed, first.get(x, unused)))
    return [bit for variable in ordered for bit in bits[variable]]


def declared_order(spec: GR1Spec) -> list[str] | None:
    """The order to declare in where sifting does the rest: structural for a compiled spec, None for a slugsin file.

    A compiled spec declares its bits by kind, an order sifting cannot repair
    in time over a building; a slugsin file keeps its author's order, from
    which CUDD's sifting finds a good one (the shipped slugs files' orders are
    what the frozen start falls back on, encoding.py).
    """
    return None if spec.metadata.get("format") == "slugsin" else static_order(spec)
