"""The run monitor: does the world keep the spec's promises, and was the task done?

The controller satisfies the spec on its own propositions; the world may not.
A move can pass a region the controller never chose, an action may be done
elsewhere than the controller believes. The monitor reads a run as it really
happened, as a sequence of :class:`Moment` s (one per region the robot entered,
the last of a step with the actions that succeeded), and checks on it

* the robot's safety guarantees (and initial conditions): a false one is a
  :class:`Violation`, with the rule, the step, the time and the point;
* the robot's goals: how often each was reached, and when first;
* the environment's liveness assumptions: whether the world ever fulfilled
  each, so a run that never reached a goal can say what it was waiting for.

It works on :class:`semplan.execution.trace.StepRecord` s only, so the executor
feeds it step by step (and stops at the first violation), and any finished
trace can be checked again the same way (:func:`check_trace`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from semplan.logic.expr import Implies, Not, Value, evaluate, has_primed, variables_of
from semplan.logic.gr1 import Clause, EnumDomain, GR1Spec

#: judgements a monitor remembers before it starts over (see RunMonitor._false)
MAX_JUDGEMENTS = 100_000
#: the value of a variable a moment does not know, in a remembered judgement's key
_UNKNOWN = object()

#: how a run can end, and which endings are the environment's or the world's fault
DERAILED = ("assumption-violated", "blocked", "guarantee-violated", "robot-fault", "interrupted")


@dataclass(frozen=True)
class Moment:
    """What held in the world at one moment: every variable (location = the actual region), where, when."""

    step: int
    values: Mapping[str, Value]
    point: tuple[float, float]
    time: float
    #: the inputs the controller had a late report of at this moment (the values above are the world's)
    stale: frozenset[str] = frozenset()


@dataclass(frozen=True)
class Violation:
    """A robot rule the world broke."""

    clause: Clause
    step: int
    point: tuple[float, float]
    time: float
    region: str | None
    #: the rule held on what the controller was told: it broke only because these inputs reached it late
    late: tuple[str, ...] = ()

    def describe(self) -> str:
        where = f" ({self.clause.origin})" if self.clause.origin else ""
        x, y = self.point
        cause = (f"; it held on what the controller was told: the robot reported {', '.join(self.late)} late"
                 if self.late else "")
        return (f"step {self.step}: the robot broke '{self.clause.text}'{where} at ({x:.2f}, {y:.2f})"
                f" in {self.region}, t={self.time:.1f}s{cause}")

    def to_json(self) -> dict:
        return {
            "text": self.clause.text,
            "origin": str(self.clause.origin) if self.clause.origin else None,
            "step": self.step,
            "point": [round(self.point[0], 4), round(self.point[1], 4)],
            "time": round(self.time, 3),
            "region": self.region,
            **({"late": list(self.late)} if self.late else {}),
        }


@dataclass
class Tally:
    """How often a liveness clause (a goal or a fairness assumption) held in the run."""

    clause: Clause
    #: how many times it became true (a stretch of moments where it holds counts once)
    times: int = 0
    first_step: int | None = None
    first_time: float | None = None
    #: for a conditional goal "when C, P" (C -> P), which GR(1) counts as held whenever C is false:
    #: how many times C and P held together, and the first; None for other clauses
    met: int | None = None
    first_met_step: int | None = None
    first_met_time: float | None = None
    _holding: bool = field(default=False, repr=False)
    _meeting: bool = field(default=False, repr=False)

    def note(self, holds: bool, moment: Moment, met: bool = False) -> None:
        if holds and not self._holding:
            self.times += 1
            if self.first_step is None:
                self.first_step, self.first_time = moment.step, moment.time
        self._holding = holds
        if self.met is not None:
            if met and not self._meeting:
                self.met += 1
                if self.first_met_step is None:
                    self.first_met_step, self.first_met_time = moment.step, moment.time
            self._meeting = met

    def describe(self) -> str:
        where = f" ({self.clause.origin})" if self.clause.origin else ""
        return f"'{self.clause.text}'{where}"

    def to_json(self) -> dict:
        return {
            "text": self.clause.text,
            "origin": str(self.clause.origin) if self.clause.origin else None,
            "times": self.times,
            "first_step": self.first_step,
            "first_time": None if self.first_time is None else round(self.first_time, 3),
            "met": self.met,
            "first_met_step": self.first_met_step,
            "first_met_time": None if self.first_met_time is None else round(self.first_met_time, 3),
        }


@dataclass
class RunOutcome:
    """Whether the task was done: ``done``, ``not-done``, ``waiting`` (for the environment) or ``derailed``."""

    task: str
    message: str
    goals: list[Tally]
    #: environment liveness assumptions the world never fulfilled
    waiting_for: list[Tally]
    violation: Violation | None = None

    @property
    def exit_code(self) -> int:
        """0 when the run kept the spec's promises (a task waiting on the environment included), else 1."""
        return 1 if self.task in ("not-done", "derailed") else 0

    def to_json(self) -> dict:
        return {
            "task": self.task,
            "message": self.message,
            "goals": [g.to_json() for g in self.goals],
            "waiting_for": [w.to_json() for w in self.waiting_for],
            "violation": self.violation.to_json() if self.violation else None,
        }


def moments(spec: GR1Spec, record, told: bool = False) -> list[Moment]:
    """The moments of one step: one per region entered, the last one with the actions that succeeded.

    A step in which the robot entered no region is one moment where it stands.
    Inputs are the world's when the step was chosen: those the controller saw,
    with the late reports put right (``record.late``); with ``told``, what the
    controller was told. Memory is the controller's.
    """
    base = dict(record.sensors) | dict(record.memory)
    if not told:
        base |= record.late
    stale = frozenset(record.late)
    location = next((v.name for v in spec.variables if v.role == "location"), None)
    actions = [v for v in spec.variables if v.role == "action"]
    done = {(o.verb, o.target) for o in record.outcomes if o.success}
    off = {v.name: False for v in actions}
    entries = list(zip(record.regions_crossed, record.crossed_at)) or [(record.actual_region, 0)]
    found = []
    for number, (region, at) in enumerate(entries):
        last = number == len(entries) - 1
        values = base | off
        if location is not None:
            values[location] = region
        if last:
            values |= {v.name: (v.verb, v.target) in done for v in actions}
        index = len(record.path) - 1 if last and done else at
        found.append(Moment(record.index, values, tuple(record.path[index]), record.times[index], stale))
    return found


class RunMonitor:
    """Feed it the steps of a run in order (:meth:`observe_step`); ask :meth:`outcome` at the end."""

    def __init__(self, spec: GR1Spec):
        self.spec = spec
        self.order = {v.name: {x: i for i, x in enumerate(v.domain.values)}
                      for v in spec.variables if isinstance(v.domain, EnumDomain)}
        self.location = next((v.name for v in spec.variables if v.role == "location"), None)
        self.goals = [Tally(c, met=0 if isinstance(c.formula, Implies) else None) for c in spec.sys_liveness]
        #: per conditional goal, "not C" as a clause of its own (kept, so its remembered judgements stay its own)
        self._unmet = {id(g): Clause(Not(g.clause.formula.left)) for g in self.goals if g.met is not None}
        self.fairness = [Tally(c) for c in spec.env_liveness]
        self.violations: list[Violation] = []
        self._last: Moment | None = None
        #: the last moment as the controller was told it (the same object as ``_last`` when nothing was late)
        self._last_told: Moment | None = None
        #: per clause, the variables it reads now and next; judgements are remembered by their values
        self._reads: dict[int, tuple[tuple[str, ...], tuple[str, ...]]] = {}
        self._judged: dict[tuple, bool] = {}

    def observe_step(self, record) -> list[Violation]:
        """Check one step; the violations it found (also kept in ``violations``)."""
        found = []
        told = moments(self.spec, record, told=True) if record.late else None
        for number, moment in enumerate(moments(self.spec, record)):
            found += self.observe(moment, told[number] if told else None)
        return found

    def observe(self, moment: Moment, told: Moment | None = None) -> list[Violation]:
        """Check one moment of the world; ``told`` is the same moment as the controller was told it, when they differ."""
        previous, self._last = self._last, moment
        told_before, self._last_told = self._last_told, told or moment
        if previous is None:
            broken = [c for c in self.spec.sys_init if self._false(c, moment.values, None)]
        else:
            broken = [c for c in self.spec.sys_safety if self._false(c, previous.values, moment.values)]
        found = [Violation(c, moment.step, moment.point, moment.time, moment.values.get(self.location),
                           self._late_cause(c, previous, moment, told_before, told or moment)) for c in broken]
        self.violations += found
        for tally in self.goals + self.fairness:
            primed = has_primed(tally.clause.formula)
            if primed and previous is None:
                tally.note(False, moment)
                continue
            now, later = (previous.values, moment.values) if primed else (moment.values, None)
            holds = not self._false(tally.clause, now, later)
            unmet = self._unmet.get(id(tally))
            tally.note(holds, moment, met=holds and unmet is not None and self._false(unmet, now, later))
        return found

    def _late_cause(self, clause: Clause, previous: Moment | None, moment: Moment, told_before: Moment | None,
                    told: Moment) -> tuple[str, ...]:
        """The inputs reported late, when ``clause`` holds on what the controller was told; else ()."""
        if told is moment and told_before is previous:
            return ()
        if previous is None:
            holds = not self._false(clause, told.values, None)
        else:
            holds = not self._false(clause, told_before.values, told.values)
        return tuple(sorted(moment.stale | (previous.stale if previous else frozenset()))) if holds else ()

    def _false(self, clause: Clause, current: Mapping[str, Value], nxt: Mapping[str, Value] | None) -> bool:
        """False for sure; a clause about values the run does not know is not judged.

        A run meets the same values again and again (a robot waiting, a door
        that stays shut), so each judgement is remembered by the values of
        the variables the clause reads.
        """
        reads = self._reads.get(id(clause))
        if reads is None:
            support = variables_of(clause.formula)
            reads = self._reads[id(clause)] = (tuple(sorted(n for n, primed in support if not primed)),
                                               tuple(sorted(n for n, primed in support if primed)))
        now, later = reads
        key = (id(clause), tuple(current.get(n, _UNKNOWN) for n in now),
               None if nxt is None else tuple(nxt.get(n, _UNKNOWN) for n in later))
        judged = self._judged.get(key)
        if judged is None:
            try:
                judged = not evaluate(clause.formula, current, nxt, self.order)
            except (KeyError, ValueError):
                judged = False
            if len(self._judged) >= MAX_JUDGEMENTS:
                self._judged.clear()
            self._judged[key] = judged
        return judged

    def outcome(self, stop: str, stop_message: str = "") -> RunOutcome:
        """What the run achieved, given how it stopped."""
        missed = [g for g in self.goals if not g.times]
        waiting = [f for f in self.fairness if not f.times]
        violation = self.violations[0] if self.violations else None
        goals = ", ".join(g.describe() for g in missed)
        if stop in DERAILED:
            never = f"; goal {goals} never reached" if missed else ""
            return RunOutcome("derailed", f"the run stopped early ({stop}){never}", self.goals, waiting, violation)
        if not missed:
            return RunOutcome("done", "every goal was reached", self.goals, waiting)
        if waiting:
            names = ", ".join(w.describe() for w in waiting)
            return RunOutcome("waiting", f"goal {goals} never reached: waiting for {names},"
                              " which the scenario never made true", self.goals, waiting)
        return RunOutcome("not-done", f"goal {goals} never reached", self.goals, waiting)


def check_trace(spec: GR1Spec, trace) -> RunOutcome:
    """Check a finished trace again, as the executor's monitor did while it ran."""
    monitor = RunMonitor(spec)
    for record in trace.steps:
        if monitor.observe_step(record):
            break
    return monitor.outcome(trace.stop, trace.stop_message)
