"""The run monitor: does the world keep the spec's promises, and was the task done?

The controller satisfies the spec on its own propositions; the world may not.
A move can pass a region the controller never chose, an action may be done
elsewhere than the controller believes. The monitor reads a run as it really
happened, as a sequence of :class:`Moment` s (one per region the robot entered,
the last of a step with the actions that succeeded), and checks on it

* the robot's safety guarantees (and initial conditions): a false one is a
  :class:`Violation`, with the rule, the step, the time and the point;
* the robot's goals: how often each was reached, and when first; for a
  conditional goal "when C, P", whether it was carried out (C and P together)
  or its condition never arose;
* the environment's liveness assumptions: when the world last fulfilled each,
  so a run that never did a goal can say which assumption it was waiting for.

A run is ``done`` only when every goal was carried out or its condition never
arose, and, when it settled into a loop of idling, every goal holds somewhere
in that loop (else the infinite run the loop stands for misses the goal).

It works on :class:`semplan.runtime.trace.StepRecord` s only, so the runtime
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
#: early stops that break the spec's contract: the run is derailed even when every goal had been done before
BROKEN = ("assumption-violated", "guarantee-violated")
#: what a goal's ``status`` says at the end of a run
GOAL_STATUSES = {
    "reached": "an unconditional goal that held at least once",
    "carried-out": "a conditional goal 'when C, P' whose P held together with C at least once",
    "not-needed": "a conditional goal whose condition C never arose",
    "owed": "never reached, or its condition arose and it was never carried out",
    "not-served-in-loop": "done before, but false throughout the idle loop a settled run ended in",
}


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
    #: the last step in which it held at some moment
    last_step: int | None = None
    #: for a conditional goal: the first step its condition C held, and when (None: C never arose)
    condition_step: int | None = None
    condition_time: float | None = None
    #: the verdict on this goal at the end of the run (RunMonitor.outcome): GOAL_STATUSES
    status: str = ""
    #: for a goal ``owed`` at the end: the step from which it was owed and not done
    owed_from: int | None = None
    _holding: bool = field(default=False, repr=False)
    _meeting: bool = field(default=False, repr=False)

    def note(self, holds: bool, moment: Moment, met: bool = False, condition: bool = False) -> None:
        if holds:
            self.last_step = moment.step
        if holds and not self._holding:
            self.times += 1
            if self.first_step is None:
                self.first_step, self.first_time = moment.step, moment.time
        self._holding = holds
        if self.met is not None:
            if condition and self.condition_step is None:
                self.condition_step, self.condition_time = moment.step, moment.time
            if met and not self._meeting:
                self.met += 1
                if self.first_met_step is None:
                    self.first_met_step, self.first_met_time = moment.step, moment.time
            self._meeting = met

    def judge(self, loop_from: int | None) -> None:
        """Set ``status`` and ``owed_from``; ``loop_from`` is the first step of the idle loop a settled run ended in."""
        if self.met is None:
            self.status, self.owed_from = ("reached", None) if self.times else ("owed", 0)
        elif self.met:
            self.status, self.owed_from = "carried-out", None
        elif self.condition_step is None:
            self.status, self.owed_from = "not-needed", None
        else:
            self.status, self.owed_from = "owed", self.condition_step
        if self.owed_from is None and loop_from is not None and (self.last_step is None or self.last_step < loop_from):
            self.status, self.owed_from = "not-served-in-loop", 0 if self.last_step is None else self.last_step + 1

    @property
    def owed(self) -> bool:
        return self.owed_from is not None

    @property
    def done_at(self) -> tuple[int, float] | None:
        """The step and time at which this goal was first done: reached, or carried out when its condition held."""
        if self.met is None:
            return None if self.first_step is None else (self.first_step, self.first_time)
        return None if self.first_met_step is None else (self.first_met_step, self.first_met_time)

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
            "condition_step": self.condition_step,
            "condition_time": None if self.condition_time is None else round(self.condition_time, 3),
            "last_step": self.last_step,
            "status": self.status,
            "owed_from": self.owed_from,
        }


@dataclass
class RunOutcome:
    """Whether the task was done: ``done``, ``not-done``, ``waiting`` (for the environment) or ``derailed``."""

    task: str
    message: str
    goals: list[Tally]
    #: the environment liveness assumptions the world did not fulfil while a goal was owed (for a task not done),
    #: or never fulfilled at all (for a task done)
    waiting_for: list[Tally]
    violation: Violation | None = None
    #: the run stopped before its end (blocked, a robot fault, Ctrl-C), even if the task had been done before
    stopped_early: bool = False

    @property
    def exit_code(self) -> int:
        """0 only when the task was done and the run ran to its end; waiting, not-done, derailed or blocked is 1."""
        return 0 if self.task == "done" and not self.stopped_early else 1

    @property
    def done_at(self) -> tuple[int, float] | None:
        """The step and time by which every goal had been done (goals never needed do not count), or None."""
        if self.task != "done":
            return None
        times = [g.done_at for g in self.goals if g.done_at is not None]
        return max(times) if times else (0, 0.0)

    def to_json(self) -> dict:
        done = self.done_at
        return {
            "task": self.task,
            "message": self.message,
            "goals": [g.to_json() for g in self.goals],
            "waiting_for": [w.to_json() for w in self.waiting_for],
            "violation": self.violation.to_json() if self.violation else None,
            "stopped_early": self.stopped_early,
            "done_step": None if done is None else done[0],
            "done_time": None if done is None else round(done[1], 3),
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
        self.order = value_order(spec)
        self.location = next((v.name for v in spec.variables if v.role == "location"), None)
        self.goals = [Tally(c, met=0 if isinstance(c.formula, Implies) else None) for c in spec.sys_liveness]
        #: per conditional goal, "not C" as a clause of its own (kept, so its remembered judgements stay its own)
        self._unmet = {id(g): Clause(Not(g.clause.formula.left)) for g in self.goals if g.met is not None}
        self.fairness = [Tally(c) for c in spec.env_liveness]
        self.violations: list[Violation] = []
        #: the assumption ({"text", "origin"}) the controller said its last step waited for, when it said so
        self.waited_for: dict | None = None
        self._last: Moment | None = None
        #: the last moment as the controller was told it (the same object as ``_last`` when nothing was late)
        self._last_told: Moment | None = None
        #: per clause, the variables it reads now and next; judgements are remembered by their values
        self._reads: dict[int, tuple[tuple[str, ...], tuple[str, ...]]] = {}
        self._judged: dict[tuple, bool] = {}

    def observe_step(self, record) -> list[Violation]:
        """Check one step; the violations it found (also kept in ``violations``)."""
        found = []
        self.waited_for = getattr(record, "waiting_for", None)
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
            condition = unmet is not None and self._false(unmet, now, later)
            tally.note(holds, moment, met=holds and condition, condition=condition)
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

    def outcome(self, stop: str, stop_message: str = "", loop_from: int | None = None) -> RunOutcome:
        """What the run achieved, given how it stopped; ``loop_from``: the first step of a settled run's idle loop."""
        if stop == "settled" and loop_from is None and self._last is not None:
            loop_from = self._last.step  # a trace from before loops were recorded: its last step is in the loop
        loop = loop_from if stop == "settled" else None
        for goal in self.goals:
            goal.judge(loop)
        owed = [g for g in self.goals if g.owed]
        violation = self.violations[0] if self.violations else None
        early = stop in DERAILED
        if stop in BROKEN or (early and owed):
            never = f"; goal {_names(owed)} never done" if owed else ""
            return RunOutcome("derailed", f"the run stopped early ({stop}){never}", self.goals,
                              [f for f in self.fairness if not f.times], violation, early)
        if not owed:
            return RunOutcome("done", _done_message(self.goals, stop if early else None), self.goals,
                              [f for f in self.fairness if not f.times], stopped_early=early)
        since = loop if loop is not None else min(g.owed_from for g in owed)
        waiting = self._waiting_for([f for f in self.fairness if f.last_step is None or f.last_step < since])
        missed = "; ".join(_owed_words(g, loop) for g in owed)
        if not waiting:
            return RunOutcome("not-done", f"goal {missed}", self.goals, [])
        if all(f.last_step is None for f in waiting):
            kept = "which the scenario never made true"
        else:
            kept = f"which the scenario has not made true since step {max(f.last_step or 0 for f in waiting) + 1}"
        if loop is not None:
            kept += f"; the run settled into a loop of idling from step {loop}, so it never will"
        return RunOutcome("waiting", f"goal {missed}: waiting for {_names(waiting)}, {kept}", self.goals, waiting)

    def _waiting_for(self, unkept: list[Tally]) -> list[Tally]:
        """Of the assumptions not kept while a goal was owed, the one the controller said it waited for, if it did."""
        said = self.waited_for
        named = [f for f in unkept if said is not None and f.clause.text == said.get("text")
                 and (str(f.clause.origin) if f.clause.origin else None) == said.get("origin")]
        return named or unkept


def _names(tallies: list[Tally]) -> str:
    return ", ".join(t.describe() for t in tallies)


def _owed_words(goal: Tally, loop: int | None) -> str:
    """Why a goal owed at the end is not done, in words."""
    if goal.status == "not-served-in-loop":
        return f"{goal.describe()} does not hold in the idle loop the run settled in (from step {loop})"
    if goal.met is None:
        return f"{goal.describe()} never reached"
    return f"{goal.describe()} never carried out (its condition held from step {goal.condition_step})"


def _done_message(goals: list[Tally], early: str | None) -> str:
    """The task line of a done run: which goals were done and which were never needed."""
    unneeded = [g for g in goals if g.status == "not-needed"]
    if not goals:
        text = "the spec has no goals"
    elif len(unneeded) == len(goals):
        text = "no goal was needed: the condition of every goal never arose"
    elif unneeded:
        text = f"every goal was reached, except {_names(unneeded)}, whose condition never arose"
    else:
        text = "every goal was reached"
    return text + (f", before the run stopped ({early})" if early else "")


def value_order(spec: GR1Spec) -> dict[str, dict[Value, int]]:
    """Each enumeration's values in their order, which comparisons of enumeration values follow."""
    return {v.name: {x: i for i, x in enumerate(v.domain.values)} for v in spec.variables if isinstance(v.domain, EnumDomain)}


def violated_assumptions(
    spec: GR1Spec, clauses: tuple[Clause, ...], current: Mapping[str, Value], nxt: Mapping[str, Value] | None
) -> list[Clause]:
    """The clauses false for this (state, next inputs); clauses about unknown values are skipped."""
    order = value_order(spec)
    broken = []
    for clause in clauses:
        try:
            holds = evaluate(clause.formula, current, nxt, order)
        except (KeyError, ValueError):
            continue
        if not holds:
            broken.append(clause)
    return broken


def describe_clause(clause: Clause) -> dict:
    return {"text": clause.text, "origin": str(clause.origin) if clause.origin else None}


def first_moment(spec: GR1Spec, trace, event: Clause) -> Moment | None:
    """The first moment of ``trace`` at which ``event`` held for sure, on the world's values (a campaign's
    ``--success-when``); a formula about the next state is judged on each pair of moments."""
    order = value_order(spec)
    primed = has_primed(event.formula)
    previous = None
    for record in trace.steps:
        for moment in moments(spec, record):
            if previous is not None or not primed:
                now, later = (previous.values, moment.values) if primed else (moment.values, None)
                try:
                    if evaluate(event.formula, now, later, order):
                        return moment
                except (KeyError, ValueError):
                    pass
            previous = moment
    return None


def check_trace(spec: GR1Spec, trace) -> RunOutcome:
    """Check a finished trace again, as the runtime's monitor did while it ran."""
    monitor = RunMonitor(spec)
    for record in trace.steps:
        if monitor.observe_step(record):
            break
    return monitor.outcome(trace.stop, trace.stop_message, getattr(trace, "loop_from", None))
