"""What one run says about the controller, in the few numbers a campaign keeps per run.

The judging itself is the run monitor's (semplan.runtime.monitor): it checks
the robot's guarantees on what the robot actually crossed and did, counts the
goals, and names the liveness assumptions the world never fulfilled. This
module only turns its :class:`RunOutcome` and the trace into a
:class:`RunVerdict`, and says which runs count against the controller.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from semplan.errors import Diagnostic, SemplanError, SourceSpan
from semplan.logic.expr import conj, variables_of
from semplan.logic.gr1 import PARTS, Clause, GR1Spec
from semplan.runtime.monitor import check_trace, first_moment
from semplan.runtime.trace import Trace

#: run outcomes the world, not the controller, is to blame for: an assumption broken, or a
#: liveness assumption never fulfilled within the run (and a rule broken only because a sensor
#: reached the controller late, see RunVerdict.late_violations)
EXCUSED = ("assumption-violated",)
EXCUSED_TASKS = ("waiting",)


@dataclass
class RunVerdict:
    stop: str
    #: the monitor's word for the task: done, not-done, waiting (for the world), derailed
    task: str
    steps: int
    #: simulated seconds the run lasted
    duration: float
    #: per system goal (spec.sys_liveness, in order): how many times it was reached
    goal_counts: list[int]
    #: seconds until every goal had been done (or the --success-when event happened), or None
    task_time: float | None
    #: the task was done (every goal carried out or never needed), or the --success-when event happened, and no
    #: rule was broken
    done: bool = False
    #: it was done at step 0 already: such a run measures nothing (CampaignSummary.measures_nothing)
    done_at_start: bool = False
    #: per system goal: its condition never arose in this run, so it was never needed
    goals_not_needed: list[bool] = field(default_factory=list)
    #: safety guarantees the robot broke: (rule text, file:line:col)
    violations: list[tuple[str, str | None]] = field(default_factory=list)
    #: environment assumptions the generated world broke (the run is excused)
    assumptions: list[tuple[str, str | None]] = field(default_factory=list)
    #: how often the controller was re-entered where the robot really was after a failed move
    reentries: int = 0
    #: safety guarantees broken in the world that held on what the controller was told: a late report's doing
    #: (the run is excused)
    late_violations: list[tuple[str, str | None]] = field(default_factory=list)
    #: those of ``assumptions`` that held on the world's values: the controller's late readings broke them
    late_assumptions: list[tuple[str, str | None]] = field(default_factory=list)
    #: attempts the scenario held up, and the seconds they lost
    delays: int = 0
    delay_seconds: float = 0.0
    #: steps chosen on a late report (the controller was told some input otherwise than the world had it)
    late_steps: int = 0

    @property
    def excused(self) -> bool:
        """The world is to blame for a run that was not done; a run that was done is a success, never excused."""
        return not self.done and (self.stop in EXCUSED or self.task in EXCUSED_TASKS or bool(self.late_violations))

    @property
    def success(self) -> bool:
        return self.done

    def to_json(self) -> dict:
        return {
            "stop": self.stop,
            "task": self.task,
            "steps": self.steps,
            "duration": round(self.duration, 3),
            "goal_counts": self.goal_counts,
            "task_time": None if self.task_time is None else round(self.task_time, 3),
            "violations": [list(v) for v in self.violations],
            "assumptions": [list(a) for a in self.assumptions],
            "reentries": self.reentries,
            "late_violations": [list(v) for v in self.late_violations],
            "late_assumptions": [list(a) for a in self.late_assumptions],
            "delays": self.delays,
            "delay_seconds": round(self.delay_seconds, 3),
            "late_steps": self.late_steps,
            "success": self.success,
            "excused": self.excused,
            "done_at_start": self.done_at_start,
            "goals_not_needed": self.goals_not_needed,
        }


def evaluate_run(spec: GR1Spec, trace: Trace, success_when: Clause | None = None) -> RunVerdict:
    """The verdict of one finished run (the runtime's monitor outcome, or a fresh check of the trace).

    With ``success_when`` the run succeeded when that event held at some moment, unless it broke a rule;
    without it, when the task was done (a run blocked after that included).
    """
    outcome = trace.outcome or check_trace(spec, trace)
    if success_when is None:
        done_at = outcome.done_at
    else:
        moment = None if trace.stop == "guarantee-violated" else first_moment(spec, trace, success_when)
        done_at = None if moment is None else (moment.step, moment.time)
    violation = outcome.violation
    broken = [(violation.clause.text, str(violation.clause.origin) if violation.clause.origin else None)] if violation else []
    held_up = [o.delay for step in trace.steps for o in step.outcomes if o.delay]
    late = bool(violation and violation.late)
    return RunVerdict(
        stop=trace.stop,
        task=outcome.task,
        steps=len(trace.steps),
        duration=trace.steps[-1].end_time if trace.steps else 0.0,
        # a conditional goal counts the times it was carried out, not the moments its condition was false
        goal_counts=[g.times if g.met is None else g.met for g in outcome.goals],
        task_time=None if done_at is None else done_at[1],
        done=done_at is not None,
        done_at_start=done_at is not None and done_at[0] == 0,
        goals_not_needed=[g.status == "not-needed" for g in outcome.goals],
        violations=[] if late else broken,
        assumptions=[(v.get("text", ""), v.get("origin")) for v in trace.violated],
        reentries=len(trace.reentries),
        late_violations=broken if late else [],
        late_assumptions=[(v.get("text", ""), v.get("origin")) for v in trace.violated if v.get("late")],
        delays=len(held_up),
        delay_seconds=sum(held_up),
        late_steps=sum(1 for step in trace.steps if step.late),
    )


#: how ``--success-when`` is named in its errors, as a file would be
SUCCESS_OPTION = "--success-when"
#: the rule the event is compiled as, after the spec's own rules (only its formula is kept)
_EVENT_RULE = "infinitely often "


def success_event(text: str, spec: GR1Spec, source: str, spec_path: str, map_path: str | None = None) -> Clause:
    """``--success-when TEXT``: a formula over the spec's variables, written and compiled as the spec's rules are.

    ``source`` is the spec's text: the event is compiled as one more rule after it, so it means there what it
    would mean in the spec; an error in it is reported at ``--success-when:1:COL`` under the text.
    """
    from semplan.spec import compile_text

    def error(message: str, col: int = 1, hint: str | None = None) -> SemplanError:
        return SemplanError(Diagnostic(message, SourceSpan(SUCCESS_OPTION, 1, max(col, 1)), hint=hint, source_text=text))

    if not text.strip():
        raise error("the event is empty", hint='name what counts as success, e.g. --success-when "served"')
    if "\n" in text or "\r" in text:
        raise error("the event must be one line", text.replace("\r", "\n").index("\n") + 1)
    body = source if source.endswith("\n") else source + "\n"
    line, home = body.count("\n") + 1, Path(spec_path).resolve()

    def on_event_line(span: SourceSpan | None) -> bool:
        return span is not None and span.line == line and Path(span.file).resolve() == home

    try:
        compiled = compile_text(body + _EVENT_RULE + text + "\n", spec_path, map_path)
    except SemplanError as exc:
        ours = [d for d in exc.diagnostics if on_event_line(d.span)]
        if not ours:
            raise
        first = ours[0]
        raise error(first.message, first.span.col - len(_EVENT_RULE), first.hint) from None
    found = [c.formula for part in PARTS for c in compiled.part(part) if on_event_line(c.origin)]
    if not found:
        raise error("the event compiles to no formula the runs can be judged by")
    formula = conj(found)
    known = {v.name for v in spec.variables}
    unknown = sorted({name for name, _ in variables_of(formula)} - known)
    if unknown:
        why = {d["name"]: d["why"] for d in spec.metadata.get("left_out", ())}
        reason = f" ({why[unknown[0]]})" if unknown[0] in why else ""
        raise error(f"'{unknown[0]}' is not a variable of the spec{reason}, so the runs do not record it",
                    text.find(unknown[0]) + 1, hint="success can only be judged on what the spec reads")
    return Clause(formula, SourceSpan(SUCCESS_OPTION, 1, 1), text)
