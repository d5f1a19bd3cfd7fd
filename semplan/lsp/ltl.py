"""GR(1) clauses as readable LTL, for hover text: ``G (in_kitchen -> X grab_beer)``."""

from __future__ import annotations

from semplan.logic.expr import And, Compare, Const, Expr, Iff, Implies, Not, Or, Var, Xor

#: binding strength; a child binding less tightly than its parent gets parentheses
_PRECEDENCE = {Iff: 1, Implies: 2, Or: 3, Xor: 3, And: 4, Not: 5}
_INFIX = {And: " & ", Or: " | ", Xor: " xor ", Implies: " -> ", Iff: " <-> "}
_ATOM = 6

#: how each GR(1) part wraps its clauses
PART_WRAPPERS = {
    "env_init": ("assumption, initially", "{}"),
    "sys_init": ("guarantee, initially", "{}"),
    "env_safety": ("assumption, always", "G ({})"),
    "sys_safety": ("guarantee, always", "G ({})"),
    "env_liveness": ("assumption, infinitely often", "G F ({})"),
    "sys_liveness": ("guarantee, infinitely often", "G F ({})"),
}


def _leaf(e: Var | Compare) -> str:
    if isinstance(e, Var):
        return f"X {e.name}" if e.primed else e.name
    op = "=" if e.op == "==" else e.op
    text = f"{e.var} {op} {e.value}"
    return f"X({text})" if e.primed else text


#: an infix comparison binds looser than ``!``: ``!(location = hall)``, not ``!location = hall``
_COMPARISON = 4.5


def _precedence(e: Expr) -> float:
    if isinstance(e, Compare) and not e.primed:
        return _COMPARISON
    return _PRECEDENCE.get(type(e), _ATOM)


def render(e: Expr) -> str:
    """The formula in LTL notation with as few parentheses as precedence allows."""
    if isinstance(e, Const):
        return "true" if e.value else "false"
    if isinstance(e, (Var, Compare)):
        return _leaf(e)
    mine = _precedence(e)

    def child(c: Expr, strict: bool = False) -> str:
        text = render(c)
        theirs = _precedence(c)
        return f"({text})" if theirs < mine or (strict and theirs == mine) else text

    if isinstance(e, Not):
        return "!" + child(e.arg)
    if isinstance(e, (And, Or)):
        return _INFIX[type(e)].join(child(a) for a in e.args)
    # implication is right-associative; iff and xor are parenthesized on both sides when nested
    left_strict = True
    right_strict = not isinstance(e, Implies)
    return child(e.left, left_strict) + _INFIX[type(e)] + child(e.right, right_strict)


def render_clause(part: str, formula: Expr) -> tuple[str, str]:
    """``(what the part means, the clause as LTL)`` for one clause of ``part``."""
    meaning, wrapper = PART_WRAPPERS[part]
    return meaning, wrapper.format(render(formula))
