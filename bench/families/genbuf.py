"""GenBuf, the generalized buffer of Bloem, Galler, Jobstmann, Piterman, Pnueli and Weiglhofer (COCV 2007), n senders.

Senders talk to the buffer by a four-phase handshake (``stob_req_i`` in,
``btos_ack_i`` out), the buffer talks to one receiver the same way
(``btor_req`` out, ``rtob_ack`` in), and it stores data in a FIFO it drives
with ``enq``/``deq`` and observes through ``full``/``empty``. The buffer
enqueues exactly when it acknowledges a sender, dequeues exactly when the
receiver acknowledges, never enqueues into a full or dequeues from an empty
FIFO, serves every sender and keeps passing data on while the FIFO is not
empty. A round-robin token (``turn``) remembers whose request comes next, as in
the paper's arbiter part.
"""

from __future__ import annotations

from semplan.logic.expr import Compare, Expr, Iff, Not, Var, conj, disj
from semplan.logic.gr1 import Clause, GR1Spec, IntDomain, Variable

from . import Family, Instance


def _implies(a: Expr, b: Expr) -> Expr:
    return disj((Not(a), b))


def genbuf(n: int) -> Instance:
    req = [Var(f"stob_req{i}") for i in range(n)]
    req_next = [Var(f"stob_req{i}", True) for i in range(n)]
    ack = [Var(f"btos_ack{i}") for i in range(n)]
    ack_next = [Var(f"btos_ack{i}", True) for i in range(n)]
    btor, btor_next = Var("btor_req"), Var("btor_req", True)
    rack, rack_next = Var("rtob_ack"), Var("rtob_ack", True)
    enq, enq_next, deq, deq_next = Var("enq"), Var("enq", True), Var("deq"), Var("deq", True)
    full, full_next, empty, empty_next = Var("full"), Var("full", True), Var("empty"), Var("empty", True)
    variables = (tuple(Variable(f"stob_req{i}", "env") for i in range(n))
                 + tuple(Variable(x, "env") for x in ("rtob_ack", "full", "empty"))
                 + tuple(Variable(f"btos_ack{i}", "sys") for i in range(n))
                 + tuple(Variable(x, "sys") for x in ("btor_req", "enq", "deq"))
                 + (Variable("turn", "sys", IntDomain(0, n - 1)),))
    env_init = tuple(Clause(Not(x)) for x in req + [rack, full]) + (Clause(empty),)
    env_safety = tuple(
        Clause(_implies(conj((req[i], Not(ack[i]))), req_next[i]), text=f"sender {i} holds its request")
        for i in range(n)) + tuple(
        Clause(_implies(ack[i], Not(req_next[i])), text=f"sender {i} lowers after the ack") for i in range(n)) + (
        Clause(_implies(Not(btor), Not(rack_next)), text="no ack without a request"),
        Clause(_implies(conj((btor, rack)), rack_next), text="the receiver holds its ack while requested"),
        Clause(_implies(conj((enq, Not(deq))), Not(empty_next)), text="FIFO not empty after an enqueue"),
        Clause(_implies(conj((deq, Not(enq))), Not(full_next)), text="FIFO not full after a dequeue"),
        Clause(_implies(conj((Not(enq), Not(deq))), conj((Iff(full, full_next), Iff(empty, empty_next)))),
               text="FIFO unchanged when idle"),
        Clause(Not(conj((full_next, empty_next))), text="FIFO never full and empty"),
    )
    env_liveness = (Clause(Iff(btor, rack), text="the receiver answers"),)
    sys_init = tuple(Clause(Not(x)) for x in ack + [btor, enq, deq]) + (Clause(Compare("turn", "==", 0)),)
    rising = [conj((Not(ack[i]), ack_next[i])) for i in range(n)]
    sys_safety = tuple(
        Clause(_implies(Not(req[i]), Not(ack_next[i])), text=f"ack {i} only on request") for i in range(n)) + tuple(
        Clause(_implies(conj((req[i], ack[i])), ack_next[i]), text=f"ack {i} held while requested")
        for i in range(n)) + tuple(
        Clause(Not(conj((ack_next[i], ack_next[k]))), text=f"acks {i}, {k} exclusive")
        for i in range(n) for k in range(i + 1, n)) + tuple(
        Clause(_implies(rising[i], Compare("turn", "==", i)), text=f"ack {i} on its turn") for i in range(n)) + tuple(
        Clause(_implies(conj((Compare("turn", "==", i), disj((Not(req[i]), ack[i])))),
                        Compare("turn", "==", (i + 1) % n, True)), text=f"turn passes from {i}") for i in range(n)) + tuple(
        Clause(_implies(conj((Compare("turn", "==", i), req[i], Not(ack[i]))), Compare("turn", "==", i, True)),
               text=f"turn waits at {i}") for i in range(n)) + (
        Clause(Iff(enq_next, disj(rising)), text="enqueue exactly on a new ack"),
        Clause(_implies(full, Not(disj(rising))), text="no ack into a full FIFO"),
        Clause(Iff(deq_next, conj((btor, Not(btor_next)))), text="dequeue when a handshake ends"),
        Clause(_implies(conj((btor, Not(rack))), btor_next), text="request held until acked"),
        Clause(_implies(rack, Not(btor_next)), text="request dropped after the ack"),
        Clause(_implies(conj((Not(btor), empty)), Not(btor_next)), text="nothing to send from an empty FIFO"),
    )
    sys_liveness = tuple(Clause(Iff(req[i], ack[i]), text=f"serve sender {i}") for i in range(n)) + (
        Clause(disj((empty, btor)), text="pass data on"),)
    spec = GR1Spec(variables, env_init=env_init, sys_init=sys_init, env_safety=env_safety, sys_safety=sys_safety,
                   env_liveness=env_liveness, sys_liveness=sys_liveness, name=f"genbuf_{n}")
    return Instance(spec)


FAMILY = Family(genbuf, sizes=(8, 12, 16, 20, 24), quick_sizes=(2, 3))
