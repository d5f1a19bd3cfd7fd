"""A traffic light for an n-way crossing with queue sensors: Spectra's TrafficE2 (Maoz and Ringert, SYNTECH examples) grown.

Held out: the solver's knobs are tuned on the other families of this package,
never on this one (docs/synthesis.md, Benchmarks).

TrafficE2 has two approaches with car sensors and an emergency input: the
lights never show green to both approaches, all lights are red during an
emergency, a car waits while its light is red and moves on when it is green,
emergencies end infinitely often, and every car eventually gets green. Here
the crossing has n approaches and each sensor counts the queue, an integer
input ``queue_d`` in 0..capacity (a full lane turns further cars away); the
lights are one integer output ``green`` (0 all red, d + 1 approach d has
green), so "never two greens" is the encoding. The environment: a green
approach loses one car a step (cars arriving behind it pass through), a red
approach gains at most one, and during an emergency nobody joins a queue; the
emergency ends infinitely often. The controller: all red during an emergency,
green only to an approach with cars waiting, one green passes to another only
through an all-red step, and every queue is cleared infinitely often
(``GF queue_d == 0``), which takes up to ``capacity`` steps of green for one
approach while the others fill up.
"""

from __future__ import annotations

from semplan.logic.expr import Compare, Expr, Implies, Not, Var, conj, disj
from semplan.logic.gr1 import Clause, GR1Spec, IntDomain, Variable

from . import Family, Instance


def traffic(n: int, capacity: int = 7) -> Instance:
    approaches, levels = range(n), range(capacity + 1)
    emergency, emergency_next = Var("emergency"), Var("emergency", True)

    def queue(d: int, op: str, value: int, primed: bool = False) -> Expr:
        return Compare(f"queue{d}", op, value, primed)

    def green(d: int, primed: bool = False) -> Expr:
        """Approach d has green (d = -1: all lights red)."""
        return Compare("green", "==", d + 1, primed)

    variables = (tuple(Variable(f"queue{d}", "env", IntDomain(0, capacity)) for d in approaches)
                 + (Variable("emergency", "env"), Variable("green", "sys", IntDomain(0, n))))
    env_init = tuple(Clause(queue(d, "==", 0)) for d in approaches) + (Clause(Not(emergency)),)
    flows = tuple(
        Clause(Implies(conj((green(d), Not(emergency), queue(d, "==", q))), queue(d, "==", max(q - 1, 0), True)),
               text=f"approach {d} moves on at green ({q} waiting)")
        for d in approaches for q in levels)
    arrivals = tuple(
        Clause(Implies(conj((Not(green(d)), queue(d, "==", q))),
                        disj(queue(d, "==", k, True) for k in (q, q + 1) if k <= capacity)),
               text=f"approach {d} gains one car at most at red ({q} waiting)")
        for d in approaches for q in levels)
    frozen = tuple(
        Clause(Implies(conj((emergency, queue(d, "==", q))), queue(d, "==", q, True)),
               text=f"nobody joins approach {d} during an emergency ({q} waiting)")
        for d in approaches for q in levels)
    env_liveness = (Clause(Not(emergency), text="emergencies end"),)
    sys_init = (Clause(green(-1)),)
    sys_safety = (Clause(Implies(emergency_next, green(-1, True)), text="all red during an emergency"),) + tuple(
        Clause(Implies(green(d, True), queue(d, ">", 0, True)), text=f"green to approach {d} only while cars wait")
        for d in approaches) + tuple(
        Clause(Implies(green(d), disj((green(d, True), green(-1, True)))),
               text=f"green passes from approach {d} only through all red")
        for d in approaches)
    sys_liveness = tuple(Clause(queue(d, "==", 0), text=f"approach {d} cleared") for d in approaches)
    name = f"traffic_{n}" if capacity == 7 else f"traffic_{n}_{capacity}"
    spec = GR1Spec(variables, env_init=env_init, sys_init=sys_init, env_safety=flows + arrivals + frozen,
                   sys_safety=sys_safety, env_liveness=env_liveness, sys_liveness=sys_liveness, name=name)
    return Instance(spec)


FAMILY = Family(traffic, sizes=(20, 28, 36, 44, 48), quick_sizes=(2, 3))
