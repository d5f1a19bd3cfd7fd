"""An independent check that an explicit controller implements a GR(1) spec.

Nothing here comes from the synthesizer: formulas are evaluated explicitly on
the controller's decoded values with :func:`semplan.logic.expr.evaluate`. Only
where listing assignments by brute force would blow up (many input values) are
they listed from BDDs of the verifier's own, built from the bit-blasted spec,
and every assignment found that way is re-checked explicitly.

The checks, in order (a later one is skipped when an earlier one leaves the
controller unreadable):

* domains: every state assigns every output a value of its domain (inputs
  it leaves out are free), every transition's cube gives inputs values of
  their domains and agrees with the state it goes to, which exists; the
  checks below run on the concrete form of a grouped machine (a state per
  input valuation, :meth:`ExplicitController.concrete`), where overlapping
  cubes are one input with two successors;
* initial states: under the default semantics, for every input valuation the
  environment may start with there is an initial state with those inputs that
  satisfies both initial conditions; under the robotics semantics every state
  both initial conditions allow is an initial state;
* environment moves: from every reachable state, every next input the
  environment's safety assumptions allow has exactly one successor, and no
  successor answers an input they rule out;
* system safety: initial states satisfy the system's initial guarantees and no
  transition breaks a safety guarantee;
* system goals: no run that satisfies every environment liveness assumption
  misses a system goal forever. Liveness formulas may mention the next state,
  so they label transitions; a violation is a strongly connected set of
  transitions, none reaching goal ``i``, that contains a transition for every
  environment liveness assumption.
"""

from __future__ import annotations

import itertools
import math
from collections import defaultdict
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field

import networkx as nx

from semplan.errors import Diagnostic, SemplanError
from semplan.logic.bitblast import bitblast, ordered_code
from semplan.logic.expr import And, Const, Expr, Iff, Implies, Not, Or, Value, Var, Xor, children, evaluate, variables_of
from semplan.logic.gr1 import Clause, EnumDomain, GR1Spec, IntDomain, Variable, in_domain
from semplan.synthesis.controller import ControllerState, ExplicitController, describe_state, domain_values

#: list assignments by brute force when there are at most this many candidates, else from BDDs
EXPLICIT_LIMIT = 4096
#: failures reported per check; the checks table still counts them all
MAX_REPORTED = 5

PART_WORDS = {
    "env_init": "initial assumption",
    "sys_init": "initial guarantee",
    "env_safety": "safety assumption",
    "sys_safety": "safety guarantee",
    "env_liveness": "liveness assumption",
    "sys_liveness": "goal",
}


@dataclass
class Check:
    name: str
    ok: bool
    detail: str


@dataclass
class VerificationReport:
    checks: list[Check] = field(default_factory=list)
    #: what is wrong, in the spec's words, first failure first
    failures: list[str] = field(default_factory=list)
    stats: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.checks)

    def to_json(self) -> dict:
        return {
            "ok": self.ok,
            "checks": [{"name": c.name, "ok": c.ok, "detail": c.detail} for c in self.checks],
            "failures": list(self.failures),
            "stats": dict(self.stats),
        }


def clause_words(part: str, index: int, clause: Clause) -> str:
    """A clause as the user knows it: its text and where it was written."""
    text = f'"{clause.text}"' if clause.text else f"#{index + 1}"
    where = f" ({clause.origin})" if clause.origin else ""
    return f"{PART_WORDS[part]} {text}{where}"


class _Truth:
    """Truth of a formula by :func:`evaluate`, memoized on the values the formula mentions:
    transitions that agree on those values agree on the formula, and most transitions do."""

    def __init__(self, spec: GR1Spec):
        self.order = {v.name: {x: i for i, x in enumerate(v.domain.values)}
                      for v in spec.variables if isinstance(v.domain, EnumDomain)}
        self._mentions: dict[int, list[tuple[str, bool]]] = {}
        self._memo: dict[int, dict[tuple, bool]] = {}

    def __call__(self, formula: Expr, current: Mapping[str, Value], nxt: Mapping[str, Value] | None = None) -> bool:
        key_of = id(formula)
        mentions = self._mentions.get(key_of)
        if mentions is None:
            mentions = self._mentions[key_of] = sorted(variables_of(formula))
            self._memo[key_of] = {}
        key = tuple((nxt if primed else current)[name] for name, primed in mentions)
        memo = self._memo[key_of]
        if key not in memo:
            memo[key] = evaluate(formula, current, nxt, self.order)
        return memo[key]


class _Assignments:
    """Lists the assignments that satisfy some clauses: by brute force over domain values when
    there are few candidates, otherwise from BDDs of the bit-blasted spec (re-checked explicitly)."""

    def __init__(self, spec: GR1Spec, truth: _Truth):
        self.spec = spec
        self.truth = truth
        self._bdd = None
        self._relations: dict[tuple, object] = {}

    def satisfying(
        self,
        part: str | tuple[str, ...],
        free: list[Variable],
        nxt: bool = False,
        current: Mapping[str, Value] | None = None,
        hidden: list[Variable] = (),
    ) -> Iterator[dict[str, Value]]:
        """Values of ``free`` (in the next state when ``nxt``) for which some values of
        ``hidden`` satisfy every clause of ``part``, given the ``current`` state."""
        parts = (part,) if isinstance(part, str) else part
        candidates = math.prod(len(domain_values(v)) for v in [*free, *hidden])
        finder = self._explicit if candidates <= EXPLICIT_LIMIT else self._symbolic
        return finder(parts, free, nxt, current or {}, hidden)

    def holds(self, clauses, values, hidden_values, nxt, current) -> bool:
        state = {**values, **hidden_values}
        if nxt:
            return all(self.truth(f, current, state) for f in clauses)
        return all(self.truth(f, state) for f in clauses)

    def _explicit(self, parts, free, nxt, current, hidden):
        clauses = [c.formula for p in parts for c in self.spec.part(p)]
        hidden_choices = [dict(zip([v.name for v in hidden], combo))
                          for combo in itertools.product(*(domain_values(v) for v in hidden))]
        for combo in itertools.product(*(domain_values(v) for v in free)):
            values = dict(zip([v.name for v in free], combo))
            if any(self.holds(clauses, values, h, nxt, current) for h in hidden_choices):
                yield values

    # -- the BDD path ------------------------------------------------------------------

    def _setup(self):
        from dd import cudd

        blasted, encoding = bitblast(self.spec)
        bdd = cudd.BDD()
        bits = [v.name for v in blasted.variables]
        bdd.declare(*bits, *(b + "'" for b in bits))
        self._bdd, self._blasted, self._encoding = bdd, blasted, encoding

    def _to_bdd(self, e: Expr):
        return formula_to_bdd(self._bdd, e)

    def _relation(self, parts: tuple[str, ...], ranged: tuple[str, ...], nxt: bool):
        """The conjunction of the bit-blasted parts, with the ``ranged`` variables kept in their domains."""
        key = (parts, ranged, nxt)
        if key not in self._relations:
            relation = self._bdd.true
            for p in parts:
                for clause in self._blasted.part(p):
                    relation &= self._to_bdd(clause.formula)
            for name in ranged:
                if name in self._encoding.fields:
                    field = self._encoding.fields[name]
                    relation &= self._to_bdd(ordered_code([Var(b, nxt) for b in field.bits], field.size - 1, "<="))
            self._relations[key] = relation
        return self._relations[key]

    def _symbolic(self, parts, free, nxt, current, hidden):
        if self._bdd is None:
            self._setup()
        bdd, encoding = self._bdd, self._encoding
        suffix = "'" if nxt else ""
        relation = self._relation(parts, tuple(v.name for v in [*free, *hidden]), nxt)
        if current:
            relation = bdd.let(encoding.encode(current), relation)
        hidden_bits = {b + suffix for v in hidden for b in encoding.bits(v.name)}
        if hidden_bits:
            relation = bdd.exist(hidden_bits, relation)
        free_bits = {b + suffix for v in free for b in encoding.bits(v.name)}
        clauses = [c.formula for p in parts for c in self.spec.part(p)]
        for picked in bdd.pick_iter(relation, care_vars=free_bits):
            values = encoding.decode({k[: len(k) - len(suffix)]: val for k, val in picked.items()})
            # the explicit semantics has the last word (with hidden variables there is no witness to
            # re-check); a disagreement is a bug in bit-blasting
            if not hidden and not self.holds(clauses, values, {}, nxt, current):
                raise RuntimeError(f"bit-blasted {'/'.join(parts)} allows {values}, the spec does not")
            yield values


def formula_to_bdd(bdd, e: Expr):
    """The BDD of a bit-blasted formula, by the verifier's own walk (next values are ``name'``)."""
    memo: dict[int, object] = {}
    stack: list[tuple[Expr, bool]] = [(e, False)]
    while stack:
        node, expanded = stack.pop()
        if id(node) in memo:
            continue
        if isinstance(node, Const):
            memo[id(node)] = bdd.true if node.value else bdd.false
        elif isinstance(node, Var):
            memo[id(node)] = bdd.var(node.name + ("'" if node.primed else ""))
        elif not expanded:
            stack.append((node, True))
            stack.extend((c, False) for c in children(node) if id(c) not in memo)
        else:
            args = [memo[id(c)] for c in children(node)]
            if isinstance(node, Not):
                memo[id(node)] = ~args[0]
            elif isinstance(node, And):
                memo[id(node)] = _fold(bdd, args, "and", bdd.true)
            elif isinstance(node, Or):
                memo[id(node)] = _fold(bdd, args, "or", bdd.false)
            elif isinstance(node, Implies):
                memo[id(node)] = ~args[0] | args[1]
            elif isinstance(node, Iff):
                memo[id(node)] = ~bdd.apply("xor", args[0], args[1])
            elif isinstance(node, Xor):
                memo[id(node)] = bdd.apply("xor", args[0], args[1])
            else:
                raise TypeError(f"unexpected node {type(node).__name__} after bit-blasting")
    return memo[id(e)]


def _fold(bdd, args, op, unit):
    result = unit
    for a in args:
        result = bdd.apply(op, result, a)
    return result


class _Verifier:
    def __init__(self, spec: GR1Spec, controller: ExplicitController, semantics: str):
        self.spec = spec
        self.controller = controller
        self.semantics = semantics
        self.report = VerificationReport()
        self.truth = _Truth(spec)
        self.assignments = _Assignments(spec, self.truth)
        self.inputs = list(spec.inputs)
        self.by_id = {s.id: s for s in controller.states}

    # -- wording -----------------------------------------------------------------------

    def words(self, state: ControllerState) -> str:
        described = describe_state(self.spec, state.values)
        return f"state {self.name(state.id)} [{', '.join(described) or 'nothing on'}]"

    def name(self, state_id: int) -> int:
        """The id a state has in the controller as given (a state of the concrete form stands for one of them)."""
        return self.controller.origin.get(state_id, state_id)

    def input_words(self, values: Mapping[str, Value]) -> str:
        inputs = {v.name: values[v.name] for v in self.inputs}
        described = describe_state(GR1Spec(tuple(self.inputs)), inputs)
        return "[" + (", ".join(described) or "no input on") + "]"

    def input_key(self, values: Mapping[str, Value]) -> tuple:
        return tuple(values[v.name] for v in self.inputs)

    def finish(self, name: str, failures: list[str], detail: str) -> bool:
        ok = not failures
        shown = failures[:MAX_REPORTED]
        if len(failures) > MAX_REPORTED:
            shown.append(f"... and {len(failures) - MAX_REPORTED} more {name} failures")
        self.report.failures.extend(shown)
        count = f"{len(failures)} failure{'s' if len(failures) != 1 else ''}"
        self.report.checks.append(Check(name, ok, detail if ok else f"{count}; {detail}"))
        return ok

    # -- the checks --------------------------------------------------------------------

    def run(self) -> VerificationReport:
        self.require_gr1()
        if not self.check_domains():
            for name in ("initial states", "environment moves", "system safety", "system goals"):
                self.report.checks.append(Check(name, False, "skipped: the states do not assign every variable"))
            return self.report
        # the checks below read every state's values in full: a state per input valuation a grouped state stands for
        self.controller = self.controller.concrete()
        self.by_id = {s.id: s for s in self.controller.states}
        self.check_initial()
        edges = self.check_moves()
        self.check_safety(edges)
        self.check_goals(edges)
        return self.report

    def require_gr1(self) -> None:
        """Refuse what is not GR(1): next values in initial conditions, assumptions about the robot's next move."""
        sys_names = {v.name for v in self.spec.outputs}
        for part in ("env_init", "sys_init", "env_safety"):
            for index, clause in enumerate(self.spec.part(part)):
                for name, primed in variables_of(clause.formula):
                    if primed and (part != "env_safety" or name in sys_names):
                        raise SemplanError(Diagnostic(
                            f"the {clause_words(part, index, clause)} mentions the next value of {name}, "
                            "which GR(1) does not allow there; the controller cannot be verified against it",
                            clause.origin,
                        ))

    def check_domains(self) -> bool:
        """Every state assigns every output (and only inputs besides: those it leaves out are free) a value of its
        domain; every transition's cube gives inputs values of their domains and goes to an existing state."""
        failures = []
        known = {v.name for v in self.spec.variables}
        inputs = {v.name: v for v in self.spec.inputs}
        goals = max(1, len(self.spec.part("sys_liveness")))  # a spec without goals still pursues goal 0
        for s in self.controller.states:
            if not 0 <= s.goal < goals:
                failures.append(f"state {s.id} pursues goal {s.goal}, but the spec has goals 0..{goals - 1}")
            for v in self.spec.variables:
                if v.name not in s.values:
                    if v.owner != "env":
                        failures.append(f"state {s.id} does not assign {v.name}")
                elif not in_domain(v, s.values[v.name]):
                    failures.append(f"state {s.id} gives {v.name} the value {s.values[v.name]!r}, "
                                    f"outside its domain ({', '.join(map(str, domain_values(v)))})")
            extra = sorted(set(s.values) - known)
            if extra:
                failures.append(f"state {s.id} assigns {', '.join(extra)}, which the spec does not declare")
            for t in self.controller.transitions.get(s.id, ()):
                if t.target not in self.by_id:
                    failures.append(f"state {s.id} lists successor {t.target}, which does not exist")
                odd = next((k for k, value in t.inputs.items() if k in inputs and not in_domain(inputs[k], value)), None)
                if odd is not None:
                    failures.append(f"state {s.id} has a transition on {odd}={t.inputs[odd]!r}, outside the domain of "
                                    f"{odd} ({', '.join(map(str, domain_values(inputs[odd])))})")
        failures += self.controller.transition_problems()
        for i in self.controller.initial_ids:
            if i not in self.by_id:
                failures.append(f"initial state {i} does not exist")
        return self.finish("domains", failures, f"{len(self.controller.states)} states")

    def initial_states(self) -> list[ControllerState]:
        return [self.by_id[i] for i in self.controller.initial_ids]

    def check_initial(self) -> None:
        failures = []
        initial = self.initial_states()
        for s in initial:
            for part in ("env_init",) + (("sys_init",) if self.semantics == "robotics" else ()):
                broken = self.broken(part, s.values)
                if broken:
                    failures.append(f"initial {self.words(s)} breaks the {broken}")
        if self.semantics == "robotics":
            present = {tuple(s.values[v.name] for v in self.spec.variables) for s in initial}
            allowed = list(self.assignments.satisfying(("env_init", "sys_init"), list(self.spec.variables)))
            for values in allowed:
                if tuple(values[v.name] for v in self.spec.variables) not in present:
                    words = ", ".join(describe_state(self.spec, values)) or "nothing on"
                    failures.append(f"no initial state for [{words}], which both initial conditions allow "
                                    "(robotics semantics: the robot may start in any such state)")
            detail = f"{len(allowed)} allowed starting states, robotics semantics"
        else:
            mentioned = {name for c in self.spec.env_init for name, _ in variables_of(c.formula)}
            hidden = [v for v in self.spec.outputs if v.name in mentioned]
            starts: dict[tuple, list[ControllerState]] = defaultdict(list)
            for s in initial:
                starts[self.input_key(s.values)].append(s)
            allowed = list(self.assignments.satisfying("env_init", self.inputs, hidden=hidden))
            for values in allowed:
                candidates = starts.get(self.input_key(values), [])
                good = [s for s in candidates if not self.broken("env_init", s.values) and not self.broken("sys_init", s.values)]
                if not good:
                    why = "" if not candidates else " (the initial states with these inputs break the initial conditions)"
                    failures.append(f"no initial state for the initial inputs {self.input_words(values)}{why}")
            detail = f"{len(allowed)} allowed initial inputs, default semantics"
        self.finish("initial states", failures, detail)

    def broken(self, part: str, current: Mapping[str, Value], nxt: Mapping[str, Value] | None = None) -> str | None:
        """The first clause of ``part`` the state (or transition) breaks, in words; None if none."""
        for index, clause in enumerate(self.spec.part(part)):
            if not self.truth(clause.formula, current, nxt):
                return clause_words(part, index, clause)
        return None

    def explore(self) -> list[ControllerState]:
        """The states reachable through moves the environment may make; records those moves per state."""
        seen = set(self.controller.initial_ids)
        queue = list(self.controller.initial_ids)
        self.allowed_moves: dict[int, list[dict]] = {}
        for sid in queue:
            s = self.by_id[sid]
            moves = list(self.assignments.satisfying("env_safety", self.inputs, nxt=True, current=s.values))
            self.allowed_moves[sid] = moves
            allowed_keys = {self.input_key(m) for m in moves}
            for t in self.controller.successors.get(sid, ()):
                if t not in seen and self.input_key(self.by_id[t].values) in allowed_keys:
                    seen.add(t)
                    queue.append(t)
        return [self.by_id[i] for i in queue]

    def check_moves(self) -> list[tuple[ControllerState, ControllerState]]:
        """Check the successors; return the transitions the environment's assumptions allow."""
        failures = []
        edges = []
        states = self.explore()
        for s in states:
            answers: dict[tuple, list[ControllerState]] = defaultdict(list)
            for t in self.controller.successors.get(s.id, ()):
                answers[self.input_key(self.by_id[t].values)].append(self.by_id[t])
            allowed = {self.input_key(m): m for m in self.allowed_moves[s.id]}
            for key, move in allowed.items():
                found = answers.get(key, [])
                if not found:
                    failures.append(f"from {self.words(s)} the controller has no successor for the inputs "
                                    f"{self.input_words(move)}, which the environment's assumptions allow")
                if len(found) > 1:
                    ids = ", ".join(str(self.name(t.id)) for t in found)
                    failures.append(f"from {self.words(s)} the inputs {self.input_words(move)} have "
                                    f"{len(found)} successors ({ids}); a controller answers each input once")
                edges.extend((s, t) for t in found)
            for key, found in answers.items():
                if key not in allowed:
                    failures.append(f"from {self.words(s)} successor {self.name(found[0].id)} answers the inputs "
                                    f"{self.input_words(found[0].values)}, which the environment's assumptions rule out")
        self.report.stats.update(states=len(self.controller.states), reachable=len(states), transitions=len(edges))
        self.finish("environment moves", failures, f"{len(states)} reachable states, {len(edges)} transitions")
        return edges

    def check_safety(self, edges) -> None:
        failures = []
        for s in self.initial_states():
            broken = self.broken("sys_init", s.values)
            if broken and self.semantics != "robotics":  # robotics: reported with the initial states
                failures.append(f"initial {self.words(s)} breaks the {broken}")
        for s, t in edges:
            broken = self.broken("sys_safety", s.values, t.values)
            if broken:
                failures.append(f"the transition from {self.words(s)} to {self.words(t)} breaks the {broken}")
        self.finish("system safety", failures, f"{len(edges)} transitions")

    def check_goals(self, edges) -> None:
        failures = []
        goals, assumptions = self.spec.sys_liveness, self.spec.env_liveness
        graph = nx.DiGraph()
        graph.add_nodes_from(s.id for s in self.reachable_states(edges))
        labels: dict[tuple[int, int], tuple[frozenset, frozenset]] = {}
        for s, t in edges:
            met = frozenset(j for j, c in enumerate(assumptions) if self.truth(c.formula, s.values, t.values))
            reached = frozenset(i for i, c in enumerate(goals) if self.truth(c.formula, s.values, t.values))
            labels[(s.id, t.id)] = (met, reached)
            graph.add_edge(s.id, t.id)
        for i, goal in enumerate(goals):
            avoiding = nx.DiGraph()
            avoiding.add_nodes_from(graph)
            avoiding.add_edges_from(e for e in graph.edges if i not in labels[e][1])
            for component in nx.strongly_connected_components(avoiding):
                inner = avoiding.subgraph(component)
                if inner.number_of_edges() == 0:
                    continue
                witnesses = {}
                for e in inner.edges:
                    for j in labels[e][0]:
                        witnesses.setdefault(j, e)
                if len(witnesses) == len(assumptions):
                    failures.append(self.describe_violation(graph, inner, witnesses, clause_words("sys_liveness", i, goal)))
                    break
        self.finish("system goals", failures, f"{len(goals)} goals, {len(assumptions)} liveness assumptions")

    def reachable_states(self, edges):
        ids = dict.fromkeys(self.controller.initial_ids)
        for s, t in edges:
            ids.setdefault(s.id)
            ids.setdefault(t.id)
        return [self.by_id[i] for i in ids]

    def describe_violation(self, graph, inner, witnesses, goal_words) -> str:
        """A lasso: a path from an initial state into the component, and a cycle through every witness edge."""
        start = next(iter(witnesses.values()))[0] if witnesses else next(iter(inner.edges))[0]
        cycle = [start]
        for u, v in (list(witnesses.values()) or [next(iter(inner.edges))]):
            cycle.extend(nx.shortest_path(inner, cycle[-1], u)[1:])
            cycle.append(v)
        cycle.extend(nx.shortest_path(inner, cycle[-1], start)[1:])
        sources = [i for i in self.controller.initial_ids if i in graph]
        _, prefix = nx.multi_source_dijkstra(graph, sources, start)
        loop = " -> ".join(str(self.name(i)) for i in cycle)
        seen = list(dict.fromkeys(cycle))
        shown = "; ".join(self.words(self.by_id[i]) for i in seen[:4]) + ("; ..." if len(seen) > 4 else "")
        fair = "every environment liveness assumption holds on it" if witnesses else "the environment has no liveness assumptions"
        entry = (f"starting at initial state {self.name(start)}" if len(prefix) == 1
                 else f"reached from initial state {self.name(prefix[0])} via {' -> '.join(str(self.name(i)) for i in prefix)}")
        return f"the {goal_words} is never reached on the cycle {loop} ({fair}), {entry}: {shown}"


def verify(spec: GR1Spec, controller: ExplicitController, semantics: str | None = None) -> VerificationReport:
    """Check ``controller`` against ``spec`` (see the module doc for what is checked)."""
    semantics = semantics or controller.semantics
    if semantics not in ("default", "robotics"):
        raise SemplanError(f"unknown initial-condition semantics {semantics!r} (use default or robotics)")
    report = _Verifier(spec, controller, semantics).run()
    report.stats["semantics"] = semantics
    return report
