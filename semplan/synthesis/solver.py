"""Realizability and synthesis on one BDD manager.

:class:`Solver` bit-blasts the spec once, translates every clause once and
then answers questions about the whole spec or any subset of its rules
(``realizable(selection)``), which is what a minimal-unrealizable-core search
needs. :func:`synthesize` is the one-call front end.

Initial-condition semantics (see docs/synthesis.md):

* ``default`` (slugs without flags): for every input valuation allowed by the
  environment's initial assumption there is an output valuation allowed by the
  system's initial guarantee such that the state is winning;
* ``robotics`` (slugs ``--sysInitRoboticsSemantics``): every state allowed by
  both initial conditions is winning (the system does not pick its first
  outputs; the robot starts wherever it is).
"""

from __future__ import annotations

import resource
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

from semplan.errors import SemplanError
from semplan.logic.bitblast import bitblast
from semplan.logic.gr1 import GR1Spec
from semplan.synthesis.encoding import BACKEND, FrozenStartAbandoned, SymbolicGame
from semplan.synthesis.fixpoints import FixpointResult, Fixpoints

SEMANTICS = ("default", "robotics")


@dataclass
class SynthesisResult:
    realizable: bool
    semantics: str
    #: a :class:`semplan.synthesis.strategy.SymbolicStrategy` when realizable
    strategy: object | None = None
    #: a :class:`semplan.synthesis.counterstrategy.CounterStrategy` when unrealizable and asked for
    counterstrategy: object | None = None
    stats: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        return {"realizable": self.realizable, "semantics": self.semantics, "stats": self.stats}


class Solver:
    """One spec, one BDD manager; realizability of the spec or of subsets of its clauses."""

    def __init__(self, spec: GR1Spec, semantics: str = "default", reorder: bool = True):
        if semantics not in SEMANTICS:
            raise SemplanError(f"unknown initial-condition semantics {semantics!r} (use default or robotics)")
        started = time.perf_counter()
        self.spec = spec
        self.semantics = semantics
        self.boolean_spec, self.encoding = bitblast(spec)
        self.reorder = reorder
        #: why the frozen start was abandoned (``FrozenStartAbandoned.reason``), None while it is not
        self.start_reason: str | None = None
        abandoned = None
        try:
            self.game = SymbolicGame(self.boolean_spec, reorder=reorder)
        except FrozenStartAbandoned as e:
            self.game = None
            abandoned = (e.reason, e.order)  # not the exception: its traceback holds the failed frames
        if abandoned is not None:  # past the handler, so no frame of the failed encoding keeps a BDD alive
            self._start_over(*abandoned)
        self.stats: dict = {
            "backend": BACKEND,
            "variables": len(spec.variables),
            "bits": len(self.boolean_spec.variables),
            "input_bits": len(self.game.inputs),
            "output_bits": len(self.game.outputs),
            "encode_seconds": time.perf_counter() - started,
        }

    def _start_over(self, reason: str, order: list[str] | None) -> None:
        """Build the game again as before the frozen start (encoding.py), the abandoned manager with nothing left in it."""
        started = time.perf_counter()
        self.game = None
        self.fixpoints = None
        self.start_reason = reason
        self.game = SymbolicGame(self.boolean_spec, reorder=self.reorder, frozen=False, start_order=order)
        if hasattr(self, "stats"):  # abandoned in the fixpoint: the new encoding is encoding time too
            self.stats["encode_seconds"] += time.perf_counter() - started

    @property
    def start(self) -> str:
        """Either "frozen", or "started over" when the frozen start was abandoned (encoding.py)."""
        return "frozen" if self.start_reason is None else "started over"

    def _reorderings(self) -> int:
        return int(self.game.cudd_statistic("n_reorderings"))

    # -- initial conditions ------------------------------------------------------

    def initial_ok(self, winning) -> bool:
        """Whether the initial condition holds with ``winning`` as the winning states (see module doc)."""
        game = self.game
        bdd = game.bdd
        if self.semantics == "robotics":
            return (game.env_init & game.sys_init & ~winning) == bdd.false
        # inputs the environment may start with but for which no output is good
        allowed_inputs = bdd.exist(game.outputs, game.env_init)
        good_inputs = bdd.exist(game.outputs, game.env_init & game.sys_init & winning)
        return (allowed_inputs & ~good_inputs) == bdd.false

    def initial_states(self, winning):
        """The states a controller may start in: allowed, winning, and (in robotics mode) all of them."""
        game = self.game
        return game.env_init & game.sys_init & winning

    # -- questions ----------------------------------------------------------------

    def winning(self, record: bool, stop_early: bool) -> FixpointResult:
        """The fixpoint of the game's current parts, in the game as it is (its frozen start, if any, is kept)."""
        self.game.end_trial()
        return self._fixpoint(record, stop_early)

    def _fixpoint(self, record: bool, stop_early: bool) -> FixpointResult:
        fixpoints = Fixpoints(self.game)
        keep_going = (lambda z: self.initial_ok(z)) if stop_early else None
        result = fixpoints.z_fixpoint(record=record, keep_going=keep_going)
        self.fixpoints = fixpoints
        return result

    def _winning_of(self, selection, record: bool, stop_early: bool) -> FixpointResult:
        """The fixpoint of the clauses in ``selection``; a frozen start abandoned on the way starts over (encoding.py)."""
        abandoned = None
        try:
            with self.game.abandoned_when_outgrown():
                self.game.set_parts(selection)
                result = self._fixpoint(record, stop_early)
        except FrozenStartAbandoned as e:
            abandoned = (e.reason, e.order)
        if abandoned is not None:  # past the handler, so no frame of the failed work keeps a BDD alive
            self._start_over(*abandoned)
            self.game.set_parts(selection)
            result = self._fixpoint(record, stop_early)
        self.game.end_trial()
        return result

    def realizable(self, selection: Mapping[str, Iterable[int]] | None = None) -> bool:
        """Realizability of the spec restricted to ``selection`` (part -> kept clause indices; None = all)."""
        result = self._winning_of(selection, record=False, stop_early=True)
        return result.complete and self.initial_ok(result.winning)

    def solve(self, strategy: bool = True, counterstrategy: bool = False) -> SynthesisResult:
        """Decide realizability of the whole spec; build the strategy or counterstrategy when asked."""
        started, encoded = time.perf_counter(), self.stats["encode_seconds"]
        fixpoint = self._winning_of(None, record=strategy, stop_early=not strategy)
        realizable = fixpoint.complete and self.initial_ok(fixpoint.winning)
        stats = dict(self.stats)
        # a start-over on the way encoded again: that time is in encode_seconds, not here
        stats["fixpoint_seconds"] = time.perf_counter() - started - (stats["encode_seconds"] - encoded)
        stats["iterations"] = fixpoint.iterations
        stats["stopped_early"] = not fixpoint.complete
        stats["start"] = self.start
        stats["start_reason"] = self.start_reason
        result = SynthesisResult(realizable, self.semantics, stats=stats)
        if (realizable and strategy) or (not realizable and counterstrategy):
            self.game.set_reordering(self.game.reorder_wanted)  # CUDD's sifting for what is built from here
        if realizable and strategy:
            from semplan.synthesis.strategy import SymbolicStrategy

            started = time.perf_counter()
            result.strategy = SymbolicStrategy(self, fixpoint)
            stats["strategy_seconds"] = time.perf_counter() - started
        elif not realizable and counterstrategy:
            from semplan.synthesis.counterstrategy import build_counterstrategy

            started = time.perf_counter()
            result.counterstrategy = build_counterstrategy(self)
            stats["counterstrategy_seconds"] = time.perf_counter() - started
        stats["winning_nodes"] = fixpoint.winning.dag_size
        stats["sys_trans_nodes"] = self.game.sys_trans.dag_size
        stats["env_trans_nodes"] = self.game.env_trans.dag_size
        stats["bdd_nodes"] = len(self.game.bdd)
        stats["reorderings"] = self._reorderings()
        stats["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        return result


def synthesize(
    spec: GR1Spec, semantics: str = "default", reorder: bool = True, counterstrategy: bool = True
) -> SynthesisResult:
    """Decide realizability; the result carries a strategy (realizable) or a counterstrategy (not)."""
    return Solver(spec, semantics, reorder).solve(strategy=True, counterstrategy=counterstrategy)


def check_realizable(spec: GR1Spec, semantics: str = "default", reorder: bool = True) -> SynthesisResult:
    """Only the verdict; stops as soon as an initial state is known to be losing."""
    return Solver(spec, semantics, reorder).solve(strategy=False)


__all__ = ["SEMANTICS", "Solver", "SynthesisResult", "check_realizable", "synthesize"]
