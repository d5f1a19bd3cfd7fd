"""What one run says about the controller: goals reached and when, rules broken, assumptions the world broke.

The campaign reads a run only through :func:`evaluate_run`, which returns a
:class:`RunVerdict`; the checks are made on what the robot actually did, not
on the controller's belief: the location is A(x, y) of the pose, every region
entered on the way counts, and an action counts when its primitive ran.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from semplan.execution.executor import value_order
from semplan.execution.trace import StepRecord, Trace
from semplan.logic.expr import evaluate, has_primed
from semplan.logic.gr1 import Clause
from semplan.synthesis.controller import ExplicitController

#: how a run ended when the world, not the controller, is to blame: it does not count against the controller
EXCUSED = ("assumption-violated",)


@dataclass
class RunVerdict:
    stop: str
    steps: int
    #: simulated seconds the run lasted
    duration: float
    #: per system goal (spec.sys_liveness, in order): how many steps ended with it holding
    goal_counts: list[int]
    #: seconds until every goal had held at least once (the task was done), or None
    task_time: float | None
    #: safety guarantees the robot broke: (rule text, file:line:col), once per rule
    violations: list[tuple[str, str | None]] = field(default_factory=list)
    #: environment assumptions the generated world broke (the run is excused)
    assumptions: list[tuple[str, str | None]] = field(default_factory=list)

    @property
    def excused(self) -> bool:
        return self.stop in EXCUSED

    @property
    def success(self) -> bool:
        """The task was done and no guarantee broken; a blocked run fails even after the goal."""
        return self.task_time is not None and not self.violations and self.stop not in ("blocked",) + EXCUSED

    def to_json(self) -> dict:
        return {
            "stop": self.stop,
            "steps": self.steps,
            "duration": round(self.duration, 3),
            "goal_counts": self.goal_counts,
            "task_time": None if self.task_time is None else round(self.task_time, 3),
            "violations": [list(v) for v in self.violations],
            "assumptions": [list(a) for a in self.assumptions],
            "success": self.success,
            "excused": self.excused,
        }


class RunEvaluator:
    """Evaluates traces of one controller; the clauses are sorted once, not per run."""

    def __init__(self, controller: ExplicitController):
        spec = controller.spec
        self.controller = controller
        self.spec = spec
        self.order = value_order(spec)
        self.location = next((v.name for v in spec.variables if v.role == "location"), None)
        self.actions = {f"{v.verb} {v.target}" if v.target else v.verb: v.name for v in spec.variables if v.role == "action"}
        #: safety guarantees about one moment (no next): these can be checked at every region crossed
        self.invariants = [c for c in spec.sys_safety if not has_primed(c.formula)]

    def evaluate(self, trace: Trace) -> RunVerdict:
        goals = self.spec.sys_liveness
        counts = [0] * len(goals)
        task_time: float | None = None
        broken: dict[str, tuple[str, str | None]] = {}
        for record in trace.steps:
            for values in self._moments(record):
                for clause in self.invariants:
                    if _describe(clause) not in broken and self._holds(clause, values) is False:
                        broken[_describe(clause)] = (clause.text, str(clause.origin) if clause.origin else None)
            at_end = self._actual(record, record.actual_region, done=True)
            for i, clause in enumerate(goals):
                if self._holds(clause, at_end):
                    counts[i] += 1
            if task_time is None and counts and all(counts):
                task_time = record.end_time
        return RunVerdict(
            stop=trace.stop,
            steps=len(trace.steps),
            duration=trace.steps[-1].end_time if trace.steps else 0.0,
            goal_counts=counts,
            task_time=task_time,
            violations=list(broken.values()),
            assumptions=[(v.get("text", ""), v.get("origin")) for v in trace.violated],
        )

    def _moments(self, record: StepRecord):
        """The valuations the world went through in the step: each region entered, then the end."""
        for region in record.regions_crossed:
            yield self._actual(record, region, done=False)
        yield self._actual(record, record.actual_region, done=True)

    def _actual(self, record: StepRecord, region: str | None, done: bool) -> dict:
        """The step's values with the real location, and the actions on only if their primitive ran."""
        values = dict(self.controller.state(record.controller_state).values)
        if self.location is not None and region is not None:
            values[self.location] = region
        performed = {o.words for o in record.outcomes if o.verb not in ("move", "stay")} if done else set()
        for words, name in self.actions.items():
            values[name] = words in performed
        return values

    def _holds(self, clause: Clause, values: dict) -> bool | None:
        try:
            return bool(evaluate(clause.formula, values, None, self.order))
        except (KeyError, ValueError):
            return None


def _describe(clause: Clause) -> str:
    return f"{clause.text}@{clause.origin}"
