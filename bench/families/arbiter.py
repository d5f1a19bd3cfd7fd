"""The arbiter of the GR(1) papers (Piterman, Pnueli, Sa'ar 2006; Bloem et al., JCSS 2012, Sect. 2).

n clients and a four-phase handshake: client i raises ``r_i`` and keeps it
until granted, then lowers it eventually; the arbiter raises ``g_i`` only while
answering a request and keeps it until the request drops; at most one grant at
a time. Assumptions ``GF !(r_i & g_i)`` and guarantees ``GF (r_i <-> g_i)``
give n x n inner fixpoints, which is what makes the family hard.
"""

from __future__ import annotations

from semplan.logic.expr import Iff, Not, Var, conj, disj
from semplan.logic.gr1 import Clause, GR1Spec, Variable

from . import Family, Instance


def arbiter(n: int) -> Instance:
    r = [Var(f"r{i}") for i in range(n)]
    g = [Var(f"g{i}") for i in range(n)]
    r_next = [Var(f"r{i}", True) for i in range(n)]
    g_next = [Var(f"g{i}", True) for i in range(n)]
    variables = tuple(Variable(f"r{i}", "env", role="sensor") for i in range(n)) + tuple(
        Variable(f"g{i}", "sys") for i in range(n))
    env_safety = tuple(Clause(disj((Iff(r[i], g[i]), Iff(r_next[i], r[i]))), text=f"client {i} holds its request")
                       for i in range(n))
    env_liveness = tuple(Clause(Not(conj((r[i], g[i]))), text=f"client {i} releases") for i in range(n))
    mutex = tuple(Clause(Not(conj((g_next[i], g_next[k]))), text=f"g{i}, g{k} exclusive")
                  for i in range(n) for k in range(i + 1, n))
    hold = tuple(Clause(disj((Not(Iff(r[i], g[i])), Iff(g_next[i], g[i]))), text=f"grant {i} changes only to answer")
                 for i in range(n))
    goals = tuple(Clause(Iff(r[i], g[i]), text=f"answer client {i}") for i in range(n))
    spec = GR1Spec(variables, env_init=tuple(Clause(Not(x)) for x in r), sys_init=tuple(Clause(Not(x)) for x in g),
                   env_safety=env_safety, sys_safety=mutex + hold, env_liveness=env_liveness,
                   sys_liveness=goals, name=f"arbiter_{n}")
    return Instance(spec)


FAMILY = Family(arbiter, sizes=(16, 20, 24, 28, 32), quick_sizes=(3, 4))
