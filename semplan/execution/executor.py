"""Simulation: the runtime on the simulated house.

``simulate`` checks the spec and scenario against the map (what the house can
carry out, what its robot can reach), then runs the generic runtime
(semplan.runtime.loop) on a ``SimRobot``, as ``run`` runs it on a real robot
(docs/simulation.md, docs/robots.md).
"""

from __future__ import annotations

from semplan.errors import Diagnostic, SemplanError
from semplan.execution.scenario import Scenario, check_scenario
from semplan.execution.sim import SimRobot
from semplan.execution.verbs import check_bare_verbs
from semplan.logic.expr import Compare, leaves
from semplan.logic.gr1 import GR1Spec, location_variable
from semplan.motion.path import Planner
from semplan.runtime.loop import Runtime, scheduled
from semplan.runtime.policies import DEFAULT_MAX_STEPS, SYNC_POLICIES
from semplan.runtime.trace import Trace
from semplan.synthesis.controller import Strategy
from semplan.world.model import Floorplan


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
    check_bare_verbs(spec, floorplan.action_seconds)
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


def simulate(
    strategy: Strategy,
    floorplan: Floorplan,
    planner: Planner,
    scenario: Scenario | None = None,
    *,
    seed: int = 0,
    max_steps: int = DEFAULT_MAX_STEPS,
    sync: str = "on-completion",
    recorder=None,
    reenter: bool = True,
    goal_order: str = "shortest",
) -> Trace:
    """Run ``strategy`` in ``floorplan`` under ``scenario`` and return the trace.

    This is the runtime (semplan.runtime) on the simulated house, a robot on a
    virtual clock; ``recorder`` keeps the run as it happens (an MCAP recorder);
    ``reenter`` carries a run on from where the robot is after a failed move;
    ``goal_order`` chooses the goal pursued next (:func:`semplan.runtime.loop.scheduled`).
    """
    if sync not in SYNC_POLICIES:
        raise SemplanError(f"unknown synchronisation policy '{sync}' (known: {', '.join(SYNC_POLICIES)})")
    scenario = scenario or Scenario(name="none")
    check_scenario(scenario, strategy.spec, floorplan)
    check_runnable(strategy.spec, floorplan, planner)
    policy = SYNC_POLICIES[sync]
    house = SimRobot(floorplan, planner, scenario, seed=seed,
                     interrupt_on_region_change=policy.interrupt_on_region_change, period=policy.period)
    labels = {"map": floorplan.path, "scenario": scenario.name, "seed": seed}
    run_strategy = scheduled(strategy, goal_order, floorplan, planner, house.geometry)
    return Runtime(run_strategy, house, max_steps=max_steps, sync=sync, recorder=recorder, labels=labels,
                   reenter=reenter).run()
