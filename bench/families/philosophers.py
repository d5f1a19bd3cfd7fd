"""Dijkstra's dining philosophers (Hierarchical ordering of sequential processes, 1971) with the fork controller synthesized.

Held out: the solver's knobs are tuned on the other families of this package,
never on this one (docs/synthesis.md, Benchmarks).

n philosophers sit at a round table with a fork between each two neighbours;
a philosopher eats while holding both forks beside him. Hunger is the
environment's (``hungry_p``, an input): a hungry philosopher stays hungry
until he eats, and every eating philosopher is eventually full. The
controller moves the forks: ``fork_f`` (an integer output) is 0 on the table,
1 with philosopher f, 2 with philosopher f + 1 (mod n), so a fork is never
held by two. A fork passes from one philosopher to the other only through
the table, stays with a philosopher exactly as long as he is hungry (he
eats until he is full and never puts a fork back to help a neighbour), and a
philosopher picks up one fork a step. The controller must keep the
table free of deadlock (everybody holding one fork) and of starvation
(``GF (!hungry_p | eats_p)`` for each philosopher).
"""

from __future__ import annotations

from semplan.logic.expr import Compare, Expr, Implies, Not, Var, conj, disj
from semplan.logic.gr1 import Clause, GR1Spec, IntDomain, Variable

from . import Family, Instance

TABLE, LEFT_HAND, RIGHT_HAND = 0, 1, 2


def philosophers(n: int) -> Instance:
    table = range(n)
    hungry = [Var(f"hungry{p}") for p in table]
    hungry_next = [Var(f"hungry{p}", True) for p in table]

    def fork(f: int, where: int, primed: bool = False) -> Expr:
        return Compare(f"fork{f % n}", "==", where, primed)

    def holds(p: int, primed: bool = False) -> tuple[Expr, Expr]:
        """Philosopher p has his own fork p in the left hand and fork p - 1 in the right."""
        return fork(p, LEFT_HAND, primed), fork(p - 1, RIGHT_HAND, primed)

    def eats(p: int) -> Expr:
        return conj(holds(p))

    variables = tuple(Variable(f"hungry{p}", "env") for p in table) + tuple(
        Variable(f"fork{f}", "sys", IntDomain(TABLE, RIGHT_HAND)) for f in table)
    env_init = tuple(Clause(Not(h)) for h in hungry)
    env_safety = tuple(Clause(Implies(conj((hungry[p], Not(eats(p)))), hungry_next[p]),
                              text=f"philosopher {p} stays hungry until he eats") for p in table)
    env_liveness = tuple(Clause(Not(conj((hungry[p], eats(p)))), text=f"philosopher {p} gets full") for p in table)
    sys_init = tuple(Clause(fork(f, TABLE)) for f in table)
    through_table = tuple(
        Clause(Implies(fork(f, a), Not(fork(f, b, True))), text=f"fork {f} passes only through the table")
        for f in table for a, b in ((LEFT_HAND, RIGHT_HAND), (RIGHT_HAND, LEFT_HAND)))
    only_hungry = tuple(
        Clause(Implies(held_next, hungry_next[p]), text=f"philosopher {p} holds forks only while hungry")
        for p in table for held_next in holds(p, True))
    keeps = tuple(
        Clause(Implies(conj((held, hungry_next[p])), held_next), text=f"philosopher {p} keeps his forks while hungry")
        for p in table for held, held_next in zip(holds(p), holds(p, True)))
    one_at_a_time = tuple(
        Clause(Not(conj([Not(held) for held in holds(p)] + list(holds(p, True)))),
               text=f"philosopher {p} picks up one fork a step") for p in table)
    sys_liveness = tuple(Clause(disj((Not(hungry[p]), eats(p))), text=f"philosopher {p} does not starve")
                         for p in table)
    spec = GR1Spec(variables, env_init=env_init, sys_init=sys_init, env_safety=env_safety,
                   sys_safety=through_table + only_hungry + keeps + one_at_a_time, env_liveness=env_liveness,
                   sys_liveness=sys_liveness, name=f"philosophers_{n}")
    return Instance(spec)


FAMILY = Family(philosophers, sizes=(7, 9, 11, 13, 14), quick_sizes=(2, 3))
