"""The AMBA AHB bus arbiter of Bloem, Galler, Jobstmann, Piterman, Pnueli and Weiglhofer (DATE 2007), n masters.

Inputs: ``hbusreq_i``, ``hlock_i`` (master i asks for the bus, locked),
``hready`` (the slave finished a transfer), ``hburst`` (SINGLE, BURST4, INCR).
Outputs: ``hmaster`` (who owns the bus), ``hgrant_i``, ``hmastlock``, ``start``
(a transfer begins), ``decide`` (the arbiter re-decides), ``locked``, and the
monitor states the paper adds to put its rules in GR(1) form: ``state_a1``
(A1, an input: it belongs to the assumption), ``state_g2`` (G2), ``beats`` (G3, the beats of a 4-beat burst) and
``state_g10_i`` (G10). The rules are the paper's A1-A4 and G1-G11.
"""

from __future__ import annotations

from semplan.logic.expr import Compare, Expr, Iff, Not, Var, conj, disj
from semplan.logic.gr1 import Clause, EnumDomain, GR1Spec, IntDomain, Variable

from . import Family, Instance


def _implies(a: Expr, b: Expr) -> Expr:
    return disj((Not(a), b))


def amba(n: int) -> Instance:
    def v(name: str, primed: bool = False) -> Var:
        return Var(name, primed)

    req = [f"hbusreq{i}" for i in range(n)]
    lock = [f"hlock{i}" for i in range(n)]
    grant = [f"hgrant{i}" for i in range(n)]
    g10 = [f"state_g10_{i}" for i in range(1, n)]
    variables = (
        tuple(Variable(r, "env") for r in req) + tuple(Variable(x, "env") for x in lock)
        + (Variable("hready", "env"), Variable("hburst", "env", EnumDomain(("single", "burst4", "incr"))),
           Variable("state_a1", "env"))
        + (Variable("hmaster", "sys", IntDomain(0, n - 1)),) + tuple(Variable(g, "sys") for g in grant)
        + tuple(Variable(x, "sys") for x in ("hmastlock", "start", "decide", "locked", "state_g2"))
        + (Variable("beats", "sys", IntDomain(0, 3)),) + tuple(Variable(x, "sys") for x in g10)
    )
    master_is = [Compare("hmaster", "==", i) for i in range(n)]
    master_next = [Compare("hmaster", "==", i, True) for i in range(n)]
    busreq = disj(conj((master_is[i], v(req[i]))) for i in range(n))
    incr_locked = conj((v("hmastlock"), Compare("hburst", "==", "incr")))
    burst4_locked = conj((v("hmastlock"), Compare("hburst", "==", "burst4")))

    env_init = tuple(Clause(Not(v(x))) for x in req + lock + ["hready", "state_a1"])
    env_safety = (
        # A1: a locked incremental burst ends: the owner eventually lowers its request (monitor state_a1)
        Clause(_implies(conj((Not(v("state_a1")), incr_locked, v("start"))), v("state_a1", True)), text="A1 starts"),
        Clause(_implies(conj((Not(v("state_a1")), Not(conj((incr_locked, v("start")))))), Not(v("state_a1", True))),
               text="A1 idle"),
        Clause(_implies(conj((v("state_a1"), busreq)), v("state_a1", True)), text="A1 waits"),
        Clause(_implies(conj((v("state_a1"), Not(busreq))), Not(v("state_a1", True))), text="A1 ends"),
    ) + tuple(Clause(_implies(v(lock[i], True), v(req[i], True)), text=f"A3 lock {i} only with a request")
              for i in range(n))
    env_liveness = (Clause(Not(v("state_a1")), text="A1"), Clause(v("hready"), text="A2 the slave answers"))

    sys_init = tuple(Clause(x) for x in (
        master_is[0], Not(v("hmastlock")), Not(v("start")), v("decide"), Not(v("locked")), v(grant[0]),
        Not(v("state_g2")), Compare("beats", "==", 0))) + tuple(
        Clause(Not(v(x))) for x in grant[1:] + g10)

    g = []
    g.append(Clause(_implies(Not(v("hready")), Not(v("start", True))), text="G1 start only after hready"))
    # G2: after a locked INCR start, no new start while the owner still requests
    g += [
        Clause(_implies(conj((Not(v("state_g2")), incr_locked, v("start"))), v("state_g2", True)), text="G2 opens"),
        Clause(_implies(conj((Not(v("state_g2")), Not(conj((incr_locked, v("start")))))), Not(v("state_g2", True))),
               text="G2 idle"),
        Clause(_implies(conj((v("state_g2"), Not(v("start")), busreq)), v("state_g2", True)), text="G2 waits"),
        Clause(_implies(conj((v("state_g2"), Not(v("start")), Not(busreq))), Not(v("state_g2", True))),
               text="G2 closes"),
        Clause(Not(conj((v("state_g2"), v("start")))), text="G2 no start inside an INCR burst"),
    ]
    # G3: a locked BURST4 started with hready takes four beats without a new start
    beat = [Compare("beats", "==", k) for k in range(4)]
    beat_next = [Compare("beats", "==", k, True) for k in range(4)]
    g += [
        Clause(_implies(conj((beat[0], burst4_locked, v("start"), v("hready"))), beat_next[1]), text="G3 first beat"),
        Clause(_implies(conj((beat[0], Not(conj((burst4_locked, v("start"), v("hready")))))), beat_next[0]),
               text="G3 idle"),
    ] + [Clause(_implies(conj((beat[k], v("hready"))), beat_next[(k + 1) % 4]), text=f"G3 beat {k + 1}")
         for k in range(1, 4)] + [
        Clause(_implies(conj((beat[k], Not(v("hready")))), beat_next[k]), text=f"G3 waits at beat {k}")
        for k in range(1, 4)] + [
        Clause(_implies(Not(beat[0]), Not(v("start"))), text="G3 no start inside a BURST4")]
    g += [Clause(_implies(v("hready"), Iff(v(grant[i]), master_next[i])), text=f"G4 grant {i} makes master")
          for i in range(n)]
    g.append(Clause(_implies(v("hready"), Iff(v("locked"), v("hmastlock", True))), text="G5 lock follows"))
    g += [Clause(_implies(Not(v("start", True)), Iff(master_is[i], master_next[i])), text=f"G6 master {i} stays")
          for i in range(n)]
    g.append(Clause(_implies(Not(v("start", True)), Iff(v("hmastlock"), v("hmastlock", True))), text="G6 lock stays"))
    g += [Clause(_implies(conj((v("decide"), v(grant[i], True))), Iff(v(lock[i]), v("locked", True))),
                 text=f"G7 lock of {i}") for i in range(n)]
    g += [Clause(_implies(Not(v("decide")), Iff(v(grant[i]), v(grant[i], True))), text=f"G8 grant {i} stays")
          for i in range(n)]
    g.append(Clause(_implies(Not(v("decide")), Iff(v("locked"), v("locked", True))), text="G8 locked stays"))
    g.append(Clause(_implies(conj([v("decide")] + [Not(v(r)) for r in req]), v(grant[0], True)),
                    text="G9 the default master"))
    for i in range(1, n):  # G10: no grant to a master that has not asked since its last grant
        s, gi, ri = v(g10[i - 1]), v(grant[i]), v(req[i])
        g += [
            Clause(_implies(conj((Not(s), Not(gi), Not(ri))), v(g10[i - 1], True)), text=f"G10 {i} closes"),
            Clause(_implies(conj((Not(s), disj((gi, ri)))), Not(v(g10[i - 1], True))), text=f"G10 {i} open"),
            Clause(Not(conj((s, gi))), text=f"G10 {i} no gift"),
            Clause(_implies(conj((s, ri)), Not(v(g10[i - 1], True))), text=f"G10 {i} asked"),
            Clause(_implies(conj((s, Not(ri))), v(g10[i - 1], True)), text=f"G10 {i} still closed"),
        ]
    g += [Clause(Not(conj((v(grant[i], True), v(grant[k], True)))), text=f"grants {i}, {k} exclusive")
          for i in range(n) for k in range(i + 1, n)]
    g.append(Clause(disj(v(x, True) for x in grant), text="some grant"))
    sys_liveness = (Clause(Not(v("state_g2")), text="G2 ends"),) + tuple(
        Clause(disj((Not(v(req[i])), master_is[i])), text=f"G11 serve master {i}") for i in range(n))
    spec = GR1Spec(variables, env_init=env_init, sys_init=sys_init, env_safety=env_safety, sys_safety=tuple(g),
                   env_liveness=env_liveness, sys_liveness=sys_liveness, name=f"amba_{n}")
    return Instance(spec)


FAMILY = Family(amba, sizes=(3, 4, 5, 6), quick_sizes=(2,))
