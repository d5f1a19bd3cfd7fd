"""Propositional formulas over current- and next-state variables.

GR(1) needs no temporal operator but "next", and only on variables, so the
compiler pushes ``next`` down to the leaves: a leaf carries ``primed=True`` when
it talks about the next state. Boolean variables are :class:`Var`; a
finite-domain variable appears only inside a :class:`Compare` against a
constant of its domain (bit-blasting happens downstream).

Nodes are frozen dataclasses and compare structurally. Formulas read from
slugsin files share sub-formulas (the ``$`` operator), so consumers that walk a
formula should memoize on ``id(node)``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass

Value = bool | int | str


@dataclass(frozen=True)
class Const:
    value: bool


@dataclass(frozen=True)
class Var:
    """A boolean variable; ``primed`` means its value in the next state."""

    name: str
    primed: bool = False


@dataclass(frozen=True)
class Compare:
    """``var op value`` for a finite-domain variable; ``op`` is one of ``== != < <= > >=``.

    Order comparisons are only meaningful for integer domains; for an
    enumeration they use the declaration order of the values.
    """

    var: str
    op: str
    value: int | str
    primed: bool = False


@dataclass(frozen=True)
class Not:
    arg: "Expr"


@dataclass(frozen=True)
class And:
    args: tuple["Expr", ...]


@dataclass(frozen=True)
class Or:
    args: tuple["Expr", ...]


@dataclass(frozen=True)
class Implies:
    left: "Expr"
    right: "Expr"


@dataclass(frozen=True)
class Iff:
    left: "Expr"
    right: "Expr"


@dataclass(frozen=True)
class Xor:
    left: "Expr"
    right: "Expr"


Expr = Const | Var | Compare | Not | And | Or | Implies | Iff | Xor

TRUE = Const(True)
FALSE = Const(False)
COMPARE_OPS = ("==", "!=", "<", "<=", ">", ">=")


def conj(args: Iterable[Expr]) -> Expr:
    """Conjunction that drops ``true``, flattens nested ``And`` and collapses to one argument."""
    flat: list[Expr] = []
    for a in args:
        if isinstance(a, Const):
            if not a.value:
                return FALSE
            continue
        flat.extend(a.args if isinstance(a, And) else (a,))
    if not flat:
        return TRUE
    return flat[0] if len(flat) == 1 else And(tuple(flat))


def disj(args: Iterable[Expr]) -> Expr:
    """Disjunction that drops ``false``, flattens nested ``Or`` and collapses to one argument."""
    flat: list[Expr] = []
    for a in args:
        if isinstance(a, Const):
            if a.value:
                return TRUE
            continue
        flat.extend(a.args if isinstance(a, Or) else (a,))
    if not flat:
        return FALSE
    return flat[0] if len(flat) == 1 else Or(tuple(flat))


def children(e: Expr) -> tuple[Expr, ...]:
    if isinstance(e, Not):
        return (e.arg,)
    if isinstance(e, (And, Or)):
        return e.args
    if isinstance(e, (Implies, Iff, Xor)):
        return (e.left, e.right)
    return ()


def walk(e: Expr) -> Iterable[Expr]:
    """Every distinct node once (by identity), iteratively so deep formulas do not overflow the stack."""
    seen: set[int] = set()
    stack = [e]
    while stack:
        node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        yield node
        stack.extend(children(node))


def leaves(e: Expr) -> Iterable[Var | Compare]:
    return (n for n in walk(e) if isinstance(n, (Var, Compare)))


def variables_of(e: Expr) -> set[tuple[str, bool]]:
    """The ``(name, primed)`` pairs a formula mentions."""
    return {(leaf.var if isinstance(leaf, Compare) else leaf.name, leaf.primed) for leaf in leaves(e)}


def has_primed(e: Expr) -> bool:
    return any(leaf.primed for leaf in leaves(e))


def transform(e: Expr, leaf_fn: Callable[[Var | Compare], Expr]) -> Expr:
    """Rebuild ``e`` with every leaf replaced by ``leaf_fn(leaf)``; shared nodes stay shared.

    Iterative (post-order with an explicit stack), so formulas thousands of
    levels deep, as slugsin files contain, do not overflow the Python stack.
    """
    memo: dict[int, Expr] = {}
    stack: list[tuple[Expr, bool]] = [(e, False)]
    while stack:
        n, expanded = stack.pop()
        key = id(n)
        if key in memo:
            continue
        if isinstance(n, (Var, Compare)):
            memo[key] = leaf_fn(n)
        elif isinstance(n, Const):
            memo[key] = n
        elif not expanded:
            stack.append((n, True))
            stack.extend((c, False) for c in children(n) if id(c) not in memo)
        elif isinstance(n, Not):
            memo[key] = Not(memo[id(n.arg)])
        elif isinstance(n, And):
            memo[key] = And(tuple(memo[id(a)] for a in n.args))
        elif isinstance(n, Or):
            memo[key] = Or(tuple(memo[id(a)] for a in n.args))
        else:
            memo[key] = type(n)(memo[id(n.left)], memo[id(n.right)])
    return memo[id(e)]


def prime(e: Expr) -> Expr:
    """The formula about the next state: every leaf primed (leaves already primed are an error)."""

    def bump(leaf: Var | Compare) -> Expr:
        if leaf.primed:
            raise ValueError("next of next is not GR(1)")
        if isinstance(leaf, Var):
            return Var(leaf.name, True)
        return Compare(leaf.var, leaf.op, leaf.value, True)

    return transform(e, bump)


def compare_values(op: str, left: int, right: int) -> bool:
    if op == "==":
        return left == right
    if op == "!=":
        return left != right
    if op == "<":
        return left < right
    if op == "<=":
        return left <= right
    if op == ">":
        return left > right
    if op == ">=":
        return left >= right
    raise ValueError(f"unknown comparison {op!r}")


def evaluate(
    e: Expr,
    current: Mapping[str, Value],
    nxt: Mapping[str, Value] | None = None,
    order: Mapping[str, Mapping[str, int]] | None = None,
) -> bool:
    """Truth value of ``e`` in a state (and, for primed leaves, the next state).

    ``order`` gives, for enumeration variables, the position of each value, so
    order comparisons on enumerations follow the declaration order.
    """
    memo: dict[int, bool] = {}

    def leaf_value(leaf: Var | Compare) -> bool:
        state = nxt if leaf.primed else current
        if state is None:
            raise ValueError("formula mentions the next state but none was given")
        if isinstance(leaf, Var):
            return bool(state[leaf.name])
        actual = state[leaf.var]
        if leaf.op in ("==", "!="):
            return (actual == leaf.value) == (leaf.op == "==")
        if isinstance(actual, str):
            rank = (order or {}).get(leaf.var)
            if rank is None:
                raise ValueError(f"no value order known for {leaf.var}")
            return compare_values(leaf.op, rank[actual], rank[leaf.value])
        return compare_values(leaf.op, actual, leaf.value)

    # post-order, iteratively
    stack: list[tuple[Expr, bool]] = [(e, False)]
    while stack:
        node, expanded = stack.pop()
        key = id(node)
        if key in memo:
            continue
        if isinstance(node, Const):
            memo[key] = node.value
        elif isinstance(node, (Var, Compare)):
            memo[key] = leaf_value(node)
        elif not expanded:
            stack.append((node, True))
            stack.extend((c, False) for c in children(node) if id(c) not in memo)
        else:
            if isinstance(node, Not):
                memo[key] = not memo[id(node.arg)]
            elif isinstance(node, And):
                memo[key] = all(memo[id(a)] for a in node.args)
            elif isinstance(node, Or):
                memo[key] = any(memo[id(a)] for a in node.args)
            elif isinstance(node, Implies):
                memo[key] = (not memo[id(node.left)]) or memo[id(node.right)]
            elif isinstance(node, Iff):
                memo[key] = memo[id(node.left)] == memo[id(node.right)]
            else:
                memo[key] = memo[id(node.left)] != memo[id(node.right)]
    return memo[id(e)]
