"""The simulated house as a ``Robot``: the world of ``semplan.execution`` on a virtual clock.

An action is carried out in full by its primitive when it is started (time is
virtual, so nothing waits), and the handle is already done. The
synchronisation policy's interrupts (stop on entering a region, stop at the
sampling period) happen inside the primitive's drive, at the exact virtual
moment, which polling could not do.
"""

from __future__ import annotations

from collections.abc import Sequence

from semplan.execution.context import ActionContext
from semplan.execution.primitives import known_verbs, primitive, primitive_for
from semplan.execution.scenario import Scenario, ScenarioRuntime
from semplan.execution.world import SimWorld
from semplan.logic.expr import Value
from semplan.logic.gr1 import BoolDomain, Variable
from semplan.motion.path import Planner
from semplan.motion.regions import PASS_CLEARANCE, MoveGeometry
from semplan.runtime.loop import action_words
from semplan.runtime.robot import FAILED, SUCCEEDED, ActionStatus, DoneHandle, Observation, Pose, RobotFault
from semplan.runtime.trace import Outcome
from semplan.world.model import Floorplan


class SimRobot:
    """The simulated house under a scenario; ``interrupt_on_region_change`` and ``period`` come from the sync policy."""

    def __init__(
        self,
        floorplan: Floorplan,
        planner: Planner,
        scenario: Scenario | None = None,
        *,
        seed: int = 0,
        interrupt_on_region_change: bool = False,
        period: float | None = None,
    ):
        self.floorplan = floorplan
        self.planner = planner
        self.scenario = scenario or Scenario(name="none")
        self.seed = seed
        self.interrupt_on_region_change = interrupt_on_region_change
        self.period = period
        #: where moves aim and doors are worked from, built once for every run
        self.geometry = MoveGeometry(floorplan, PASS_CLEARANCE)
        self.reset()

    def reset(self) -> None:
        """The house as it was built: the initial world, the scenario from its start with the same seed."""
        self.world = SimWorld.initial(self.floorplan)
        self.runtime = ScenarioRuntime(self.scenario, self.seed)
        self.runtime.start(self.world)
        #: the step's context, made by begin_step (the runtime and the server begin step 0 first)
        self.ctx: ActionContext | None = None
        #: how much of the step's context the runtime has already observed
        self._seen = (0, 0, 0)
        #: the outcome of the last action, with the primitive's words and notes, for the trace
        self.last_outcome: Outcome | None = None
        #: an action was started in the current step, so a sampling now is the one after it
        self._acted = False

    # -- Robot -----------------------------------------------------------

    def now(self) -> float:
        return self.world.time

    def begin_step(self, index: int, believed: str | None = None) -> None:
        ctx = ActionContext(
            self.world, self.planner, self.runtime, index, self.interrupt_on_region_change,
            None if self.period is None else self.world.time + self.period,
            allowed=frozenset(r for r in (believed,) if r is not None), geometry=self.geometry,
        )
        ctx.events.extend(self.runtime.fire(self.world, index))
        self.ctx, self._seen, self._acted = ctx, (0, 0, 0), False

    def sense(self, inputs: Sequence[Variable]) -> dict[str, Value]:
        """The inputs as the controller is told them: the world's values, some of them late (the scenario's late_reports)."""
        values = {v.name: self.world.sensor_value(v) for v in inputs}
        reports = self.runtime.reports
        if reports is None:
            return values
        # sampling k is taken before step k: before the step's first action, or after the last action of step k-1
        return reports.report(values, self.ctx.step + int(self._acted))

    def late_reports(self) -> dict[str, Value]:
        """The world's value of each input the last sampling told the controller otherwise (for the run monitor)."""
        reports = self.runtime.reports
        return dict(reports.stale) if reports is not None else {}

    def start(self, verb: str, target: str | None) -> DoneHandle:
        self._acted = True
        delay = self.runtime.delay(verb, target, self.ctx.step)
        if delay:
            self.ctx.events.append(f"{action_words(verb, target, self.world.region)} is held up {delay:g} s (scenario delay)")
            self.ctx.wait(delay)
        outcome = perform(self.ctx, verb, target)
        outcome.delay = delay
        self.last_outcome = outcome
        return DoneHandle(status_of(outcome))

    def pose(self) -> Pose:
        return self.world.pose

    def place_in(self, region: str) -> None:
        """Put the robot at a free point of ``region``: a spec may start it elsewhere than the map does."""
        self.world.pose = self.floorplan.free_point_in_region(region)

    def region(self) -> str | None:
        return self.world.region

    def observe(self) -> Observation:
        ctx = self.ctx
        points, regions, events = self._seen
        seen = Observation(
            list(zip(ctx.times[points:], ctx.path[points:])), ctx.regions_crossed[regions:],
            [at - points for at in ctx.crossed_at[regions:]], ctx.events[events:],
        )
        self._seen = (len(ctx.path), len(ctx.regions_crossed), len(ctx.events))
        return seen

    def quiet(self) -> bool:
        reports = self.runtime.reports
        return not any(e.trigger.kind in ("at_time", "at_step") for e in self.runtime.pending) and not (
            reports is not None and reports.pending())

    def world_record(self) -> dict:
        return self.world.snapshot()

    def history(self) -> dict:
        """The timed changes of the run, for pictures and animations (the trace's openings, moves)."""
        return {
            "openings": list(self.world.openings),
            "object_moves": list(self.world.object_moves),
            "person_moves": list(self.world.person_moves),
        }

    def stop(self) -> None:
        """Nothing moves between two virtual instants."""

    def close(self) -> None:
        """Nothing to release."""

    # -- what the house can report over a transport, without a spec --------

    def check_action(self, verb: str, target: str | None) -> None:
        """Refuse an action the house cannot start: a verb it has neither a primitive for nor a timed action in its
        map's ``actions:``, or a move to no region. A served house answers a run's request so, since it sees no
        spec to declare the verb (``simulate`` runs any declared verb as a timed action); ``start`` trusts the
        runtime's checks of the spec."""
        if primitive(verb) is None and verb not in self.floorplan.action_seconds:
            raise RobotFault(f"the simulated house has no action '{verb}' (it has {', '.join(known_verbs())}, "
                             "and the timed actions its map's actions: declares)")
        if verb == "move" and target not in self.floorplan.region_names:
            raise RobotFault(f"the simulated house has no region '{target}' to move to")

    def published_inputs(self) -> list[Variable]:
        """The inputs a spec compiled against this map can read, as the compiler names them (docs/architecture.md).

        Doors' and containers' ``<name>_open``, ``has_<object>``,
        ``person_in_<region>``, and the sensors the scenario scripts.
        """
        world = self.world
        inputs = [Variable(f"{name}_open", "env", BoolDomain(), "openable", target=name) for name in world.open_state]
        inputs += [Variable(f"has_{name}", "env", BoolDomain(), "sensor") for name in world.object_place]
        inputs += [Variable(f"person_in_{name}", "env", BoolDomain(), "sensor") for name in self.floorplan.region_names]
        scripted = dict.fromkeys(self.scenario.sensors)
        scripted.update(dict.fromkeys(e.name for ev in self.scenario.events for e in ev.effects if e.kind == "set"))
        taken = {v.name for v in inputs}
        inputs += [Variable(name, "env", BoolDomain(), "sensor") for name in scripted if name not in taken]
        return inputs


def perform(ctx: ActionContext, verb: str, target: str | None) -> Outcome:
    """Carry out one primitive in the simulated world."""
    outcome = primitive_for(verb, target, ctx.world.floorplan.action_seconds)(ctx, target)
    outcome.verb, outcome.target = verb, target
    return outcome


def status_of(outcome: Outcome) -> ActionStatus:
    return ActionStatus(
        SUCCEEDED if outcome.success else FAILED, outcome.note, outcome.no_effect, outcome.blocked_by,
        outcome.interrupted_in, outcome.words, outcome.delay,
    )
