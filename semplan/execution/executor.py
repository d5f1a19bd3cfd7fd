"""The executor: run a controller in the simulated world, step by step.

One step executes one controller state: drive to the state's location (the
``move`` primitive), then carry out the actions it switches on, then sample
the sensors and ask the controller for its next state. When the sensors are
sampled and the controller consulted is the synchronisation policy (see
docs/simulation.md); the default waits until the step's move and actions are
complete, so regions crossed on the way are recorded but never reported.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from semplan.errors import Diagnostic, SemplanError
from semplan.execution.context import PASS_CLEARANCE, ActionContext, Planner
from semplan.execution.monitor import RunMonitor
from semplan.execution.primitives import Outcome, known_verbs, primitive
from semplan.execution.scenario import Scenario, ScenarioRuntime, check_scenario
from semplan.execution.trace import StepRecord, Trace
from semplan.execution.world import SimWorld
from semplan.logic.expr import Compare, Value, evaluate, leaves
from semplan.logic.gr1 import Clause, EnumDomain, GR1Spec, Variable
from semplan.motion.regions import MoveGeometry
from semplan.synthesis.controller import ControllerState, Strategy
from semplan.world.model import Floorplan

DEFAULT_MAX_STEPS = 60
#: seconds between two samplings under the periodic policy
SAMPLING_PERIOD = 1.0


@dataclass(frozen=True)
class SyncPolicy:
    name: str
    description: str
    #: cut a move short, sample and consult the controller, whenever A(x, y) changes on the way
    interrupt_on_region_change: bool = False
    #: cut a move short, sample and consult the controller, when a step has lasted this long (seconds)
    period: float | None = None


SYNC_POLICIES = {
    p.name: p
    for p in (
        SyncPolicy(
            "on-completion",
            "sample the sensors and consult the controller when the step's move and actions are complete",
        ),
        SyncPolicy(
            "on-region-change",
            "also stop, sample and consult the controller whenever the robot's region changes during a move",
            interrupt_on_region_change=True,
        ),
        SyncPolicy(
            "periodic",
            f"sample and consult the controller every {SAMPLING_PERIOD:g} s of simulated time, cutting moves short",
            period=SAMPLING_PERIOD,
        ),
    )
}


def location_variable(spec: GR1Spec) -> Variable | None:
    return next((v for v in spec.variables if v.role == "location"), None)


def action_variables(spec: GR1Spec) -> list[Variable]:
    return [v for v in spec.variables if v.role == "action"]


def check_runnable(spec: GR1Spec, floorplan: Floorplan, planner: Planner) -> None:
    """Reject, before anything moves, a spec the world cannot carry out or a goal the robot cannot reach."""
    regions = set(floorplan.region_names)
    location = location_variable(spec)
    if location is not None:
        missing = [r for r in getattr(location.domain, "values", ()) if r not in regions]
        if missing:
            raise SemplanError(
                Diagnostic(f"the spec's region '{missing[0]}' is not in the map {floorplan.path}", location.origin)
            )
    for action in action_variables(spec):
        if primitive(action.verb) is None:
            raise SemplanError(
                Diagnostic(
                    f"no action primitive for the verb '{action.verb}' (action {action.name})",
                    action.origin,
                    hint=f"known verbs: {', '.join(known_verbs())}; add one with register_primitive",
                )
            )
    if location is None:
        return
    start = tuple(floorplan.robot.start)
    for clause in spec.sys_liveness:
        for leaf in leaves(clause.formula):
            if isinstance(leaf, Compare) and leaf.var == location.name and leaf.op == "==" and leaf.value in regions:
                if planner.plan_to_region(start, str(leaf.value), frozenset()) is None:
                    raise SemplanError(
                        Diagnostic(
                            f"goal region '{leaf.value}' cannot be reached from the robot's start {start}"
                            " even with every door open",
                            clause.origin,
                            hint="check the map's walls and furniture around that region",
                        )
                    )


def value_order(spec: GR1Spec) -> dict[str, dict[str, int]]:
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


class Executor:
    """One run of ``strategy`` in ``floorplan`` under ``scenario``; call :meth:`run` once."""

    def __init__(
        self,
        strategy: Strategy,
        floorplan: Floorplan,
        planner: Planner,
        scenario: Scenario | None = None,
        *,
        seed: int = 0,
        max_steps: int = DEFAULT_MAX_STEPS,
        sync: str = "on-completion",
    ):
        if sync not in SYNC_POLICIES:
            raise SemplanError(f"unknown synchronisation policy '{sync}' (known: {', '.join(SYNC_POLICIES)})")
        self.strategy = strategy
        self.spec = strategy.spec
        self.floorplan = floorplan
        self.planner = planner
        self.scenario = scenario or Scenario(name="none")
        self.seed = seed
        self.max_steps = max_steps
        self.policy = SYNC_POLICIES[sync]
        self.location = location_variable(self.spec)
        self.actions = action_variables(self.spec)
        self.geometry = MoveGeometry(floorplan, PASS_CLEARANCE)
        check_scenario(self.scenario, self.spec, floorplan)
        check_runnable(self.spec, floorplan, planner)

    def run(self) -> Trace:
        world = SimWorld.initial(self.floorplan)
        runtime = ScenarioRuntime(self.scenario, self.seed)
        runtime.start(world)
        trace = Trace(
            self.spec.name, self.floorplan.path, self.scenario.name, self.seed, self.policy.name, [], "max-steps",
            f"stopped after {self.max_steps} steps",
        )
        first_events = runtime.fire(world, 0)
        trace.initial_world = world.snapshot()
        inputs = world.sense(self.spec)
        state = self.strategy.initial(inputs)
        monitor = RunMonitor(self.spec)
        if state is None:
            self._stop_on_assumption(trace, self.spec.env_init, inputs, None, "at the start")
        else:
            self._check_start(state, world)
            self._loop(trace, world, runtime, state, first_events, monitor)
        trace.outcome = monitor.outcome(trace.stop, trace.stop_message)
        trace.final_world = world.snapshot()
        trace.openings = list(world.openings)
        trace.object_moves = list(world.object_moves)
        trace.person_moves = list(world.person_moves)
        return trace

    def _check_start(self, state: ControllerState, world: SimWorld) -> None:
        if self.location is None:
            return
        believed = state.values.get(self.location.name)
        if believed != world.region:
            raise SemplanError(
                Diagnostic(
                    f"the controller starts in {believed} but the robot stands in {world.region}"
                    f" (start {tuple(world.pose)} in {self.floorplan.path})",
                    self.location.origin,
                    hint="make the spec's start region agree with the map's robot start",
                )
            )

    def _loop(
        self, trace: Trace, world: SimWorld, runtime: ScenarioRuntime, state: ControllerState, events: list[str],
        monitor: RunMonitor,
    ) -> None:
        #: controller states met since the robot last did anything; meeting one again means a loop of idling
        idle_states: set = set()
        for index in range(self.max_steps):
            record = self._execute(index, world, runtime, state, events, trace.steps[-1].location if trace.steps else None)
            trace.steps.append(record)
            events = []
            stuck = next((o for o in record.outcomes if o.verb == "move" and not o.success and not o.interrupted_in), None)
            if stuck is not None:
                trace.stop = "blocked"
                trace.stop_message = (
                    f"step {index}: could not {stuck.words} ({stuck.note}); the robot is in"
                    f" {world.region} but the controller believes it is in {record.location}"
                )
                return
            broken = monitor.observe_step(record)
            if broken:
                trace.stop = "guarantee-violated"
                trace.stop_message = broken[0].describe()
                return
            inputs = world.sense(self.spec)
            successor = self.strategy.successor(state, inputs)
            if successor is None:
                self._stop_on_assumption(trace, self.spec.env_safety, state.values, inputs, f"after step {index}")
                return
            idle = not (record.moved or record.events or any(o.verb != "stay" and not o.no_effect for o in record.outcomes))
            idle_states = idle_states | {_key(state)} if idle else set()
            state = successor
            timed = any(e.trigger.kind in ("at_time", "at_step") for e in runtime.pending)
            if idle and _key(state) in idle_states and not timed:
                trace.stop = "settled"
                trace.stop_message = (
                    f"from step {index + 1} the controller repeats states in which the robot does nothing,"
                    " and no scripted event is pending"
                )
                return

    def _execute(
        self, index: int, world: SimWorld, runtime: ScenarioRuntime, state: ControllerState, events: list[str],
        believed: str | None,
    ) -> StepRecord:
        """Carry out one controller state; ``believed`` is where the previous state put the robot."""
        period = self.policy.period
        ctx = ActionContext(
            world, self.planner, runtime, index, self.policy.interrupt_on_region_change,
            None if period is None else world.time + period,
            allowed=frozenset(r for r in (believed,) if r is not None), geometry=self.geometry,
        )
        ctx.events.extend(events)
        ctx.events.extend(runtime.fire(world, index))
        start_time = world.time
        outcomes: list[Outcome] = []
        target = state.values.get(self.location.name) if self.location is not None else None
        if target is not None and world.region != target:
            outcomes.append(_perform(ctx, "move", str(target)))
        requested = [v for v in self.actions if state.values.get(v.name)]
        if all(o.success for o in outcomes):  # actions belong where the move was to end
            outcomes.extend(_perform(ctx, v.verb, v.target) for v in requested)
        if not outcomes:
            outcomes.append(_perform(ctx, "stay", None))
        return StepRecord(
            index=index,
            start_time=start_time,
            end_time=world.time,
            controller_state=state.id,
            goal=state.goal,
            location=None if target is None else str(target),
            actual_region=world.region,
            actions=[f"{v.verb} {v.target}" if v.target else v.verb for v in requested],
            sensors={v.name: state.values.get(v.name) for v in self.spec.inputs},
            words=", ".join(o.describe() for o in outcomes),
            outcomes=outcomes,
            path=list(ctx.path),
            times=list(ctx.times),
            regions_crossed=list(ctx.regions_crossed),
            crossed_at=list(ctx.crossed_at),
            events=list(ctx.events),
            memory={v.name: state.values.get(v.name) for v in self.spec.outputs if v.role not in ("location", "action")},
        )

    def _stop_on_assumption(self, trace: Trace, clauses, current, nxt, when: str) -> None:
        broken = violated_assumptions(self.spec, clauses, current, nxt)
        trace.stop = "assumption-violated"
        trace.violated = [describe_clause(c) for c in broken]
        if broken:
            names = "; ".join(f"'{c.text}'" + (f" ({c.origin})" if c.origin else "") for c in broken)
            trace.stop_message = f"{when}, the environment broke the assumption {names}"
        else:
            readings = ", ".join(f"{k}={v}" for k, v in (nxt or current).items())
            trace.stop_message = f"{when}, the controller has no move for the sensor readings {readings}"


def _perform(ctx: ActionContext, verb: str, target: str | None) -> Outcome:
    outcome = primitive(verb)(ctx, target)
    outcome.verb, outcome.target = verb, target
    return outcome


def _key(state: ControllerState) -> tuple:
    return (state.goal, tuple(sorted(state.values.items())))


def simulate(
    strategy: Strategy,
    floorplan: Floorplan,
    planner: Planner,
    scenario: Scenario | None = None,
    *,
    seed: int = 0,
    max_steps: int = DEFAULT_MAX_STEPS,
    sync: str = "on-completion",
) -> Trace:
    """Run ``strategy`` in ``floorplan`` under ``scenario`` and return the trace."""
    return Executor(strategy, floorplan, planner, scenario, seed=seed, max_steps=max_steps, sync=sync).run()
