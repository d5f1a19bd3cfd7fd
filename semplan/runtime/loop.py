"""The runtime: follow a controller on a ``Robot``, step by step.

One step executes one controller state: the robot moves to the state's
location, then carries out the actions the state switches on; then the
sensors are sampled and the controller is asked for its next state. While an
action runs the runtime polls it, records what the robot observes, applies the
synchronisation policy (cancelling a move that entered another region, or
that outlasted the sampling period), and cancels an action that outlasts its
timeout. After a move that failed, the controller is re-entered where the
robot really is, when that state is winning (docs/simulation.md, "Re-entry
after a failed move"). A broken environment assumption, a robot fault or Ctrl-C end the run
with the robot stopped and the reason in the trace (docs/robots.md).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Protocol

from semplan.errors import Diagnostic, SemplanError
from semplan.logic.expr import Value
from semplan.logic.gr1 import action_variables, location_variable
from semplan.motion.path import Planner
from semplan.motion.regions import MoveGeometry
from semplan.motion.travel import TravelCost
from semplan.runtime.monitor import RunMonitor, describe_clause, violated_assumptions
from semplan.runtime.policies import DEFAULT_MAX_STEPS, GOAL_ORDERS, SYNC_POLICIES
from semplan.runtime.robot import CANCELLED, FAILED, SUCCEEDED, ActionHandle, ActionStatus, Observation, Robot, RobotFault
from semplan.runtime.trace import Outcome, Reentry, StepRecord, Trace
from semplan.synthesis.controller import ControllerState, Strategy
from semplan.synthesis.scheduler import GoalScheduler
from semplan.world.model import Floorplan

#: seconds of the run's clock an action may take before it is cancelled, unless the robot says otherwise
DEFAULT_ACTION_TIMEOUT = 120.0
#: wall-clock seconds between two polls of a running action
POLL_INTERVAL = 0.02
#: wall-clock seconds a cancelled action has to confirm that it stopped
CANCEL_WAIT = 2.0


def scheduled(strategy: Strategy, goal_order: str, floorplan: Floorplan | None, planner: Planner | None,
              geometry: MoveGeometry | None = None) -> Strategy:
    """``strategy`` with its goals served as ``goal_order`` says, for one run (``geometry``: the robot's, to share).

    ``shortest``: pending goals in the order of least travel on the roadmap,
    urgent ones first, never idling while another goal can progress;
    ``listed``: the same, but pending goals in listing order; ``counter``: the
    GR(1) goal counter alone. A strategy that cannot be re-targeted (an
    explicit machine holds only the goals it reaches) keeps its counter.
    """
    if goal_order not in GOAL_ORDERS:
        raise SemplanError(f"unknown goal order '{goal_order}' (known: {', '.join(GOAL_ORDERS)})")
    if goal_order == "counter" or not hasattr(strategy, "retarget"):
        return strategy
    location = location_variable(strategy.spec)
    metric = goal_order == "shortest" and location is not None and floorplan is not None and planner is not None
    return GoalScheduler(strategy, TravelCost(floorplan, planner, location.name, geometry) if metric else None)


class RunRecorder(Protocol):
    """Something that keeps the run as it happens (semplan.runtime.record.McapRecorder)."""

    def step(self, record: StepRecord, state: ControllerState) -> None: ...

    def finish(self, trace: Trace) -> None: ...


@dataclass
class StepTrack:
    """What the robot observed during one step."""

    path: list = field(default_factory=list)
    times: list = field(default_factory=list)
    regions_crossed: list = field(default_factory=list)
    crossed_at: list = field(default_factory=list)
    events: list = field(default_factory=list)

    def take(self, seen: Observation) -> None:
        self.crossed_at.extend(len(self.path) + at for at in seen.entered_at)
        for t, pose in seen.samples:
            self.times.append(t)
            self.path.append(pose)
        self.regions_crossed.extend(seen.regions_entered)
        self.events.extend(seen.events)


class Runtime:
    """One run of ``strategy`` on ``robot``; call :meth:`run` once."""

    def __init__(
        self,
        strategy: Strategy,
        robot: Robot,
        *,
        max_steps: int = DEFAULT_MAX_STEPS,
        sync: str = "on-completion",
        timeouts: Mapping[str, float] | None = None,
        recorder: RunRecorder | None = None,
        labels: Mapping[str, object] | None = None,
        reenter: bool = True,
    ):
        if sync not in SYNC_POLICIES:
            raise SemplanError(f"unknown synchronisation policy '{sync}' (known: {', '.join(SYNC_POLICIES)})")
        self.strategy = strategy
        self.spec = strategy.spec
        self.robot = robot
        attach = getattr(strategy, "attach", None)
        if attach is not None:  # a strategy that looks ahead from where the robot stands (the goal scheduler)
            attach(robot)
        self.max_steps = max_steps
        self.policy = SYNC_POLICIES[sync]
        #: verb -> seconds of the run's clock; "action" is the default for every verb
        self.timeouts = dict(timeouts or {})
        self.recorder = recorder
        #: map, scenario and seed for the trace's header
        self.labels = dict(labels or {})
        #: after a failed move, carry on from where the robot really is (docs/simulation.md, "Re-entry")
        self.reenter = reenter
        self.location = location_variable(self.spec)
        self.actions = action_variables(self.spec)
        self.monitor = RunMonitor(self.spec)
        self._running: ActionHandle | None = None
        self._step = 0
        #: the world's values of the inputs the last sampling reported late (the next step's record keeps them)
        self._late: dict[str, Value] = {}
        #: the assumption the controller waits for in the state it chose last (the next step's record says so)
        self._waiting: dict | None = None

    def run(self) -> Trace:
        labels = self.labels
        trace = Trace(
            self.spec.name, str(labels.get("map", "")), str(labels.get("scenario", "none")), int(labels.get("seed", 0)),
            self.policy.name, [], "max-steps", f"stopped after {self.max_steps} steps",
        )
        robot = self.robot
        try:
            robot.begin_step(0)
            trace.initial_world = robot.world_record()
            inputs = self._sense()
            state = self._first_state(inputs)
            if state is None:
                self._stop_on_assumption(trace, self.spec.env_init, inputs, None, "at the start")
            else:
                if self._check_start(state, inputs):
                    trace.initial_world = robot.world_record()
                self._loop(trace, state)
        except RobotFault as fault:
            trace.stop = "robot-fault"
            trace.stop_message = f"step {self._step}: {fault}; the run stopped"
        except KeyboardInterrupt as interrupt:  # Ctrl-C, or SIGTERM turned into one by the command (its name the argument)
            trace.stop = "interrupted"
            trace.stop_message = f"interrupted ({interrupt.args[0] if interrupt.args else 'Ctrl-C'}) in step {self._step}"
        finally:
            self._halt(trace)
        return trace

    def _halt(self, trace: Trace) -> None:
        """Cancel what still runs and stop the robot, whatever ended the run; the trace says what failed."""
        problems = []
        if self._running is not None:
            try:
                self._running.cancel()
                trace.stop_message += "; the running action was cancelled"
            except RobotFault as fault:
                problems.append(f"cancelling the running action failed: {fault}")
            self._running = None
        try:
            self.robot.stop()
        except RobotFault as fault:
            problems.append(f"stopping the robot failed: {fault}")
        if trace.stop != "robot-fault":  # a robot that failed is not asked for its world: that could only wait again
            try:
                self._record_world(trace)
            except RobotFault as fault:
                problems.append(f"reading the world at the end failed: {fault}")
        if problems:
            trace.stop_message += "; " + "; ".join(problems)
        trace.outcome = self.monitor.outcome(trace.stop, trace.stop_message, trace.loop_from)
        if self.recorder is not None:
            self.recorder.finish(trace)

    def _record_world(self, trace: Trace) -> None:
        trace.final_world = self.robot.world_record()
        history = getattr(self.robot, "history", None)
        if history is not None:
            changes = history()
            trace.openings, trace.object_moves, trace.person_moves = (
                changes["openings"], changes["object_moves"], changes["person_moves"],
            )

    def _sense(self) -> dict[str, Value]:
        """The inputs the controller is given; a robot that can tell (the simulated house) also says which it
        reported late, and their values in the world, for the run monitor."""
        inputs = self.robot.sense(self.spec.inputs)
        late = getattr(self.robot, "late_reports", None)
        self._late = late() if late is not None else {}
        return inputs

    def _first_state(self, inputs: Mapping[str, Value]) -> ControllerState | None:
        """The controller's first state: one that agrees with the sensors and with the region the robot stands in.

        The spec may allow several start regions (``starts in any of (...)``,
        ``anywhere``); the robot's region decides among them, as its sensors
        decide the inputs. When no initial state has the robot's region, the
        first region the controller may start in (in the spec's order of
        regions, whatever the controller's form) is taken, and
        :meth:`_check_start` places the robot there or stops the run.
        """
        if self.location is None:
            return self.strategy.initial(inputs)
        region = self.robot.region()
        if region in self.location.domain.values:
            state = self.strategy.initial({**inputs, self.location.name: region})
            if state is not None:
                return state
        starts = self._start_regions(inputs)
        return self.strategy.initial({**inputs, self.location.name: starts[0]}) if starts else None

    def _start_regions(self, inputs: Mapping[str, Value]) -> list[Value]:
        """The regions the controller may start in with these sensor readings, in the spec's order.

        Asked of the strategy a wrapper steps (a wrapper such as the goal
        scheduler keeps it as ``strategy``), whose starts are the wrapper's,
        so no wrapper looks ahead from each of them.
        """
        strategy = self.strategy
        while hasattr(strategy, "strategy"):
            strategy = strategy.strategy
        name = self.location.name
        return [r for r in self.location.domain.values if strategy.initial({**inputs, name: r}) is not None]

    def _check_start(self, state: ControllerState, inputs: Mapping[str, Value]) -> bool:
        """Make the robot start where the controller does; True when it was placed there.

        The controller starts where the robot stands whenever it may
        (:meth:`_first_state`). Where it may not, a robot that can be placed
        (the simulated house) is put at a free point of the controller's start
        region; a real robot cannot be, so that is an error naming the robot's
        region and the regions the controller may start in.
        """
        if self.location is None:
            return False
        believed = state.values.get(self.location.name)
        actual = self.robot.region()
        if believed == actual:
            return False
        place = getattr(self.robot, "place_in", None)
        if place is not None:
            place(str(believed))
            return True
        where = f" in {self.labels['map']}" if self.labels.get("map") else ""
        allowed = ", ".join(map(str, self._start_regions(inputs)))
        readings = " with the sensors as they read" if self.spec.inputs else ""
        raise SemplanError(
            Diagnostic(
                f"the controller cannot start where the robot stands, {f'in {actual}' if actual else 'in no region'}"
                f" (start {tuple(self.robot.pose())}{where}): it may start in {allowed}{readings}",
                self.location.origin,
                hint="put the robot in one of those regions, or make the spec's start allow the robot's",
            )
        )

    def _loop(self, trace: Trace, state: ControllerState) -> None:
        #: controller states met since the robot last did anything, and their steps; meeting one again means a loop
        #: of idling
        idle_states: dict = {}
        for index in range(self.max_steps):
            self._step = index
            record = self._execute(index, state, trace.steps[-1].location if trace.steps else None)
            trace.steps.append(record)
            stuck = next((o for o in record.outcomes if o.verb == "move" and not o.success and not o.interrupted_in), None)
            recovered, why_not = self._recover(trace, stuck, state) if stuck is not None else (None, "")
            if self.recorder is not None:
                self.recorder.step(record, state)
            if stuck is not None and recovered is None:
                trace.stop = "blocked"
                trace.stop_message = (
                    f"step {index}: could not {stuck.words} ({stuck.note}); the robot is in"
                    f" {self.robot.region()} but the controller believes it is in {record.location}{why_not}"
                )
                return
            broken = self.monitor.observe_step(record)
            if broken:
                trace.stop = "guarantee-violated"
                trace.stop_message = broken[0].describe()
                return
            if recovered is not None:
                state, idle_states = recovered, {}
                continue
            inputs = self._sense()
            successor = self.strategy.successor(state, inputs)
            self._waiting = self._assumption_waited_for(state, inputs)
            if successor is None:
                self._stop_on_assumption(trace, self.spec.env_safety, state.values, inputs, f"after step {index}")
                return
            idle = not (record.moved or record.events or any(o.verb != "stay" and not o.no_effect for o in record.outcomes))
            idle_states = idle_states | {state_key(state): index} if idle else {}
            state = successor
            if idle and state_key(state) in idle_states and self.robot.quiet():
                trace.stop = "settled"
                trace.loop_from = idle_states[state_key(state)]
                trace.stop_message = (
                    f"from step {index + 1} the controller repeats states in which the robot does nothing,"
                    " and no scripted event is pending"
                )
                return

    def _assumption_waited_for(self, state: ControllerState, inputs: Mapping[str, Value]) -> dict | None:
        """The liveness assumption the move just chosen from ``state`` waits for, when it waits (a strategy that can tell)."""
        waiting_on = getattr(self.strategy, "waiting_on", None)
        index = None if waiting_on is None else waiting_on(state, inputs)
        if index is None or index >= len(self.spec.env_liveness):
            return None
        return describe_clause(self.spec.env_liveness[index])

    def _recover(self, trace: Trace, stuck: Outcome, state: ControllerState) -> tuple[ControllerState | None, str]:
        """After the failed move of the last step (``state``'s): the state to carry on from, or None and why not.

        The failed step did not happen in the world: the robot stands in A(x, y)
        of its pose and did nothing. So the controller is re-entered with the
        memory and the goal of the step before (what it was when it chose the
        move), the robot's actual region, the sensors as sampled now and every
        action off, if that state is winning (docs/simulation.md, "Re-entry
        after a failed move"). The step records the re-entry, or the attempt,
        in its ``reentry``; why not is said after the stop line.
        """
        if not self.reenter:
            return None, ""
        reenter = getattr(self.strategy, "reenter", None)
        if reenter is None:
            return None, "; this controller offers no re-entry (a Strategy without reenter), so the run cannot continue"
        record = trace.steps[-1]
        before = trace.steps[-2] if len(trace.steps) > 1 else record
        actual = self.robot.region()
        if actual is None:
            record.reentry = Reentry(record.location, None, stuck.note, None)
            return None, "; its pose lies in no region of the map, so the controller cannot continue from there"
        inputs = self._sense()
        values = {**state.values, **before.memory, **inputs, self.location.name: actual,
                  **{v.name: False for v in self.actions}}
        found = reenter(values, before.goal)
        if found is not None and found.id in reentered_since_progress(trace) and self.robot.quiet():
            record.reentry = Reentry(record.location, actual, stuck.note, None)
            return None, (f"; the controller was re-entered in {actual} in this same state before and nothing has"
                          " changed since, so it would choose the same move again")
        record.reentry = Reentry(record.location, actual, stuck.note, None if found is None else found.id)
        if found is None:
            return None, (f"; the controller cannot continue from where the robot is: with the robot in {actual}"
                          f" and the sensors as they are now ({describe_inputs(inputs)}), every state is losing")
        record.words += f"; re-entered in {actual}"
        return found, ""

    def _execute(self, index: int, state: ControllerState, believed: str | None) -> StepRecord:
        """Carry out one controller state; ``believed`` is where the previous state put the robot."""
        robot = self.robot
        if index > 0:
            robot.begin_step(index, believed)
        track = StepTrack()
        track.take(robot.observe())
        start_time = robot.now()
        outcomes: list[Outcome] = []
        target = state.values.get(self.location.name) if self.location is not None else None
        if target is not None and robot.region() != target:
            outcomes.append(self._act("move", str(target), start_time, track))
        requested = [v for v in self.actions if state.values.get(v.name)]
        if all(o.success for o in outcomes):  # actions belong where the move was to end
            outcomes.extend(self._act(v.verb, v.target, start_time, track) for v in requested)
        if not outcomes:
            outcomes.append(self._act("stay", None, start_time, track))
        if not track.path:  # the robot reported no path (a minimal adapter's empty one): its pose now stands for it
            track.take(Observation([(robot.now(), robot.pose())]))
        waiting, self._waiting = self._waiting, None
        words = ", ".join(o.describe() for o in outcomes)
        if waiting is not None:
            words += f"; waiting for '{waiting['text']}'" + (f" ({waiting['origin']})" if waiting["origin"] else "")
        return StepRecord(
            index=index,
            start_time=start_time,
            end_time=robot.now(),
            controller_state=state.id,
            goal=state.goal,
            location=None if target is None else str(target),
            actual_region=robot.region(),
            actions=[f"{v.verb} {v.target}" if v.target else v.verb for v in requested],
            sensors={v.name: state.values.get(v.name) for v in self.spec.inputs},
            words=words,
            outcomes=outcomes,
            path=track.path,
            times=track.times,
            regions_crossed=track.regions_crossed,
            crossed_at=track.crossed_at,
            events=track.events,
            memory={v.name: state.values.get(v.name) for v in self.spec.outputs if v.role not in ("location", "action")},
            late=self._late,
            waiting_for=waiting,
        )

    def _act(self, verb: str, target: str | None, step_start: float, track: StepTrack) -> Outcome:
        """Start one action and poll it to its end, an interrupt of the sync policy, or its timeout."""
        robot = self.robot
        handle = robot.start(verb, target)
        self._running = handle
        started, entered_before = robot.now(), len(track.regions_crossed)
        limit = self.timeouts.get(verb, self.timeouts.get("action", DEFAULT_ACTION_TIMEOUT))
        while True:
            status = handle.poll()
            track.take(robot.observe())
            if status.done:
                break
            entered = track.regions_crossed[entered_before:]
            if verb == "move" and self.policy.interrupt_on_region_change and any(r != target for r in entered):
                region = next(r for r in entered if r != target)
                status = self._cancel(handle, track, ActionStatus(FAILED, f"stopped on entering {region}", interrupted_in=region))
                break
            if verb == "move" and self.policy.period is not None and robot.now() >= step_start + self.policy.period:
                status = self._cancel(
                    handle, track,
                    ActionStatus(FAILED, f"stopped at t={robot.now():.1f}s to sample", interrupted_in=robot.region()),
                )
                break
            if robot.now() - started > limit:
                status = self._cancel(handle, track, ActionStatus(FAILED, f"timed out after {limit:g} s and was cancelled"))
                break
            time.sleep(POLL_INTERVAL)
        self._running = None
        return outcome_of(verb, target, status, robot.region())

    def _cancel(self, handle: ActionHandle, track: StepTrack, why: ActionStatus) -> ActionStatus:
        """Cancel and wait (briefly) until the robot confirms; the outcome is ``why`` unless it had finished anyway."""
        handle.cancel()
        deadline = time.monotonic() + CANCEL_WAIT
        status = handle.poll()
        while not status.done and time.monotonic() < deadline:
            time.sleep(POLL_INTERVAL)
            status = handle.poll()
        track.take(self.robot.observe())
        if not status.done:
            raise RobotFault(f"the robot did not confirm within {CANCEL_WAIT:g} s that it cancelled the action ({why.note})")
        return status if status.state == SUCCEEDED else why

    def _stop_on_assumption(self, trace: Trace, clauses, current, nxt, when: str) -> None:
        broken = violated_assumptions(self.spec, clauses, current, nxt)
        trace.stop = "assumption-violated"
        trace.violated = [describe_clause(c) for c in broken]
        if broken:
            # one sentence may be several clauses ('initially a and b'): each sentence is named once
            names = "; ".join(dict.fromkeys(f"'{c.text}'" + (f" ({c.origin})" if c.origin else "") for c in broken))
            trace.stop_message = f"{when}, the environment broke the assumption {names}"
        else:
            trace.stop_message = f"{when}, the controller has no move for the sensor readings {describe_inputs(nxt or current)}"
        if self._late:
            trace.stop_message += (f"; the robot reported {', '.join(self._late)} late"
                                   f" (in the world {describe_inputs(self._late)})")
            self._mark_late_breaks(trace, clauses, broken, current, nxt)

    def _mark_late_breaks(self, trace: Trace, clauses, broken, current, nxt) -> None:
        """Mark the broken assumptions that hold on the world's values: a late report broke them, not the world."""
        before = trace.steps[-1].late if trace.steps and nxt is not None else {}
        world_now, world_next = (current | self._late, None) if nxt is None else (current | before, nxt | self._late)
        in_world = {id(c) for c in violated_assumptions(self.spec, clauses, world_now, world_next)}
        for entry, clause in zip(trace.violated, broken):
            if id(clause) not in in_world:
                entry["late"] = sorted(set(self._late) | set(before))


def action_words(verb: str, target: str | None, region: str | None) -> str:
    """An action in words, as the trace shows it: "go to kitchen", "open fridge_door", "stay in bedroom"."""
    if verb == "move":
        return f"go to {target}"
    if verb == "stay" and target is None:
        return f"stay in {region}"
    return f"{verb} {target}" if target else verb


def outcome_of(verb: str, target: str | None, status: ActionStatus, region: str | None) -> Outcome:
    note = status.note or ("cancelled" if status.state == CANCELLED else "")
    return Outcome(
        status.state == SUCCEEDED, status.words or action_words(verb, target, region), note,
        status.blocked_by, status.interrupted_in, status.no_effect, verb, target, status.delay,
    )


def reentered_since_progress(trace: Trace) -> set[int]:
    """The states re-entered at since the robot last got anything done (an action that took effect, an event)."""
    states: set[int] = set()
    for step in reversed(trace.steps):
        if step.events or any(o.success and not o.no_effect and o.verb != "stay" for o in step.outcomes):
            break
        if step.reentry is not None and step.reentry.state is not None:
            states.add(step.reentry.state)
    return states


def describe_inputs(inputs: Mapping[str, object]) -> str:
    return ", ".join(f"{k}={v}" for k, v in inputs.items())


def state_key(state: ControllerState) -> tuple:
    return (state.goal, tuple(sorted(state.values.items())))
