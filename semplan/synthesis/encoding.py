"""A boolean GR(1) spec as BDDs: one manager, current/next copies of every bit, the six parts.

The variable order interleaves each bit with its next-state copy
(``x, x', y, y', ...``) and the pairs are grouped, so dynamic reordering moves a
bit and its copy together and priming stays a cheap swap of neighbours.
Formulas read from slugsin files are deep DAGs, so the translation is an
explicit post-order walk memoized on ``id(node)``.

A game starts frozen, on trial: the bits in the structural order of
order.py, no sifting, and CUDD's memory capped at ``FROZEN_MEMORY_MB`` above
what its variables' own tables take (``_cap``). In a
good order most specs are solved that way, and the sifting CUDD would
otherwise do from 4,000 nodes on was most of their run (lift n=48: 3.6 of
4.6 s; factory assembly 5x5: 0.62 of its 0.66 s of encoding). Where the order
does not suit a spec, the trial is abandoned (``FrozenStartAbandoned``) and
the solver starts over with ``frozen=False``, as before the frozen start (a
slugsin file in its own order, sifting from the first conjunction):

* an operation fails against the memory cap (the BDDs got big):
  ``ENCODING_MEMORY_MB`` while the rules are built, ``FROZEN_MEMORY_MB`` in
  the fixpoint (Cinderella-Stepmother's rules take gigabytes in the
  structural order; those of AMBA n>=5, evasion 48x48 and factory assembly
  7x5 outgrow the encoding's cap too);
* the trial's work passes ``PROBE_LOOKUPS``, one sifting pass, tried on
  the rules built again in a scratch manager, makes them more than
  ``MISFIT_SHRINK`` times smaller (the order does not suit the rules), and
  the fixpoint steps the trial has taken so far, replayed in the scratch
  manager, take fewer lookups there (the fixpoint would pay for the order
  too; evasion's rules misfit, its fixpoint does not): the solver starts
  over in the order that pass found, sifting on after the encoding;
* its work passes ``FROZEN_LOOKUPS`` before the first fixpoint is done.

Work is counted in CUDD's computed-table lookups, which CUDD keeps itself:
one per recursive step of a BDD operation, the same count on every machine,
so whether a spec is solved frozen does not depend on the machine's speed or
load (a trial judged by CPU seconds did: household n=28 was kept at 1.3 s on
a quiet machine and started over, 8.5 s, on a loaded one). dd reads the count
only in ``statistics()``, which walks CUDD's tables (about a millisecond), so
``check_trial``, called between operations by the encoding and the
fixpoints, reads it once every ``READ_INTERVAL_SECONDS`` of CPU: the clock
decides only when the count is looked at. The solver ends the trial with its
first fixpoint, and sifting starts (as CUDD does it, by node counts) only
where the solver builds a strategy or a counterstrategy. Neither way changes
an answer: a BDD is the same function in every order. docs/synthesis.md has
the figures.
"""

from __future__ import annotations

import logging
import operator
import sys
import time
import warnings
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager

from semplan.errors import SemplanError
from semplan.logic.expr import And, Compare, Const, Expr, Iff, Implies, Not, Or, Var, Xor, children
from semplan.logic.gr1 import Clause, GR1Spec
from semplan.logic.slugsin import PrefixClause
from semplan.synthesis.order import declared_order, static_order

# dd imports networkx for its pictures (``to_nx``), which semplan never draws: a tenth of a
# second of every solve. A ``None`` in sys.modules makes that import fail, and dd goes without.
_networkx_absent = "networkx" not in sys.modules
if _networkx_absent:
    sys.modules["networkx"] = None  # type: ignore[assignment]
try:  # pragma: no cover - which branch runs depends on the installation
    from dd import cudd as _bdd_module

    BACKEND = "cudd"
except ImportError:  # pragma: no cover
    from dd import autoref as _bdd_module

    BACKEND = "autoref"
    warnings.warn("dd.cudd is not available; falling back to the pure-Python dd.autoref, which is slow", stacklevel=1)
finally:
    if _networkx_absent:
        del sys.modules["networkx"]  # the enumerating verifier imports the real one

# dd logs notes such as "`BDD.let` with no effect" (a let over no variables, which
# is correct for a spec without inputs) through Python's last-resort handler,
# that is, onto the user's terminal; they are for dd's developers, not ours.
logging.getLogger("dd").addHandler(logging.NullHandler())

PRIME = "'"

#: the memory a frozen start may give CUDD while on trial (a new manager takes about 16 MB), beside the
#: tables of its variables (``_cap``); see the module doc
FROZEN_MEMORY_MB = 32
#: the same while it builds the rules: in an order that suits them they are small (module doc)
ENCODING_MEMORY_MB = 20
#: and beside both, this many bytes per pair of bits while the rules are built, and in the fixpoint (``_cap``)
BIT_PAIR_BYTES = 12
FIXPOINT_BIT_PAIR_BYTES = 320
#: the work (CUDD's computed-table lookups, see the module doc) a frozen start may do on trial: its
#: encoding and first fixpoint; past it the trial is abandoned. No benchmark file reaches it since the
#: probe's replay (docs/synthesis.md, session 6): it bounds what a frozen order that neither the memory
#: cap nor the probe catches can waste (here about 5-7 s of CPU)
FROZEN_LOOKUPS = 24_000_000
#: a spec of more bits than this gets ``FROZEN_LOOKUPS`` times its bits over this (``_frozen_lookups``)
FROZEN_LOOKUPS_BITS = 400
#: the work after which the trial checks whether its order suits the rules (``_better_order``)
PROBE_LOOKUPS = 1_000_000
#: the order misfits when one sifting pass makes the rules more than this many times smaller
MISFIT_SHRINK = 2.0
#: CPU seconds between two reads of the work count (a read walks CUDD's tables: about a millisecond)
READ_INTERVAL_SECONDS = 0.05
#: dd's message when CUDD returns no node: here, a frozen start past its memory cap
_NO_NODE = "NULL"
#: slugsin's binary operators, all associative: a run of one of them folds its operands (``_prefix_bdd``)
_FOLDS = {"&": operator.and_, "|": operator.or_, "^": lambda u, v: ~u.equiv(v)}


def _fold(combine, stack: list, count: int):
    """The top ``count`` BDDs of ``stack`` (taken off it) combined pairwise, so intermediate results stay small."""
    operands = stack[-count:]
    del stack[-count:]
    while len(operands) > 1:
        paired = [combine(operands[i], operands[i + 1]) for i in range(0, len(operands) - 1, 2)]
        operands = paired + operands[-1:] if len(operands) % 2 else paired
    return operands[0]


def primed(name: str) -> str:
    return name + PRIME


class FrozenStartAbandoned(Exception):
    """A frozen start on trial outgrew its memory cap or its work, or its order misfits (module doc): start over.

    ``reason`` is what ``stats["start_reason"]`` says: "memory cap", "order
    misfits the rules" or "work budget"; ``order`` is the order to start
    over in when the probe found one (the bits as one sifting pass left the
    rules), else None (``declared_order``).
    """

    def __init__(self, reason: str, order: list[str] | None = None):
        super().__init__(reason)
        self.reason = reason
        self.order = order


class _ReplayOver(Exception):
    """A probe's replay reached the trial's step or outgrew the trial's work (``SymbolicGame._replay_cheaper``)."""

    def __init__(self, cheaper: bool):
        super().__init__()
        self.cheaper = cheaper


class SymbolicGame:
    """The BDDs of a boolean GR(1) spec; ``spec`` must only contain boolean variables.

    Attributes holding BDDs: ``env_init``, ``sys_init`` (current state),
    ``env_trans``, ``sys_trans`` (current and next state), ``env_live`` and
    ``sys_live`` (lists; each may mention the next state, so each is a set of
    transitions). Clause-level BDDs are kept in ``clause_bdds`` so a subset of
    the rules can be recombined without re-translating (``parts``).
    """

    def __init__(self, spec: GR1Spec, reorder: bool = True, bdd=None, frozen: bool = True,
                 start_order: list[str] | None = None):
        non_bool = [v.name for v in spec.variables if not v.is_bool]
        if non_bool:
            raise ValueError(f"SymbolicGame needs a bit-blasted spec; not boolean: {', '.join(non_bool)}")
        self.spec = spec
        self.bdd = bdd if bdd is not None else _bdd_module.BDD()
        self.inputs = [v.name for v in spec.inputs]
        self.outputs = [v.name for v in spec.outputs]
        #: whether dynamic reordering may start (after a frozen start: see the module doc); never when False
        self.reorder_wanted = bool(reorder)
        #: a frozen start (module doc): the structural order, sifting held back
        self.frozen = bool(frozen) and bdd is None
        order = None if self.bdd.vars else static_order(spec) if self.frozen else start_order or declared_order(spec)
        empty_bytes = self.cudd_statistic("mem")
        self._declare(spec, order)
        #: what the declared variables' tables take (``_cap``)
        self._variables_bytes = self.cudd_statistic("mem") - empty_bytes
        #: while True, the frozen start may be abandoned (``FrozenStartAbandoned``); ``end_trial`` ends it
        self.on_trial = self.frozen and self.reorder_wanted
        #: the work the trial may do before its next test: the order probe first, then the end of the trial
        self._work_budget = PROBE_LOOKUPS
        self._next_read = 0.0
        #: the fixpoints' steps so far (``fixpoint_step``), and the work count when the first one began
        self.fixpoint_steps = 0
        self._fixpoint_start_work = 0.0
        #: in a probe's replay: the step to stop at and the work to stay under (``_replay_cheaper``)
        self._replay_until: tuple[int, float] | None = None
        #: the clauses the parts were last combined from (``set_parts``)
        self.selection: Mapping[str, Iterable[int]] | None = None
        self._memory_before = None
        if self.on_trial and BACKEND == "cudd":
            self._memory_before = self.bdd.configure(max_memory=self._cap(ENCODING_MEMORY_MB))["max_memory"]
        self.set_reordering(reorder and order is None)
        self.inputs_next = [primed(n) for n in self.inputs]
        self.outputs_next = [primed(n) for n in self.outputs]
        self.prime_map = {n: primed(n) for n in self.inputs + self.outputs}
        self.unprime_map = {p: n for n, p in self.prime_map.items()}
        #: a slugsin literal (``x``, ``x'``, ``!x``, a constant) -> its BDD, for ``_prefix_bdd``
        self._literals = {"1": self.bdd.true, "0": self.bdd.false, "!1": self.bdd.false, "!0": self.bdd.true}
        for name in self.prime_map.keys() | self.unprime_map.keys():
            self._literals[name] = self.bdd.var(name)
            self._literals["!" + name] = ~self._literals[name]
        self._memo: dict[int, object] = {}
        self._keep: list[Expr] = []  # keeps memoized nodes alive so their ids stay unique
        #: part -> the clause indices its attribute (``env_trans``, ...) is the conjunction of
        self._conjoined: dict[str, tuple[int, ...]] = {}
        self.clause_bdds: dict[str, list] = {}
        with self.abandoned_when_outgrown():
            for part in ("env_init", "sys_init", "env_safety", "sys_safety", "env_liveness", "sys_liveness"):
                self.clause_bdds[part] = [self.clause_bdd(c) for c in spec.part(part)]
            self._memo.clear()  # before the conjunction: its subformulas would be sifted along
            self._keep.clear()
            self.set_parts(None)
        if self._memory_before is not None:
            self.bdd.configure(max_memory=self._cap(FROZEN_MEMORY_MB, FIXPOINT_BIT_PAIR_BYTES))  # the fixpoint's
        if not self.frozen:
            self.set_reordering(reorder)

    # -- variables ---------------------------------------------------------------

    def _declare(self, spec: GR1Spec, order: list[str] | None) -> None:
        """Declare every bit and its next copy, in ``order`` (order.py), else as the spec declares them."""
        for name in order or ():
            self.bdd.declare(name, primed(name))
        for v in spec.variables:
            if v.name not in self.bdd.vars:
                self.bdd.declare(v.name, primed(v.name))
        if BACKEND == "cudd":
            for v in spec.variables:
                try:
                    self.bdd.group({v.name: 2})
                except Exception:  # already grouped when the manager is shared
                    pass

    def _cap(self, megabytes: float, pair_bytes: int = BIT_PAIR_BYTES) -> int:
        """A frozen start's memory cap in bytes: ``megabytes`` beside the tables of its variables, and room
        for rules whose size grows with the square of the bits.

        CUDD gives every variable a unique subtable of its own (about 2 kB
        empty), so a manager of 920 variables (a building of 225 rooms) takes
        19 MB before it holds a node; against a cap of 20 MB (an empty
        manager takes 16), its rules failed at 36,000 nodes and the solver
        started over, sifting: 19 s of encoding instead of 0.4. And rules
        that suit their order still grow with the bits, as a building's
        grow with its rooms times its doors: those of 400 rooms with a door
        in every wall (1,527 bits) take 780,000 nodes, 61 MB in all, in the
        structural order, those of the 20 x 20 house of bench/house_family.py
        (811 bits) 270,000 (31 MB). ``BIT_PAIR_BYTES`` per pair of bits
        gives them room (27 and 8 MB); a spec of 50 bits gets 30 kB more,
        so an order that blows the rules up is caught as early as before.
        The fixpoint needs more (``FIXPOINT_BIT_PAIR_BYTES``), and a cap it
        stays just under costs more than one it outgrows: CUDD collects
        garbage whenever a new page of nodes would pass it, so the 400 rooms
        of the spine layout (767 bits, 150 MB at the end of its fixpoint)
        ran for minutes under a cap of 42 or 71 MB and never failed, where
        under 180 MB they take 19 s.
        """
        return int(megabytes * 2**20 + self._variables_bytes + pair_bytes * len(self.spec.variables) ** 2)

    def set_reordering(self, on: bool) -> None:
        if BACKEND == "cudd":
            self.bdd.configure(reordering=bool(on))
        self.reordering = bool(on)

    def fixpoint_step(self) -> None:
        """Called by the fixpoints before each iteration: counted for the probe's replay, then ``check_trial``."""
        self.fixpoint_steps += 1
        if self.fixpoint_steps == 1 and (self.on_trial or self._replay_until is not None):
            self._fixpoint_start_work = self._work()
        if self._replay_until is None:
            self.check_trial()
            return
        steps, work = self._replay_until
        if self.fixpoint_steps >= steps:
            raise _ReplayOver(self._work() - self._fixpoint_start_work < work)
        if self._read_due() and self._work() - self._fixpoint_start_work >= work:
            raise _ReplayOver(False)

    def _read_due(self) -> bool:
        """Whether ``READ_INTERVAL_SECONDS`` of CPU have passed since the work count was last read (module doc)."""
        now = time.process_time()
        if now < self._next_read:
            return False
        self._next_read = now + READ_INTERVAL_SECONDS
        return True

    def check_trial(self) -> None:
        """Abandon a frozen start on trial past its work, or past the probe's when its order misfits (module doc)."""
        if not self.on_trial or not self._read_due():
            return
        if self._work() <= self._work_budget:
            return
        if self._work_budget < self._frozen_lookups():
            if not hasattr(self, "sys_live"):
                return  # still encoding: the probe looks at the rules once they are all built
            better = self._better_order()
            if better is not None:
                raise FrozenStartAbandoned("order misfits the rules", better)
            self._work_budget = self._frozen_lookups()
            return
        raise FrozenStartAbandoned("work budget")

    def _frozen_lookups(self) -> float:
        """The trial's work budget: ``FROZEN_LOOKUPS``, more for a spec of many bits.

        A fixpoint's steps grow with the bits: 400 rooms behind a tree of
        doors (877 bits) finish their frozen fixpoint in 25 million lookups
        (30 s of CPU), past the 24 million that had it start over, sifting,
        for minutes.
        """
        return FROZEN_LOOKUPS * max(1.0, len(self.spec.variables) / FROZEN_LOOKUPS_BITS)

    def cudd_statistic(self, key: str) -> float:
        """One of CUDD's counters for this manager (``dd.cudd.BDD.statistics``), 0 without CUDD (also for a
        pure-Python manager a caller handed in, whose statistics have other keys)."""
        if BACKEND != "cudd" or not isinstance(self.bdd, _bdd_module.BDD):
            return 0.0
        with warnings.catch_warnings():  # dd warns about a changed unit of a key we do not read
            warnings.simplefilter("ignore")
            return float(self.bdd.statistics()[key])

    def _work(self) -> float:
        """CUDD's computed-table lookups in this manager so far: its count of recursive steps (module doc)."""
        return self.cudd_statistic("cache_lookups")

    def _better_order(self) -> list[str] | None:
        """The order one sifting pass gives the rules, when it makes them more than ``MISFIT_SHRINK`` times
        smaller and, once the trial's fixpoint has done work, does that work again in fewer lookups.

        Tried on the rules built again in a scratch manager, in the same order
        and with the same pairs grouped (building them again is cheaper than
        dd's node-by-node copy between managers), so the game's own order and
        BDDs stay as they are. None when the structural order suits the rules,
        or suits the fixpoint although the rules are smaller in the other.
        """
        probe = self._rebuilt_in_scratch()
        scratch = probe.bdd
        rules = [probe.env_trans, probe.sys_trans, *probe.env_live, *probe.sys_live]
        before = sum(u.dag_size for u in rules)
        _bdd_module.reorder(scratch)
        after = sum(u.dag_size for u in rules)
        del rules
        if before <= MISFIT_SHRINK * after:
            return None
        order = [v for v in sorted(scratch.vars, key=scratch.level_of_var) if not v.endswith(PRIME)]
        trial_work = self._work() - self._fixpoint_start_work if self.fixpoint_steps else 0.0
        if trial_work > 0 and not self._replay_cheaper(probe, self.fixpoint_steps, trial_work):
            return None
        return order

    def _rebuilt_in_scratch(self) -> "SymbolicGame":
        """This game's spec built again in a new manager, in this game's order, reordering off."""
        scratch = _bdd_module.BDD()
        for name in sorted(self.bdd.vars, key=self.bdd.level_of_var):
            scratch.declare(name)
        return SymbolicGame(self.spec, reorder=False, bdd=scratch)

    def _replay_cheaper(self, probe: "SymbolicGame", steps: int, work: float) -> bool:
        """Whether ``probe`` does the first ``steps`` fixpoint steps of this game in less than ``work`` lookups.

        The fixpoints take the same steps in every variable order (each BDD is
        the same function in all of them), so the trial's steps so far, done
        again in the probe's order, are the same computation: the replay
        compares the two orders on the work the fixpoint actually does, which
        the rules' sizes do not tell (evasion's rules are 28x smaller sifted,
        yet its fixpoint does 4.6x the work in that order). The probe's
        manager is capped as a frozen start is; outgrowing it is no cheaper.
        """
        from semplan.synthesis.fixpoints import Fixpoints  # fixpoints.py imports this module

        if BACKEND == "cudd":
            probe.bdd.configure(max_memory=self._cap(FROZEN_MEMORY_MB, FIXPOINT_BIT_PAIR_BYTES))
        probe.set_parts(self.selection)
        probe._replay_until = (steps, work)
        try:
            Fixpoints(probe).z_fixpoint(record=False)
        except _ReplayOver as over:
            return over.cheaper
        except ValueError as error:
            if _NO_NODE not in str(error):
                raise
            return False
        return True  # the whole fixpoint, in less work than the trial's steps so far

    def end_trial(self) -> None:
        """Keep this game as it is (its first fixpoint is done): no cap, no abandoning."""
        self._lift_cap()
        self.on_trial = False

    def _lift_cap(self) -> None:
        if self._memory_before is not None:
            self.bdd.configure(max_memory=self._memory_before)
            self._memory_before = None

    @contextmanager
    def abandoned_when_outgrown(self) -> Iterator[None]:
        """Report an operation that failed against the memory cap of a frozen start on trial as ``FrozenStartAbandoned``.

        Whoever catches it starts over once its handler is done, when no
        frame of the failed work holds a BDD of this manager any more.
        """
        try:
            yield
        except ValueError as error:
            if not (self.on_trial and _NO_NODE in str(error)):
                raise
            raise FrozenStartAbandoned("memory cap") from None

    def prime(self, u):
        return self.bdd.let(self.prime_map, u)

    def unprime(self, u):
        return self.bdd.let(self.unprime_map, u)

    # -- formulas ----------------------------------------------------------------

    def clause_bdd(self, clause: Clause):
        """The BDD of a clause: from its slugsin line when it has one (no formula tree), else from its formula."""
        if isinstance(clause, PrefixClause):
            return self._prefix_bdd(clause.line)
        return self.to_bdd(clause.formula)

    def _prefix_bdd(self, line: str):
        """The BDD of a checked slugsin line without buffers, its tokens read right to left on a stack.

        In prefix notation a run of k equal operators takes the k+1 operands
        on top of the stack; all three are associative, so the run is folded
        in one step (``_fold``, pairwise) instead of a pop and a push per
        operator token: a flat disjunction of n cubes is ``| | ... c1 c2 ..``,
        and a cube ``& & ... l1 l2 ..`` (the same BDD either way; on the
        flat-DNF files a chain and a balanced tree of ORs cost the same in
        CUDD, the Python steps are what the runs save). A negation is merged into the token it
        applies to first (``!x`` is one literal, ``!|`` an OR then a NOT),
        which halves the tokens of a cube's negative literals. Nothing is
        memoized: a line without buffers shares no subformula, and a memo
        would keep every intermediate BDD alive (docs/synthesis.md, "One pass
        from slugsin text to BDDs").
        """
        self.check_trial()
        literals = self._literals
        tokens = line.replace("! ", "!").split()
        tokens.reverse()
        stack: list = []
        push = stack.append
        run, count = None, 0  # the operator of the run being read, and its operands so far
        for token in tokens:
            if token == run:
                count += 1
                continue
            if run is not None:
                push(_fold(_FOLDS[run], stack, count + 1))
                run = None
            literal = literals.get(token)
            if literal is not None:
                push(literal)
            elif token in _FOLDS:
                run, count = token, 1
            else:
                bare = token.lstrip("!")
                operand = literals.get(bare)
                if operand is None and bare not in _FOLDS:
                    name = bare[:-1] if bare.endswith(PRIME) else bare
                    raise SemplanError(f"formula mentions undeclared variable {name!r}")
                push(operand if operand is not None else _fold(_FOLDS[bare], stack, 2))
                if (len(token) - len(bare)) % 2:
                    stack[-1] = ~stack[-1]
        if run is not None:
            push(_fold(_FOLDS[run], stack, count + 1))
        return stack[0]

    def to_bdd(self, e: Expr):
        """The BDD of ``e``; iterative post-order, memoized on node identity."""
        self.check_trial()
        bdd = self.bdd
        memo = self._memo
        stack: list[tuple[Expr, bool]] = [(e, False)]
        while stack:
            node, expanded = stack.pop()
            key = id(node)
            if key in memo:
                continue
            if isinstance(node, Const):
                memo[key] = bdd.true if node.value else bdd.false
            elif isinstance(node, Var):
                if node.name not in self.prime_map:
                    raise SemplanError(f"formula mentions undeclared variable {node.name!r}")
                memo[key] = bdd.var(primed(node.name) if node.primed else node.name)
            elif isinstance(node, Compare):
                raise ValueError(f"comparison on {node.var!r} reached the BDD encoding; bit-blast the spec first")
            elif not expanded:
                stack.append((node, True))
                stack.extend((c, False) for c in children(node) if id(c) not in memo)
                continue
            else:
                memo[key] = self._combine(node, memo)
            self._keep.append(node)
        return memo[id(e)]

    def _combine(self, node: Expr, memo: dict):
        bdd = self.bdd
        if isinstance(node, Not):
            return ~memo[id(node.arg)]
        if isinstance(node, And):
            result = bdd.true
            for a in node.args:
                result &= memo[id(a)]
                if result == bdd.false:
                    break
            return result
        if isinstance(node, Or):
            result = bdd.false
            for a in node.args:
                result |= memo[id(a)]
                if result == bdd.true:
                    break
            return result
        left, right = memo[id(node.left)], memo[id(node.right)]
        if isinstance(node, Implies):
            return ~left | right
        if isinstance(node, Iff):
            return left.equiv(right)
        if isinstance(node, Xor):
            return ~left.equiv(right)
        raise TypeError(f"unknown formula node {type(node).__name__}")

    # -- parts -------------------------------------------------------------------

    def _conjoin(self, u, v):
        self.check_trial()
        return u & v

    def set_parts(self, selection: Mapping[str, Iterable[int]] | None) -> None:
        """Combine the clauses into the game; ``selection`` maps a part to the clause indices kept.

        Parts missing from ``selection`` keep all their clauses. Diagnosis can
        call this repeatedly on one manager to test subsets of the rules; a
        part whose clauses are those of the last call keeps its conjunction.
        """
        bdd = self.bdd
        self.selection = selection

        def chosen(part: str) -> list:
            bdds = self.clause_bdds[part]
            if selection is None or part not in selection:
                return list(bdds)
            return [bdds[i] for i in selection[part]]

        for part, attribute in (("env_init", "env_init"), ("sys_init", "sys_init"), ("env_safety", "env_trans"),
                                ("sys_safety", "sys_trans")):
            indices = tuple(range(len(self.clause_bdds[part]))) if selection is None or part not in selection \
                else tuple(selection[part])
            if self._conjoined.get(part) == indices:
                continue  # the attribute already holds this conjunction
            items = chosen(part) or [bdd.true]
            while len(items) > 1:  # pairwise, so the intermediate results stay small
                items = [self._conjoin(items[i], items[i + 1]) if i + 1 < len(items) else items[i]
                         for i in range(0, len(items), 2)]
            setattr(self, attribute, items[0])
            self._conjoined[part] = indices
        # GR(1) with no liveness on a side means "GF true" on that side
        self.env_live = chosen("env_liveness") or [bdd.true]
        self.sys_live = chosen("sys_liveness") or [bdd.true]
