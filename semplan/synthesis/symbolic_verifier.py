"""The independent verifier on BDDs: any controller, symbolic or explicit, checked by fixpoints.

A controller becomes a transition system over *memory* bits ``m`` (the goal
counter of a symbolic controller, the state number of an explicit one) and the
spec's bits ``s``: ``init(m, s)`` and ``trans(m, s, m', s')``. The spec's
clauses are translated here, from the bit-blasted spec, by the verifier's own
formula walk (:func:`semplan.verifier.formula_to_bdd`); nothing of the
synthesizer's encoding, fixpoints or strategy decides anything. With
``E = env_safety``, the checks are

* initial states: every start satisfies the initial assumption; under the
  default semantics every initial input the assumption allows has a start
  that satisfies both initial conditions, under the robotics semantics every
  state they allow is a start;
* environment moves: from every reachable state, every next input ``E``
  allows has a successor (and, for explicit machines, exactly one, and no
  successor answers an input ``E`` rules out);
* system safety: starts satisfy the initial guarantee, reachable transitions
  under ``E`` the safety guarantees;
* system goals: for each goal ``k``, no reachable fair cycle avoids it: the
  Emerson-Lei fixpoint ``nu Z. /\\_i mu Y. pre(T_k /\\ Z' /\\ (J^e_i \\/ Y'))``
  over the reachable transitions ``T_k`` that miss goal ``k`` is empty;
* re-entry (``.ctrl`` files): the winning region, where a run re-enters the
  strategy after a failed move, holds the starts, and from each of its
  states, pursuing any goal, every next input ``E`` allows has a move, which
  keeps the safety guarantees and stays in the region (that the goals are
  met again from all of it is not checked: see :meth:`_Checker.check_reentry`).

Reachable means: from a start the environment's initial assumption allows,
along transitions whose inputs ``E`` allows.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass

from semplan.errors import SemplanError
from semplan.logic.bitblast import bitblast
from semplan.logic.gr1 import GR1Spec
from semplan.synthesis.controller import ExplicitController, describe_state
from semplan.synthesis.encoding import _bdd_module
from semplan.synthesis.order import declared_order
from semplan.synthesis.verifier import Check, VerificationReport, _Verifier, clause_words, formula_to_bdd

and_exists = _bdd_module.and_exists
MEMORY = "@m"  # memory bit names: @m0, @m1, ... (no spec name starts with @)


def primed(name: str) -> str:
    return name + "'"


@dataclass
class ControllerSystem:
    """A controller as BDDs in the verifier's manager."""

    bdd: object
    memory: list[str]
    init: object
    trans: object
    #: "symbolic", "explicit" or "slugs": which extra checks apply
    kind: str
    #: explicit machines: the controller they came from
    explicit: ExplicitController | None = None
    #: notes for the report (e.g. a controller made for other rules)
    notes: tuple[str, ...] = ()
    #: a ``.ctrl``'s winning region, pursuing any goal: where a run may re-enter the controller after a failed move
    reentry: object | None = None
    #: a ``.ctrl``'s safe moves, which a run's goal scheduler may take besides the strategy's (docs/synthesis.md)
    safe: object | None = None
    #: explicit machines: a transition's cube of next inputs as a BDD (memoized)
    cube: object | None = None

    def memory_value(self, bits: Mapping[str, bool]) -> int:
        return sum(1 << i for i, b in enumerate(self.memory) if bits.get(b))


def memory_bits(bdd, count: int) -> list[str]:
    """Enough fresh bits for ``count`` memory values, declared with their primed copies."""
    names = [f"{MEMORY}{i}" for i in range(max(1, (count - 1).bit_length()))]
    for n in names:
        if n not in bdd.vars:
            bdd.declare(n, primed(n))
    return names


def memory_on_top(bdd, names: list[str]) -> None:
    """Move the memory bits above every other bit: a controller branches on its memory first."""
    top = [m for b in names for m in (b, primed(b))]
    rest = sorted((v for v in bdd.vars if v not in top), key=bdd.level_of_var)
    bdd.reorder({v: level for level, v in enumerate(top + rest)})


def memory_cube(bdd, names: list[str], value: int, next_state: bool = False):
    return bdd.cube({(primed(n) if next_state else n): bool(value >> i & 1) for i, n in enumerate(names)})


def _disjoin(bdd, items: list):
    """OR of many BDDs, pairwise, so intermediate results stay small."""
    return _pairwise(list(items) or [bdd.false], lambda u, v: u | v)


def _pairwise(items: list, combine):
    """``combine`` folded over nonempty ``items`` as a balanced tree, so intermediate results stay small."""
    while len(items) > 1:
        items = [combine(items[i], items[i + 1]) if i + 1 < len(items) else items[i] for i in range(0, len(items), 2)]
    return items[0]


# -- building the system ------------------------------------------------------------------------


def explicit_system(spec: GR1Spec, controller: ExplicitController, kind: str = "explicit", bdd=None,
                    initial_from_spec: bool = False) -> ControllerSystem:
    """An explicit machine as BDDs, built in one pass over its transitions.

    ``val(m, s)`` says which values state ``m`` has (the inputs it leaves open
    are free), and each transition adds ``m /\\ cube(i') /\\ m' /\\ val(m', s')``:
    the next inputs of its cube, the state it goes to and that state's values.
    A cube that gives an input another value than its target holds adds
    nothing, and the checks find the inputs it leaves unanswered.
    ``initial_from_spec`` (slugs' files, which mark no start): every state
    is a candidate; the checker keeps those the initial conditions allow.
    """
    _, encoding = bitblast(spec)
    bdd = bdd or _bdd_module.BDD()
    number = {s.id: k for k, s in enumerate(controller.states)}
    memory = memory_bits(bdd, len(controller.states))
    for v in spec.variables:
        for b in encoding.bits(v.name):
            if b not in bdd.vars:
                bdd.declare(b, primed(b))
    # the state number on top orders the machine well; sifting its many small pieces costs more than it saves
    bdd.configure(reordering=False)
    now = [memory_cube(bdd, memory, k) & bdd.cube(encoding.encode(s.values)) for k, s in enumerate(controller.states)]
    arriving = [memory_cube(bdd, memory, k, True) & bdd.cube({primed(b): v for b, v in encoding.encode(s.values).items()})
                for k, s in enumerate(controller.states)]
    cubes: dict[tuple, object] = {}

    def cube(inputs) -> object:
        key = tuple(sorted(inputs.items()))
        if key not in cubes:
            cubes[key] = bdd.cube({primed(b): v for b, v in encoding.encode(inputs).items()})
        return cubes[key]

    steps = [now[number[s.id]] & _disjoin(bdd, [cube(t.inputs) & arriving[number[t.target]]
                                                for t in controller.transitions.get(s.id, ()) if t.target in number])
             for s in controller.states]
    trans = _disjoin(bdd, steps)
    if initial_from_spec:
        init = _disjoin(bdd, now)
    else:
        init = _disjoin(bdd, [now[number[i]] for i in controller.initial_ids if i in number])
    return ControllerSystem(bdd, memory, init, trans, kind, controller, cube=cube)


def symbolic_roots(data: dict, spec: GR1Spec, bdd, source: str) -> dict:
    """The BDDs of a ``.ctrl`` document in the verifier's manager, with the goal count and notes."""
    from semplan.synthesis.ctrl_file import load_roots, spec_digest

    roots, count = load_roots(data, spec, bdd, source)
    notes = ()
    if data.get("spec_sha256") != spec_digest(spec):
        notes = (f"{source} was synthesized for other rules than these (the spec's digest differs)",)
    return {"roots": roots, "count": count, "notes": notes}


def symbolic_system(loaded: dict, spec: GR1Spec, bdd) -> ControllerSystem:
    """A ``.ctrl`` controller as a system; the memory is the goal counter, updated as the format says."""
    roots, count = loaded["roots"], loaded["count"]
    memory = memory_bits(bdd, count)
    pieces = []
    for j in range(count):
        rest = roots[f"relation/{j}"]
        here = memory_cube(bdd, memory, j)
        for d in range(count):  # the counter moves past every goal the step meets
            k = (j + d) % count
            goal = roots[f"goal/{k}"]
            pieces.append(here & rest & ~goal & memory_cube(bdd, memory, k, True))
            rest &= goal
        pieces.append(here & rest & memory_cube(bdd, memory, j, True))
    goals = _disjoin(bdd, [memory_cube(bdd, memory, j) for j in range(count)])
    return ControllerSystem(bdd, memory, memory_cube(bdd, memory, 0) & roots["initial"], _disjoin(bdd, pieces),
                            "symbolic", notes=loaded["notes"], reentry=goals & roots["winning"],
                            safe=roots["winning"] & roots["safe"])


# -- the checks ---------------------------------------------------------------------------------


class _Checker:
    """The spec's clauses as BDDs in one manager, and the checks of a controller system built in it after them."""

    def __init__(self, spec: GR1Spec, bdd, semantics: str):
        self.spec, self.semantics = spec, semantics
        self.report = VerificationReport()
        self.bdd = bdd
        self.blasted, self.encoding = blasted, _ = bitblast(spec)
        order = declared_order(blasted)
        for name in order or [v.name for v in blasted.variables]:
            if name not in bdd.vars:
                bdd.declare(name, primed(name))
        if order is not None:  # a good static order: sifting while the clauses are conjoined costs more than it saves
            bdd.configure(reordering=False)
        self.inputs = [v.name for v in blasted.variables if v.owner == "env"]
        self.outputs = [v.name for v in blasted.variables if v.owner == "sys"]

        def part(name: str) -> list:
            return [formula_to_bdd(bdd, c.formula) for c in blasted.part(name)]

        self.clauses = {name: part(name) for name in
                        ("env_init", "sys_init", "env_safety", "sys_safety", "env_liveness", "sys_liveness")}
        self.env_init = self.conjoin("env_init")
        self.sys_init = self.conjoin("sys_init")
        self.env_trans = self.conjoin("env_safety")
        self.sys_trans = self.conjoin("sys_safety")

    def conjoin(self, part: str):
        return _pairwise(list(self.clauses[part]) or [self.bdd.true], lambda u, v: u & v)

    # -- words --------------------------------------------------------------------------------

    def pick(self, u) -> dict[str, bool]:
        """One element of ``u``: values of every current and next bit it mentions (others false)."""
        care = set(self.state_bits) | set(self.next_bits)
        return self.bdd.pick(self.bdd.exist(set(self.bdd.support(u)) - care, u), care_vars=care)

    def words(self, u, next_state: bool = False, picked: dict | None = None) -> str:
        """A state of ``u`` (its next state with ``next_state``) in the spec's words, with its controller state."""
        picked = picked if picked is not None else self.pick(u)
        if next_state:
            plain = {self.unprime_map[k]: v for k, v in picked.items() if k in self.unprime_map}
        else:
            plain = {k: v for k, v in picked.items() if k not in self.unprime_map}
        values = self.encoding.decode({k: v for k, v in plain.items() if k in self.inputs or k in self.outputs})
        described = ", ".join(describe_state(self.spec, values)) or "nothing on"
        m = self.system.memory_value(plain)
        if self.system.explicit is not None:
            return f"state {self.system.explicit.states[m].id} [{described}]"
        return f"[{described}] pursuing goal {m + 1}"

    def input_words(self, u) -> str:
        bdd = self.bdd
        care = {primed(b) for b in self.inputs}
        picked = bdd.pick(bdd.exist(set(bdd.support(u)) - care, u), care_vars=care)
        values = self.encoding.decode({k[:-1]: v for k, v in picked.items()})
        return "[" + (", ".join(describe_state(GR1Spec(tuple(self.spec.inputs)), values)) or "no input on") + "]"

    def finish(self, name: str, failures: list[str], detail: str) -> None:
        self.report.failures.extend(failures)
        self.report.checks.append(Check(name, not failures, detail if not failures else f"{len(failures)} failure"
                                        f"{'s' if len(failures) != 1 else ''}; {detail}"))

    def first_broken(self, part: str, u) -> str | None:
        """The first clause of ``part`` some element of ``u`` breaks, in words."""
        for index, (clause, c) in enumerate(zip(self.blasted.part(part), self.clauses[part])):
            if u & ~c != self.bdd.false:
                return clause_words(part, index, clause)
        return None

    # -- fixpoints ----------------------------------------------------------------------------

    def post(self, states):
        """The successors of ``states`` along transitions whose inputs the environment's safety allows (an image:
        the relation conjoined with the rules is never built for all states)."""
        found = and_exists(states & self.env_trans, self.system.trans, set(self.state_bits))
        return self.bdd.let(self.unprime_map, found)

    def pre(self, transitions, target):
        """The states with a transition in ``transitions`` into ``target`` (a set of transitions too)."""
        return and_exists(transitions, target, set(self.next_bits))

    def run(self, system: ControllerSystem) -> VerificationReport:
        bdd = self.bdd
        self.system = system
        self.state_bits = self.inputs + self.outputs + list(system.memory)
        self.next_bits = [primed(b) for b in self.state_bits]
        self.unprime_map = {primed(b): b for b in self.state_bits}
        for note in system.notes:
            self.report.failures.append(f"note: {note}")
        started = time.perf_counter()
        init = system.init
        if system.kind == "slugs":  # no start is marked: a reader starts in any node the initial conditions allow
            init &= self.env_init & self.sys_init
        # initial states
        failures = []
        bad = init & ~self.env_init
        if bad != bdd.false:
            failures.append(f"initial {self.words(bad)} breaks the {self.first_broken('env_init', bad)}")
        good = bdd.exist(set(system.memory), init & self.env_init & self.sys_init)
        if self.semantics == "robotics":
            missing = self.env_init & self.sys_init & ~good
            if missing != bdd.false:
                failures.append(f"no initial state for {self.words(missing)}, "
                                "which both initial conditions allow (robotics semantics: the robot may start in any such state)")
        else:
            allowed = bdd.exist(set(self.outputs), self.env_init)
            missing = allowed & ~bdd.exist(set(self.outputs), good)
            if missing != bdd.false:
                failures.append(f"no initial state for the initial inputs {self.input_words(self.prime_inputs(missing))}")
        self.finish("initial states", failures, f"{self.semantics} semantics")
        # reachable states
        reach = frontier = init & self.env_init
        rounds = 0
        while frontier != bdd.false:
            found = self.post(frontier)
            frontier = found & ~reach
            reach |= frontier
            rounds += 1
        # environment moves
        answered = bdd.exist({primed(b) for b in self.outputs + list(system.memory)}, system.trans)
        failures = self.unanswered(reach, answered)
        if system.explicit is not None:
            failures += self.explicit_answers(reach)
        self.finish("environment moves", failures, f"{rounds} breadth-first rounds from the starts")
        # safety
        failures = []
        bad = init & self.env_init & ~self.sys_init
        if bad != bdd.false:
            failures.append(f"initial {self.words(bad)} breaks the {self.first_broken('sys_init', bad)}")
        steps = reach & self.env_trans & system.trans
        failures += self.unsafe(steps)
        self.finish("system safety", failures, "every reachable transition")
        # goals
        failures = []
        fairness = self.clauses["env_liveness"] or [bdd.true]
        for k, goal in enumerate(self.clauses["sys_liveness"]):
            cycle = self.fair_cycle(reach, steps & ~goal, fairness)
            if cycle != bdd.false:
                clause = self.blasted.part("sys_liveness")[k]
                failures.append(f"the {clause_words('sys_liveness', k, clause)} is never reached again from the reachable "
                                f"{self.words(cycle)}: the controller can keep away from it for ever while every "
                                "environment liveness assumption holds infinitely often")
        self.finish("system goals", failures, f"{len(self.clauses['sys_liveness'])} goals, "
                    f"{len(self.clauses['env_liveness'])} liveness assumptions")
        if system.reentry is not None:
            self.check_reentry(init & self.env_init, answered)
        self.report.stats.update(verifier="symbolic", controller=system.kind, rounds=rounds,
                                 reachable_states=int(reach.count(len(self.state_bits))),
                                 seconds=round(time.perf_counter() - started, 3))
        return self.report

    def unanswered(self, states, answered) -> list[str]:
        """Every next input the environment's safety allows from ``states`` has a successor in ``answered``."""
        unanswered = states & self.env_trans & ~answered
        if unanswered == self.bdd.false:
            return []
        return [f"from {self.words(unanswered)} the controller has no successor for the inputs "
                f"{self.input_words(unanswered)}, which the environment's assumptions allow"]

    def unsafe(self, steps) -> list[str]:
        """Every transition of ``steps`` keeps the safety guarantees."""
        bad = steps & ~self.sys_trans
        if bad == self.bdd.false:
            return []
        one = self.pick(bad)
        return [f"a transition from {self.words(bad, picked=one)} to {self.words(bad, True, one)} breaks the "
                f"{self.first_broken('sys_safety', bad)}"]

    def check_reentry(self, starts, answered) -> None:
        """The promise a ``.ctrl``'s winning region makes to a run that re-enters it after a failed move.

        The region holds the starts, and from each of its states, pursuing
        any goal, the controller answers every input the environment allows
        with a safe move that stays in the region. That the goals are met
        again from every state of the region is not checked: the fair-cycle
        fixpoint over the whole region made the check five times as slow
        (the 10x10 house: 1.6 against 7.6 CPU seconds). The file's safe moves
        (what a goal scheduler may take besides the strategy's moves) keep the
        safety guarantees and stay in the region too.
        """
        bdd, region = self.bdd, self.system.reentry
        failures = []
        if self.system.safe is not None:
            extra = self.system.safe & self.env_trans
            winning = bdd.exist(set(self.system.memory), region)
            outside = extra & ~bdd.let({b: primed(b) for b in self.state_bits}, winning)
            if outside != bdd.false:
                one = self.pick(outside)
                failures.append(f"a safe move of the file, from {self.words(outside, picked=one)} to "
                                f"{self.words(outside, True, one)}, leaves the winning region")
            failures += [f"of the file's safe moves, {failure}" for failure in self.unsafe(extra)]
        outside = starts & ~region
        if outside != bdd.false:
            failures.append(f"the start {self.words(outside)} lies outside the winning region")
        steps = region & self.env_trans & self.system.trans
        leaving = steps & ~bdd.let({b: primed(b) for b in self.state_bits}, region)
        if leaving != bdd.false:
            one = self.pick(leaving)
            failures.append(f"a move from {self.words(leaving, picked=one)} leaves the winning region, "
                            f"to {self.words(leaving, True, one)}")
        failures += [f"in the winning region, {failure}" for failure in self.unanswered(region, answered) + self.unsafe(steps)]
        self.finish("re-entry", failures, "moves from the winning region, pursuing any goal")

    def prime_inputs(self, u):
        return self.bdd.let({b: primed(b) for b in self.inputs}, self.bdd.exist(set(self.state_bits) - set(self.inputs), u))

    def fair_cycle(self, reach, steps, fairness: list):
        """The states of ``reach`` from which ``steps`` allow a path visiting every fairness set infinitely often."""
        bdd = self.bdd
        prime = {b: primed(b) for b in self.state_bits}
        z = reach
        while True:
            target = steps & bdd.let(prime, z)
            new = z
            for fair in fairness:
                y = bdd.false
                while True:
                    y_new = z & self.pre(target, fair | bdd.let(prime, y))
                    if y_new == y:
                        break
                    y = y_new
                new &= y
            if new == z:
                return z
            z = new

    def explicit_answers(self, reach) -> list[str]:
        """Explicit machines answer each allowed input once, and only allowed inputs: the cubes of a state are
        disjoint (checked per reachable state, one conjunction per transition)."""
        bdd, system = self.bdd, self.system
        failures = []
        wrong = reach & system.trans & ~self.env_trans
        if wrong != bdd.false:
            failures.append(f"from {self.words(wrong)} a successor answers the inputs {self.input_words(wrong)}, "
                            "which the environment's assumptions rule out")
        controller = system.explicit
        reached = bdd.exist(set(self.inputs + self.outputs), reach)
        numbers = [system.memory_value(b) for b in bdd.pick_iter(reached, care_vars=set(system.memory))]
        for n in sorted(numbers):
            s = controller.states[n]
            answered = bdd.false
            moves = controller.transitions.get(s.id, ())
            for k, t in enumerate(moves):
                both = answered & system.cube(t.inputs)
                if both != bdd.false:
                    other = next(u for u in moves[:k] if system.cube(u.inputs) & both != bdd.false)
                    failures.append(f"from state {s.id} the transitions to {other.target} on [{other.words(self.spec)}] "
                                    f"and to {t.target} on [{t.words(self.spec)}] overlap: both answer the inputs "
                                    f"{self.input_words(both)}; a controller answers each input once")
                    break
                answered |= system.cube(t.inputs)
        return failures


def _check_semantics(semantics: str) -> None:
    if semantics not in ("default", "robotics"):
        raise SemplanError(f"unknown initial-condition semantics {semantics!r} (use default or robotics)")


def verify_symbolic(spec: GR1Spec, data: dict, source: str, semantics: str | None = None) -> VerificationReport:
    """Check a ``.ctrl`` document against ``spec``."""
    semantics = semantics or str(data.get("semantics", "default"))
    _check_semantics(semantics)
    bdd = _bdd_module.BDD()
    # the file's order is the synthesizer's, already a good one: sifting here would cost more than the checks
    bdd.configure(reordering=False)
    loaded = symbolic_roots(data, spec, bdd, source)  # first: dd's loader sets the file's variable order
    memory_on_top(bdd, memory_bits(bdd, loaded["count"]))
    checker = _Checker(spec, bdd, semantics)
    report = checker.run(symbolic_system(loaded, spec, bdd))
    report.stats["semantics"] = semantics
    return report


def verify_explicit(spec: GR1Spec, controller: ExplicitController, semantics: str | None = None,
                    kind: str = "explicit") -> VerificationReport:
    """An explicit machine, encoded as BDDs; its value domains are checked first, explicitly (one pass)."""
    semantics = semantics or controller.semantics
    _check_semantics(semantics)
    domains = _Verifier(spec, controller, semantics)
    domains.require_gr1()
    if not domains.check_domains():
        report = domains.report
        for name in ("initial states", "environment moves", "system safety", "system goals"):
            report.checks.append(Check(name, False, "skipped: the states do not assign every variable"))
        report.stats["semantics"] = semantics
        return report
    bdd = _bdd_module.BDD()
    memory_bits(bdd, len(controller.states))  # on top: the machine is a decision on the state number first
    checker = _Checker(spec, bdd, semantics)
    report = checker.run(explicit_system(spec, controller, kind, bdd=bdd, initial_from_spec=kind == "slugs"))
    report.checks.insert(0, domains.report.checks[0])
    report.stats["semantics"] = semantics
    return report
