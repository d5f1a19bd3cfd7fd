"""Scalable GR(1) benchmark families, built directly as GR1Specs (used by bench/synth.py and the tests).

* ``arbiter(n)``: n clients request a resource, the arbiter grants at most one
  at a time and must answer every request; realizable for every n.
* ``lift(n)``: a lift on n floors moves one floor per step and must serve every
  pressed button; buttons stay pressed until served; realizable.
* ``evasion(n)``: a robot and an obstacle move on an n x n grid, one cell per
  step; the robot must never share the obstacle's cell and must visit two
  opposite corners infinitely often, while the obstacle promises to visit the
  centre infinitely often and never to step onto the robot's cell.
"""

from __future__ import annotations

from semplan.logic.expr import Compare, Expr, Not, Var, conj, disj
from semplan.logic.gr1 import Clause, GR1Spec, IntDomain, Variable


def _implies(a: Expr, b: Expr) -> Expr:
    return disj((Not(a), b))


def arbiter(n: int) -> GR1Spec:
    requests = [Var(f"r{i}") for i in range(n)]
    grants = [Var(f"g{i}") for i in range(n)]
    variables = tuple(Variable(f"r{i}", "env", role="sensor") for i in range(n)) + tuple(
        Variable(f"g{i}", "sys", role="action", verb="grant", target=f"client {i}") for i in range(n))
    mutex = [Clause(disj((Not(Var(f"g{i}", True)), Not(Var(f"g{k}", True)))), text=f"g{i} and g{k} exclusive")
             for i in range(n) for k in range(i + 1, n)]
    keep_asking = [Clause(_implies(conj((r, Not(g))), Var(r.name, True)), text=f"client {i} waits for its grant")
                   for i, (r, g) in enumerate(zip(requests, grants))]
    no_gift = [Clause(_implies(Not(Var(r.name, True)), Not(Var(g.name, True))), text=f"grant {i} only on request")
               for i, (r, g) in enumerate(zip(requests, grants))]
    goals = [Clause(_implies(r, g), text=f"answer client {i}") for i, (r, g) in enumerate(zip(requests, grants))]
    return GR1Spec(variables, env_init=tuple(Clause(Not(r)) for r in requests),
                   sys_init=tuple(Clause(Not(g)) for g in grants),
                   env_safety=tuple(keep_asking), sys_safety=tuple(mutex + no_gift),
                   sys_liveness=tuple(goals), name=f"arbiter_{n}")


def _step(var: str, size: int) -> list[Clause]:
    """``var`` changes by at most one per step on 0..size-1."""
    clauses = []
    for v in range(size):
        near = [Compare(var, "==", w, True) for w in (v - 1, v, v + 1) if 0 <= w < size]
        clauses.append(Clause(_implies(Compare(var, "==", v), disj(near)), text=f"{var} moves by one from {v}"))
    return clauses


def lift(n: int) -> GR1Spec:
    floor = "floor"
    buttons = [f"b{i}" for i in range(n)]
    variables = tuple(Variable(b, "env", role="sensor") for b in buttons) + (
        Variable(floor, "sys", IntDomain(0, n - 1), role="variable"),)
    stays_pressed = [Clause(_implies(conj((Var(b), Compare(floor, "!=", i))), Var(b, True)),
                            text=f"button {i} stays pressed until served") for i, b in enumerate(buttons)]
    goals = [Clause(_implies(Var(b), Compare(floor, "==", i)), text=f"serve floor {i}") for i, b in enumerate(buttons)]
    goals.append(Clause(Compare(floor, "==", 0), text="return to the ground floor"))
    return GR1Spec(variables, env_init=tuple(Clause(Not(Var(b))) for b in buttons),
                   sys_init=(Clause(Compare(floor, "==", 0)),), env_safety=tuple(stays_pressed),
                   sys_safety=tuple(_step(floor, n)), sys_liveness=tuple(goals), name=f"lift_{n}")


def _at(x: str, y: str, cx: int, cy: int, primed: bool = False) -> Expr:
    return conj((Compare(x, "==", cx, primed), Compare(y, "==", cy, primed)))


def _same_cell(n: int, a: tuple[str, str], a_next: bool, b: tuple[str, str], b_next: bool) -> Expr:
    return disj(conj((_at(*a, cx, cy, a_next), _at(*b, cx, cy, b_next))) for cx in range(n) for cy in range(n))


def evasion(n: int) -> GR1Spec:
    robot, obstacle = ("rx", "ry"), ("ox", "oy")
    grid = IntDomain(0, n - 1)
    variables = (Variable("ox", "env", grid), Variable("oy", "env", grid),
                 Variable("rx", "sys", grid), Variable("ry", "sys", grid))
    centre = n // 2
    env_safety = _step("ox", n) + _step("oy", n) + [
        Clause(Not(_same_cell(n, obstacle, True, robot, False)), text="the obstacle never steps onto the robot")]
    sys_safety = _step("rx", n) + _step("ry", n) + [
        Clause(Not(_same_cell(n, robot, True, obstacle, True)), text="never share the obstacle's cell")]
    return GR1Spec(
        variables,
        env_init=(Clause(_at(*obstacle, centre, centre)),),
        sys_init=(Clause(_at(*robot, 0, 0)),),
        env_safety=tuple(env_safety), sys_safety=tuple(sys_safety),
        env_liveness=(Clause(_at(*obstacle, centre, centre), text="the obstacle visits the centre"),),
        sys_liveness=(Clause(_at(*robot, 0, 0), text="visit the lower left corner"),
                      Clause(_at(*robot, n - 1, n - 1), text="visit the upper right corner")),
        name=f"evasion_{n}x{n}",
    )


FAMILIES = {"arbiter": arbiter, "lift": lift, "evasion": evasion}
