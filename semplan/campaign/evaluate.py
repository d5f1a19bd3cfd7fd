"""What one run says about the controller, in the few numbers a campaign keeps per run.

The judging itself is the run monitor's (semplan.execution.monitor): it checks
the robot's guarantees on what the robot actually crossed and did, counts the
goals, and names the liveness assumptions the world never fulfilled. This
module only turns its :class:`RunOutcome` and the trace into a
:class:`RunVerdict`, and says which runs count against the controller.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from semplan.execution.monitor import check_trace
from semplan.execution.trace import Trace
from semplan.logic.gr1 import GR1Spec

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
    #: seconds until every goal had been reached at least once (the task was done), or None
    task_time: float | None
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
        return self.stop in EXCUSED or self.task in EXCUSED_TASKS or bool(self.late_violations)

    @property
    def success(self) -> bool:
        return self.task == "done"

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
        }


def evaluate_run(spec: GR1Spec, trace: Trace) -> RunVerdict:
    """The verdict of one finished run (the executor's monitor outcome, or a fresh check of the trace)."""
    outcome = trace.outcome or check_trace(spec, trace)
    firsts = [g.first_time for g in outcome.goals]
    done = bool(firsts) and all(t is not None for t in firsts)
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
        task_time=max(firsts) if done else None,
        violations=[] if late else broken,
        assumptions=[(v.get("text", ""), v.get("origin")) for v in trace.violated],
        reentries=len(trace.reentries),
        late_violations=broken if late else [],
        late_assumptions=[(v.get("text", ""), v.get("origin")) for v in trace.violated if v.get("late")],
        delays=len(held_up),
        delay_seconds=sum(held_up),
        late_steps=sum(1 for step in trace.steps if step.late),
    )
