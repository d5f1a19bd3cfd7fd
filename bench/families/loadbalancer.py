"""The load balancer of Ehlers (Symbolic Bounded Synthesis, CAV 2010; SYNTCOMP's "Load Balancing"): n clients, 3 servers.

Held out: the solver's knobs are tuned on the other families of this package,
never on this one (docs/synthesis.md, Benchmarks).

In Ehlers' spec clients raise ``request_i``, the balancer answers with grants
that exclude each other, grants only a requesting client and only while the
server is ``idle`` (an input), a server given nothing stays idle, a granted
client lowers its request while the server works, the server is idle
infinitely often (the fairness assumption), and no client waits forever
(``!FG (request_i & !grant_i)``). This is its GR(1) core with several servers:
each server ``j`` has its own ``idle_j`` input and its own grant, the integer
output ``assign_j`` (0 nothing, i + 1 client i's job), so that a server takes
at most one job at a time by its encoding and the mutual exclusion left to
state is that no job goes to two servers. The until of Ehlers' second
assumption becomes its next-step part: a granted client has lowered its
request and the server is busy in the next step; a request not yet granted is
held (so "no client waits forever" reads ``GF (!request_i | granted_i)``).

The family grows in clients with three servers: with n servers and n + 1
clients slugs' time jumps from 3 s (n = 5) to over a minute (n = 6).
"""

from __future__ import annotations

from semplan.logic.expr import Compare, Expr, Implies, Not, Var, conj, disj
from semplan.logic.gr1 import Clause, GR1Spec, IntDomain, Variable

from . import Family, Instance


def loadbalancer(n: int, servers_count: int = 3) -> Instance:
    servers, clients = range(servers_count), range(n)
    request = [Var(f"request{i}") for i in clients]
    request_next = [Var(f"request{i}", True) for i in clients]
    idle = [Var(f"idle{j}") for j in servers]
    idle_next = [Var(f"idle{j}", True) for j in servers]

    def assigned(j: int, i: int, primed: bool = False) -> Expr:
        """Server j takes client i's job (i = -1: server j takes nothing)."""
        return Compare(f"assign{j}", "==", i + 1, primed)

    def granted(i: int) -> Expr:
        return disj(assigned(j, i) for j in servers)

    variables = (tuple(Variable(f"request{i}", "env") for i in clients)
                 + tuple(Variable(f"idle{j}", "env") for j in servers)
                 + tuple(Variable(f"assign{j}", "sys", IntDomain(0, n)) for j in servers))
    env_init = tuple(Clause(Not(r)) for r in request) + tuple(Clause(x) for x in idle)
    env_safety = tuple(
        Clause(Implies(conj((idle[j], assigned(j, -1))), idle_next[j]), text=f"server {j} given nothing stays idle")
        for j in servers) + tuple(
        Clause(Implies(Not(assigned(j, -1)), Not(idle_next[j])), text=f"server {j} busy after a grant")
        for j in servers) + tuple(
        Clause(Implies(granted(i), Not(request_next[i])), text=f"client {i} lowers its request once granted")
        for i in clients) + tuple(
        Clause(Implies(conj((request[i], Not(granted(i)))), request_next[i]), text=f"client {i} holds its request")
        for i in clients)
    env_liveness = tuple(Clause(x, text=f"server {j} finishes its jobs") for j, x in enumerate(idle))
    sys_init = tuple(Clause(assigned(j, -1)) for j in servers)
    sys_safety = tuple(
        Clause(Implies(assigned(j, i, True), request_next[i]), text=f"server {j} takes client {i} only on request")
        for j in servers for i in clients) + tuple(
        Clause(Implies(Not(assigned(j, -1, True)), idle_next[j]), text=f"server {j} takes jobs only when idle")
        for j in servers) + tuple(
        Clause(Not(conj((assigned(j, i, True), assigned(k, i, True)))),
               text=f"client {i}'s job not to both servers {j} and {k}")
        for i in clients for j in servers for k in servers if j < k)
    sys_liveness = tuple(Clause(disj((Not(request[i]), granted(i))), text=f"client {i} never waits forever")
                         for i in clients)
    name = f"loadbalancer_{n}" if servers_count == 3 else f"loadbalancer_{n}_{servers_count}"
    spec = GR1Spec(variables, env_init=env_init, sys_init=sys_init, env_safety=env_safety, sys_safety=sys_safety,
                   env_liveness=env_liveness, sys_liveness=sys_liveness, name=name)
    return Instance(spec)


FAMILY = Family(loadbalancer, sizes=(10, 12, 14, 16, 17), quick_sizes=(2, 4))
