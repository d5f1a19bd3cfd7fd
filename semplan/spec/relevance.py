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
    And,
    Compare,
    Const,
    Expr,
    Iff,
    Implies,
    Not,
    Or,
    Var,
    evaluate,
    variables_of,
)


def _possible(formula: Expr, variable: str, primed: bool, values: frozenset) -> tuple[frozenset, frozenset]:
    """(may, must): the values of ``variable`` (current or next) for which ``formula`` may be true,
    and for which it is true, whatever the other variables are (three-valued, all values at once)."""
    if isinstance(formula, Const):
        return (values, values) if formula.value else (frozenset(), frozenset())
    if isinstance(formula, Compare):
        if formula.var == variable and formula.primed == primed and formula.op in ("==", "!="):
            hit = frozenset({formula.value}) & values
            exact = hit if formula.op == "==" else values - hit
            return exact, exact
        return values, frozenset()
    if isinstance(formula, Var):
        return values, frozenset()
    if isinstance(formula, Not):
        may, must = _possible(formula.arg, variable, primed, values)
        return values - must, values - may
    if isinstance(formula, (And, Or)):
        pairs = [_possible(a, variable, primed, values) for a in formula.args]
        join = frozenset.intersection if isinstance(formula, And) else frozenset.union
        return join(*(p[0] for p in pairs)), join(*(p[1] for p in pairs))
    (left_may, left_must), (right_may, right_must) = (
        _possible(formula.left, variable, primed, values), _possible(formula.right, variable, primed, values)
    )
    if isinstance(formula, Implies):
        return (values - left_must) | right_may, (values - left_may) | right_must
    both_may, both_must = left_may & right_may, left_must & right_must
    neither_may, neither_must = (values - left_must) & (values - right_must), (values - left_may) & (values - right_may)
    if isinstance(formula, Iff):
        return both_may | neither_may, both_must | neither_must
    # Xor: exactly one of them
    return values - (both_must | neither_must), values - (both_may | neither_may)


def excluded(formulas: Iterable[Expr], variable: str, primed: bool, values: Iterable[str]) -> set[str]:
    """The values of ``variable`` (current or next) for which some formula is false whatever the rest is."""
    domain = frozenset(values)
    out: set[str] = set()
    for formula in formulas:
        if (variable, primed) in variables_of(formula):
            out |= domain - _possible(formula, variable, primed, domain)[0]
    return out


def reachable_regions(
    neighbours: Mapping[str, list[str]], location: str, sys_init: list[Expr], sys_safety: list[Expr]
) -> set[str]:
    """The regions the robot can be in: from every start the initial rules allow, through regions
    no safety rule forbids."""
    forbidden = excluded(sys_safety, location, True, neighbours)
    no_start = excluded(sys_init, location, False, neighbours)
    frontier = deque(r for r in neighbours if r not in forbidden and r not in no_start)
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
