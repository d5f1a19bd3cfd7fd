"""Which regions the robot can ever be in, so the compiler can leave out inputs that cannot matter.

A door's state matters only when it blocks a move the robot can make: a door
into a region that a rule forbids at every step (``always avoid bathroom``), or
between regions the robot can never reach from its start, blocks nothing the
robot would do, and the clause saying so is implied by the others on every
state the robot can reach. The analysis is syntactic and conservative: a rule
excludes a region only when setting the location to it makes the rule false
whatever the other variables are.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Mapping
from itertools import product

from semplan.logic.expr import (
    FALSE,
    TRUE,
    And,
    Compare,
    Const,
    Expr,
    Iff,
    Implies,
    Not,
    Or,
    Var,
    Xor,
    conj,
    disj,
    evaluate,
    transform,
    variables_of,
)


def _fixed(formula: Expr, variable: str, value: str, primed: bool) -> Expr:
    """``formula`` with ``variable`` (current or next) set to ``value`` and the constants folded."""

    def leaf(node: Var | Compare) -> Expr:
        if isinstance(node, Compare) and node.var == variable and node.primed == primed and node.op in ("==", "!="):
            return TRUE if (node.value == value) == (node.op == "==") else FALSE
        return node

    return _fold(transform(formula, leaf))


def _fold(e: Expr) -> Expr:
    """Constant folding: enough to see that a formula became ``false``."""
    if isinstance(e, Not):
        arg = _fold(e.arg)
        return Const(not arg.value) if isinstance(arg, Const) else Not(arg)
    if isinstance(e, And):
        return conj(_fold(a) for a in e.args)
    if isinstance(e, Or):
        return disj(_fold(a) for a in e.args)
    if isinstance(e, (Implies, Iff, Xor)):
        left, right = _fold(e.left), _fold(e.right)
        if isinstance(e, Implies):
            return disj([_fold(Not(left)), right])
        if isinstance(left, Const) and isinstance(right, Const):
            return Const((left.value == right.value) == isinstance(e, Iff))
        return type(e)(left, right)
    return e


def excluded(formulas: Iterable[Expr], variable: str, value: str, primed: bool) -> bool:
    """Whether some formula is false whenever ``variable`` (current or next) equals ``value``."""
    return any(_fixed(f, variable, value, primed) == FALSE for f in formulas)


def reachable_regions(
    neighbours: Mapping[str, list[str]], location: str, sys_init: list[Expr], sys_safety: list[Expr]
) -> set[str]:
    """The regions the robot can be in: from every start the initial rules allow, through regions
    no safety rule forbids."""
    forbidden = {r for r in neighbours if excluded(sys_safety, location, r, True)}
    frontier = deque(r for r in neighbours if r not in forbidden and not excluded(sys_init, location, r, False))
    seen = set(frontier)
    while frontier:
        region = frontier.popleft()
        for other in neighbours[region]:
            if other not in seen and other not in forbidden:
                seen.add(other)
                frontier.append(other)
    return seen


#: the most valuations of a clause group's other variables that `always_satisfiable` tries
MAX_VALUATIONS = 4096


def always_satisfiable(
    init: list[Expr], safety: list[Expr], variable: str, domains: Mapping[str, tuple], order: Mapping[str, Mapping]
) -> bool:
    """Whether the environment can always keep these assumptions about its input ``variable``:
    some first value satisfies ``init``, and from every current state some next value satisfies
    ``safety`` (which reads ``variable`` and the current state, and ``variable`` next).

    Such assumptions bind nothing else, so when no guarantee reads ``variable`` they and the
    variable can go without changing who wins. Too many valuations to try: not known, False.
    """
    values = domains[variable]
    if init and not any(all(evaluate(f, {variable: v}, None, order) for f in init) for v in values):
        return False
    names = sorted({name for f in safety for name, primed in variables_of(f) if not primed} | {variable})
    count = 1
    for name in names:
        count *= len(domains[name])
    if count > MAX_VALUATIONS:
        return False
    for combination in product(*(domains[n] for n in names)):
        current = dict(zip(names, combination))
        if not any(all(evaluate(f, current, {variable: v}, order) for f in safety) for v in values):
            return False
    return True
