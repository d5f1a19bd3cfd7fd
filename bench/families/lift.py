"""The lift of Piterman, Pnueli and Sa'ar (VMCAI 2006), n floors with one-hot floor bits.

Buttons ``b_i`` (inputs) stay pressed until the lift is at floor i and are then
released; the lift (outputs ``f_i``, exactly one true) moves at most one floor
a step, moves up only while some button is pressed, serves every pressed
button (``GF (b_i -> f_i)``) and returns to the ground floor whenever no button
is pressed (``GF (f_0 | sb)``, sb = some button pressed).
"""

from __future__ import annotations

from semplan.logic.expr import Not, Var, conj, disj
from semplan.logic.gr1 import Clause, GR1Spec, Variable

from . import Family, Instance


def lift(n: int) -> Instance:
    b = [Var(f"b{i}") for i in range(n)]
    f = [Var(f"f{i}") for i in range(n)]
    f_next = [Var(f"f{i}", True) for i in range(n)]
    some_button = disj(b)
    variables = tuple(Variable(f"b{i}", "env", role="sensor") for i in range(n)) + tuple(
        Variable(f"f{i}", "sys") for i in range(n))
    env_safety = tuple(Clause(disj((Not(conj((b[i], f[i]))), Not(Var(f"b{i}", True)))), text=f"served {i} releases")
                       for i in range(n)) + tuple(
        Clause(disj((Not(b[i]), f[i], Var(f"b{i}", True))), text=f"button {i} stays pressed") for i in range(n))
    mutex = tuple(Clause(Not(conj((f_next[i], f_next[k]))), text=f"floors {i}, {k} exclusive")
                  for i in range(n) for k in range(i + 1, n))
    moves = tuple(Clause(disj((Not(f[i]), disj(f_next[k] for k in (i - 1, i, i + 1) if 0 <= k < n))),
                         text=f"from floor {i} one floor at most") for i in range(n))
    up_on_call = tuple(Clause(disj((Not(conj((f[i], f_next[i + 1]))), some_button)),
                              text=f"up from {i} only when called") for i in range(n - 1))
    goals = tuple(Clause(disj((Not(b[i]), f[i])), text=f"serve floor {i}") for i in range(n)) + (
        Clause(disj((f[0], some_button)), text="rest at the ground floor"),)
    spec = GR1Spec(variables, env_init=tuple(Clause(Not(x)) for x in b),
                   sys_init=(Clause(conj([f[0]] + [Not(x) for x in f[1:]])),),
                   env_safety=env_safety, sys_safety=mutex + moves + up_on_call, sys_liveness=goals,
                   name=f"lift_{n}")
    return Instance(spec)


FAMILY = Family(lift, sizes=(16, 24, 32, 40, 48), quick_sizes=(4, 8))
